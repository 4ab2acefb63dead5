-- Version 3: an input keeps the SHA-256 of its design (the `design` member
-- written as canonical JSON: keys sorted, no spaces; the `design.sha256` of
-- the job's result), so that lists filter by it and by the design's name
-- without reading bodies. PostgreSQL's JSON text is not that canonical form,
-- so existing inputs get theirs from the migration's hook, in Rust
-- (`hash_old_designs`); an input whose body does not parse, or that has no
-- design, keeps NULL and is found by no such filter.
ALTER TABLE inputs ADD COLUMN design_sha256 TEXT;
CREATE INDEX inputs_by_design_name ON inputs (design_name);
CREATE INDEX inputs_by_design_sha256 ON inputs (design_sha256);
