-- Version 6: every stored document is checked when it is read. An input
-- keeps the SHA-256 of its body, and the design's name in a column of its
-- own (lists read it without parsing the body). This migration's hook
-- (`pack_old_rows`) gives existing inputs their checksum and name, and packs
-- the results, series and reports written before version 5 (codec NULL,
-- plain text): gzip and the SHA-256 of the text, a JSON document parsed
-- first. A row that was already damaged (an input or a JSON document that
-- does not parse) is left without a checksum, so that it reads as damaged.
-- From this version on a NULL codec or a NULL input checksum is damage.
ALTER TABLE inputs ADD COLUMN sha256 TEXT;
ALTER TABLE inputs ADD COLUMN design_name TEXT;
