//! A full disk: telling it from other storage faults, the reserve file that
//! makes room to record a job's failure once writes fail, and free space.
//!
//! SQLite answers `SQLITE_FULL` ("database or disk is full") when a write
//! gets `ENOSPC`, but some paths (the WAL index, a sync) report a plain
//! `SQLITE_IOERR` ("disk I/O error") for the same cause: a failed write on a
//! disk with almost nothing free is taken for a full disk too.

use std::io::Write;
use std::path::Path;

/// Size of `DIR/reserve` (bytes): deleted at the first full-disk write, it
/// leaves room for many small writes (marking jobs failed, a few pages of
/// WAL each), and is made again once writes work.
pub const RESERVE_BYTES: usize = 256 * 1024;

/// Below this much free space (bytes) a storage I/O error is a full disk.
const NEARLY_FULL_BYTES: u64 = 64 * 1024;

/// The reserve file's path in the data directory.
pub fn reserve_path(dir: &Path) -> std::path::PathBuf {
    dir.join("reserve")
}

/// Bytes an unprivileged writer may still use on the disk holding `dir`
/// (`None` when it cannot be asked).
pub fn free_bytes(dir: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        // SAFETY: statvfs writes into the zeroed struct it is given; the
        // path is a valid C string for the call.
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        if unsafe { libc::statvfs(path.as_ptr(), &mut st) } != 0 {
            return None;
        }
        Some(st.f_bavail as u64 * st.f_frsize as u64)
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
}

/// True when `e` means the disk holding `dir` is full.
pub fn is_full(e: &rusqlite::Error, dir: &Path) -> bool {
    match e.sqlite_error_code() {
        Some(rusqlite::ErrorCode::DiskFull) => true,
        Some(rusqlite::ErrorCode::SystemIoFailure | rusqlite::ErrorCode::CannotOpen) => {
            free_bytes(dir).is_some_and(|b| b < NEARLY_FULL_BYTES)
        }
        _ => false,
    }
}

/// True when `e` (from the file system) means the disk is full.
pub fn io_is_full(e: &std::io::Error) -> bool {
    e.raw_os_error() == Some(libc::ENOSPC)
}

/// Makes `DIR/reserve` when it is missing; false when there was no room (a
/// partial file is removed).
pub fn make_reserve(dir: &Path) -> bool {
    let path = reserve_path(dir);
    if path.is_file() {
        return true;
    }
    let made = std::fs::File::create(&path)
        .and_then(|mut f| {
            f.write_all(&vec![0u8; RESERVE_BYTES])?;
            f.sync_all()
        })
        .is_ok();
    if !made {
        let _ = std::fs::remove_file(&path);
    }
    made
}

/// Deletes `DIR/reserve`, freeing its space; true when it was there.
pub fn release_reserve(dir: &Path) -> bool {
    std::fs::remove_file(reserve_path(dir)).is_ok()
}
