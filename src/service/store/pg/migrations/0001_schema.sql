-- Version 1: the schema of SQLite's version 5, in PostgreSQL's types, plus
-- what a queue shared by several instances needs.
--
-- The database's clock, in milliseconds since the Unix epoch: leases and job
-- times are taken from it, so that instances on machines whose clocks differ
-- agree on when a lease has run out.
CREATE FUNCTION slidecheck_now_ms() RETURNS BIGINT
    LANGUAGE sql VOLATILE
    AS $$ SELECT (extract(epoch FROM clock_timestamp()) * 1000)::BIGINT $$;

CREATE TABLE jobs (
    id               TEXT PRIMARY KEY,
    kind             TEXT NOT NULL,
    status           TEXT NOT NULL
        CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    content_hash     TEXT NOT NULL,
    -- The API key owning the job; NULL: submitted without one.
    owner            TEXT,
    -- Whom the queue is fair to (the API key, else the address).
    client           TEXT NOT NULL DEFAULT '',
    -- Order of submission, across instances.
    seq              BIGSERIAL NOT NULL,
    created_unix_ms  BIGINT NOT NULL,
    started_unix_ms  BIGINT,
    finished_unix_ms BIGINT,
    attempts         BIGINT NOT NULL DEFAULT 0,
    error_json       TEXT,
    progress         DOUBLE PRECISION,
    -- The instance running the job, and until when its lease holds (ms, the
    -- database's clock); renewed by that instance's heartbeat.
    lease_owner      TEXT,
    lease_until_ms   BIGINT
);
-- Reuse by content hash: at most one live (queued, running or done) job per
-- kind, input and owner, so that two instances given the same input at the
-- same moment store one job.
CREATE UNIQUE INDEX jobs_reusable ON jobs (kind, content_hash, (COALESCE(owner, '')))
    WHERE status IN ('queued', 'running', 'done');
CREATE INDEX jobs_by_created ON jobs (kind, created_unix_ms, seq);
CREATE INDEX jobs_by_owner ON jobs (owner, kind, created_unix_ms);
CREATE INDEX jobs_queued ON jobs (seq) WHERE status = 'queued';
CREATE INDEX jobs_leases ON jobs (lease_until_ms) WHERE status = 'running';
CREATE INDEX jobs_by_finished ON jobs (finished_unix_ms)
    WHERE status IN ('done', 'failed', 'cancelled');

CREATE TABLE inputs (
    job_id      TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    body        TEXT NOT NULL,
    -- `design.name` of the body, when it is a string.
    design_name TEXT
);
-- Gzip-compressed documents with the SHA-256 of their text.
CREATE TABLE results (
    job_id        TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    result        BYTEA NOT NULL,
    series        BYTEA,
    codec         TEXT NOT NULL,
    result_sha256 TEXT NOT NULL,
    series_sha256 TEXT
);
CREATE TABLE reports (
    job_id TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    html   BYTEA NOT NULL,
    codec  TEXT NOT NULL,
    sha256 TEXT NOT NULL
);
-- API keys: only the SHA-256 of each secret.
CREATE TABLE keys (
    id              TEXT PRIMARY KEY,
    name            TEXT NOT NULL,
    role            TEXT NOT NULL CHECK (role IN ('client', 'admin')),
    hash            TEXT NOT NULL,
    created_unix_ms BIGINT NOT NULL,
    revoked_unix_ms BIGINT,
    seq             BIGSERIAL NOT NULL
);
-- The queue's round robin: when each client was last served (a turn number).
CREATE TABLE queue_clients (
    client TEXT PRIMARY KEY,
    served BIGINT NOT NULL
);
CREATE SEQUENCE queue_turns;
-- One row rewritten by /healthz to learn whether writes work again.
CREATE TABLE probe (
    id      INTEGER PRIMARY KEY CHECK (id = 1),
    unix_ms BIGINT NOT NULL
);
