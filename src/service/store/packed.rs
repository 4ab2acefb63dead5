//! How a stored document is kept: zstd-compressed (gzip in rows written
//! before zstd, still read), with the SHA-256 of its text, so that a
//! changed byte is found when it is read instead of being served.

use crate::hash::sha256_hex;
#[cfg(test)]
use flate2::Compression;
use flate2::read::GzDecoder;
#[cfg(test)]
use flate2::write::GzEncoder;
use std::io::Read;
#[cfg(test)]
use std::io::Write;

/// The `codec` of a gzip row: every row written before zstd. Plain rows
/// from before SQLite's schema version 5 (codec NULL) are packed by
/// version 6's migration: a NULL codec read since is damage.
pub const GZIP: &str = "gzip";
/// The `codec` of every row written now.
pub const ZSTD: &str = "zstd";
/// zstd's level: measured on the family-tube series (279 kB of JSON), level 1
/// compresses it at about 20 times gzip level 6's speed to within a few
/// per cent of its size (`benches/service.rs`, docs/benchmarks.md).
const ZSTD_LEVEL: i32 = 1;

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

/// Compresses `text` with zstd ([`ZSTD`]), its frame carrying zstd's own
/// checksum of the content beside the SHA-256 kept with it.
pub fn pack(text: &str) -> Packed {
    Packed {
        bytes: zstd_bytes(text.as_bytes()),
        sha256: sha256_hex(text.as_bytes()),
    }
}

fn zstd_bytes(text: &[u8]) -> Vec<u8> {
    let mut z = match zstd::bulk::Compressor::new(ZSTD_LEVEL) {
        Ok(z) => z,
        Err(_) => return Vec::new(),
    };
    // A content checksum in the frame: a flipped byte fails decompression.
    let _ = z.set_parameter(zstd::zstd_safe::CParameter::ChecksumFlag(true));
    z.compress(text).unwrap_or_default()
}

/// A gzip row as rows were written before zstd (level 6), for tests of the
/// rows that remain.
#[cfg(test)]
pub fn pack_gzip(text: &str) -> Packed {
    let mut z = GzEncoder::new(Vec::with_capacity(text.len() / 4), Compression::new(6));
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
        Some(ZSTD) => {
            let mut out = Vec::with_capacity(bytes.len() * 4);
            zstd::stream::read::Decoder::new(bytes.as_slice())
                .map_err(|e| format!("cannot be decompressed: {e}"))?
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

    /// Every single-byte flip of `p` is found or leaves the text as it was.
    fn flips_are_found(codec: &str, p: &Packed, text: &str) -> usize {
        let mut caught = 0;
        for i in 0..p.bytes.len() {
            let mut bad = p.bytes.clone();
            bad[i] ^= 0x01;
            match unpack(Some(codec), bad, Some(&p.sha256)) {
                Err(_) => caught += 1,
                Ok(t) => assert_eq!(t, text, "{codec}: byte {i} flipped gave another text"),
            }
        }
        caught
    }

    #[test]
    fn a_packed_document_reads_back_and_any_changed_byte_is_found() {
        let text = "{\"s_m\":[0.0,0.1,0.2],\"g\":[1.0,1.1,1.2]}".repeat(50);
        let p = pack(&text);
        assert!(p.bytes.len() < text.len() / 4, "{} bytes", p.bytes.len());
        assert_eq!(
            unpack(Some(ZSTD), p.bytes.clone(), Some(&p.sha256)).as_deref(),
            Ok(text.as_str())
        );
        // No single changed byte gives another text: it is caught by zstd's
        // framing or content checksum or by the SHA-256 of the text.
        assert_eq!(flips_are_found(ZSTD, &p, &text), p.bytes.len());
        // A gzip row written before zstd reads back too; a flip there is
        // caught by gzip's framing or CRC or the SHA-256, or lies in a
        // header field (time, OS) that leaves the text as it was.
        let g = pack_gzip(&text);
        assert_eq!(
            unpack(Some(GZIP), g.bytes.clone(), Some(&g.sha256)).as_deref(),
            Ok(text.as_str())
        );
        let caught = flips_are_found(GZIP, &g, &text);
        assert!(
            caught + 10 >= g.bytes.len(),
            "{caught} of {}",
            g.bytes.len()
        );
        // Read with the wrong codec, it is damage, not another text.
        assert!(unpack(Some(GZIP), p.bytes.clone(), Some(&p.sha256)).is_err());
        // No codec, no checksum or an unknown codec: damage.
        assert!(unpack(None, b"{}".to_vec(), None).is_err());
        assert!(unpack(Some(ZSTD), p.bytes.clone(), None).is_err());
        assert!(unpack(Some(ZSTD), Vec::new(), Some(&p.sha256)).is_err());
        assert!(unpack(Some("lz4"), p.bytes.clone(), Some(&p.sha256)).is_err());
        // A plain text checked against its checksum.
        let sha = sha256_hex(b"{}");
        assert_eq!(checked(b"{}".to_vec(), Some(&sha)).as_deref(), Ok("{}"));
        assert!(checked(b"{".to_vec(), Some(&sha)).is_err());
        assert!(checked(b"{}".to_vec(), None).is_err());
    }
}
