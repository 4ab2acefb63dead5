-- Version 1: one row per job, its request body, its result (and a
-- simulation's series), each stored as the exact text served.
CREATE TABLE IF NOT EXISTS jobs (
    id               TEXT PRIMARY KEY,
    kind             TEXT NOT NULL,
    status           TEXT NOT NULL,
    content_hash     TEXT NOT NULL,
    created_unix_ms  INTEGER NOT NULL,
    started_unix_ms  INTEGER,
    finished_unix_ms INTEGER,
    attempts         INTEGER NOT NULL DEFAULT 0,
    error_json       TEXT
);
CREATE INDEX IF NOT EXISTS jobs_by_hash ON jobs (kind, content_hash);
CREATE INDEX IF NOT EXISTS jobs_by_created ON jobs (kind, created_unix_ms);
CREATE INDEX IF NOT EXISTS jobs_by_status ON jobs (status);
CREATE INDEX IF NOT EXISTS jobs_by_finished ON jobs (finished_unix_ms);
CREATE TABLE IF NOT EXISTS inputs (
    job_id TEXT PRIMARY KEY REFERENCES jobs (id),
    body   TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    job_id TEXT PRIMARY KEY REFERENCES jobs (id),
    result TEXT NOT NULL,
    series TEXT
);
