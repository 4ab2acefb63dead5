//! How a stored document is kept: gzip-compressed, with the SHA-256 of its
//! text, so that a changed byte is found when it is read instead of being
//! served.

use crate::hash::sha256_hex;
use flate2::Compression;
use flate2::read::GzDecoder;
use flate2::write::GzEncoder;
use std::io::{Read, Write};

/// The `codec` of a compressed row. Plain rows from before SQLite's schema
/// version 5 (codec NULL) are packed by version 6's migration: a NULL codec
/// read since is damage.
pub const GZIP: &str = "gzip";

/// Longest document unpacked (bytes): far above any result, series or report
/// the service writes (a 120 s series is under 20 MB), so that a damaged
/// length cannot make a read allocate without bound.
const MAX_UNPACKED_BYTES: u64 = 256 * 1024 * 1024;

/// A document as stored.
pub struct Packed {
    pub bytes: Vec<u8>,
    /// SHA-256 of the text, lower-case hex.
    pub sha256: String,
}

/// Compresses `text`. Gzip level 6, measured on the family-tube series
/// (278,400 bytes of JSON, zlib): level 1 gives 111,371 bytes in 3 ms, level 6
/// 101,485 in 40 ms, level 9 only 0.4 % less in 66 ms.
pub fn pack(text: &str) -> Packed {
    let mut z = GzEncoder::new(Vec::with_capacity(text.len() / 4), Compression::new(6));
    // Writing into a Vec cannot fail.
    let _ = z.write_all(text.as_bytes());
    Packed {
        bytes: z.finish().unwrap_or_default(),
        sha256: sha256_hex(text.as_bytes()),
    }
}

/// The text of a stored document, or why it is damaged: a codec or a
/// checksum missing is damage too (every row is packed since SQLite's
/// version 6, and PostgreSQL's columns are NOT NULL).
pub fn unpack(codec: Option<&str>, bytes: Vec<u8>, sha256: Option<&str>) -> Result<String, String> {
    let text = match codec {
        None => return Err("its codec is missing (a row is packed when written)".into()),
        Some(GZIP) => {
            let mut out = Vec::with_capacity(bytes.len() * 4);
            GzDecoder::new(bytes.as_slice())
                .take(MAX_UNPACKED_BYTES)
                .read_to_end(&mut out)
                .map_err(|e| format!("cannot be decompressed: {e}"))?;
            out
        }
        Some(other) => return Err(format!("unknown codec {other:?}")),
    };
    checked(text, sha256)
}

/// `text` as stored beside the SHA-256 it had when written, or why it is
/// damaged (a checksum that differs, or none).
pub fn checked(text: Vec<u8>, sha256: Option<&str>) -> Result<String, String> {
    let Some(want) = sha256 else {
        return Err("its checksum is missing".into());
    };
    let got = sha256_hex(&text);
    if got != want {
        return Err(format!("checksum mismatch: SHA-256 {got}, stored {want}"));
    }
    String::from_utf8(text).map_err(|e| format!("not UTF-8 text: {e}"))
}

/// `design.name` of a request body, when it is a string: kept beside the
/// input, so that lists name a job's design without parsing its body.
pub fn design_name(body: &serde_json::Value) -> Option<&str> {
    body.get("design")?.get("name")?.as_str()
}

/// SHA-256 of the `design` member of a request body as canonical JSON (keys
/// sorted, no spaces): the `design.sha256` its result gives, kept beside the
/// input so that lists find a design's jobs by it.
pub fn design_sha256(body: &serde_json::Value) -> Option<String> {
    body.get("design").map(crate::ride::request::content_hash)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_packed_document_reads_back_and_any_changed_byte_is_found() {
        let text = "{\"s_m\":[0.0,0.1,0.2],\"g\":[1.0,1.1,1.2]}".repeat(50);
        let p = pack(&text);
        assert!(p.bytes.len() < text.len() / 4, "{} bytes", p.bytes.len());
        assert_eq!(
            unpack(Some(GZIP), p.bytes.clone(), Some(&p.sha256)).as_deref(),
            Ok(text.as_str())
        );
        // No single changed byte gives another text: it is caught by gzip's
        // framing or CRC or by the SHA-256 of the text, or it lies in a
        // header field (time, OS) that leaves the text as it was.
        let mut caught = 0;
        for i in 0..p.bytes.len() {
            let mut bad = p.bytes.clone();
            bad[i] ^= 0x01;
            match unpack(Some(GZIP), bad, Some(&p.sha256)) {
                Err(_) => caught += 1,
                Ok(t) => assert_eq!(t, text, "byte {i} flipped gave another text"),
            }
        }
        assert!(
            caught + 10 >= p.bytes.len(),
            "{caught} of {}",
            p.bytes.len()
        );
        // No codec, no checksum or another codec: damage.
        assert!(unpack(None, b"{}".to_vec(), None).is_err());
        assert!(unpack(Some(GZIP), p.bytes.clone(), None).is_err());
        assert!(unpack(Some("zstd"), Vec::new(), None).is_err());
        // A plain text checked against its checksum.
        let sha = sha256_hex(b"{}");
        assert_eq!(checked(b"{}".to_vec(), Some(&sha)).as_deref(), Ok("{}"));
        assert!(checked(b"{".to_vec(), Some(&sha)).is_err());
        assert!(checked(b"{}".to_vec(), None).is_err());
    }
}
