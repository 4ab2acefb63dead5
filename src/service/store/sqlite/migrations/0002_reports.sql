-- Version 2: a check's HTML report, as served.
CREATE TABLE IF NOT EXISTS reports (
    job_id TEXT PRIMARY KEY REFERENCES jobs (id),
    html   TEXT NOT NULL
);
