-- Version 5: results, series and reports are stored gzip-compressed with the
-- SHA-256 of their text, checked on every read. `codec` NULL marks a row
-- written before version 5: plain text, no checksum, read as it is.
ALTER TABLE results ADD COLUMN codec TEXT;
ALTER TABLE results ADD COLUMN result_sha256 TEXT;
ALTER TABLE results ADD COLUMN series_sha256 TEXT;
ALTER TABLE reports ADD COLUMN codec TEXT;
ALTER TABLE reports ADD COLUMN sha256 TEXT;
-- One row rewritten by /healthz to learn whether writes work again after the
-- disk filled.
CREATE TABLE IF NOT EXISTS probe (
    id      INTEGER PRIMARY KEY CHECK (id = 1),
    unix_ms INTEGER NOT NULL
);
