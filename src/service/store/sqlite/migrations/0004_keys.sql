-- Version 4: per-client API keys (only the SHA-256 of each secret is kept)
-- and the key that owns each job (NULL: submitted with no key, before keys
-- or with the legacy token; only an admin sees those once keys are on).
CREATE TABLE IF NOT EXISTS keys (
    id              TEXT PRIMARY KEY,
    name            TEXT NOT NULL,
    role            TEXT NOT NULL CHECK (role IN ('client', 'admin')),
    hash            TEXT NOT NULL,
    created_unix_ms INTEGER NOT NULL,
    revoked_unix_ms INTEGER
);
ALTER TABLE jobs ADD COLUMN owner TEXT;
CREATE INDEX IF NOT EXISTS jobs_by_owner ON jobs (owner, kind, created_unix_ms);
