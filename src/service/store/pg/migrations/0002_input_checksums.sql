-- Version 2: an input keeps the SHA-256 of its body, checked when it is read
-- (a damaged input fails its job alone). Existing inputs get theirs here; an
-- input whose body no longer parses as JSON was damaged already and is left
-- without one, so that it reads as damaged.
ALTER TABLE inputs ADD COLUMN sha256 TEXT;
CREATE FUNCTION slidecheck_is_json(t TEXT) RETURNS BOOLEAN
    LANGUAGE plpgsql IMMUTABLE
    AS $$ BEGIN PERFORM t::jsonb; RETURN true; EXCEPTION WHEN others THEN RETURN false; END $$;
UPDATE inputs SET sha256 = encode(sha256(convert_to(body, 'UTF8')), 'hex')
    WHERE slidecheck_is_json(body);
DROP FUNCTION slidecheck_is_json(TEXT);
