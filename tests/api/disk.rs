//! A full disk, for real: the data directory on a 3 MB tmpfs (needs root to
//! mount; skipped with a message otherwise). Every accepted job ends, done or
//! failed with a storage error, none stays `running`; `/healthz` says
//! `degraded` (storage `full`) while writes fail and recovers when space
//! returns; a full disk at start says "disk full".

use crate::harness::{Server, poll_until, serve_refused, sqlite_only};
use crate::support::example_json;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A tmpfs of `size` mounted on `dir`, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!(
                "SKIPPED: cannot mount a tmpfs on {} (needs root); the full-disk test did not run",
                dir.display()
            );
        }
        ok.then(|| Tmpfs(dir.to_path_buf()))
    }

    fn resize(&self, size: &str) {
        let ok = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "remount {}", self.0.display());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

fn request(n: u32) -> serde_json::Value {
    json!({"design": example_json("family-tube"),
           "options": {"start_speed_mps": 1.0 + f64::from(n) * 1e-3}})
}

#[test]
fn on_a_full_disk_every_accepted_job_ends_and_healthz_says_degraded_until_space_returns() {
    if sqlite_only("fills the disk under the SQLite data directory") {
        return;
    }
    let root = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let data = root.path().join("data");
    std::fs::create_dir(&data).unwrap_or_else(|e| panic!("{e}"));
    let Some(disk) = Tmpfs::mount(&data, "3m") else {
        return;
    };
    let s = Server::start(|c| c.data_dir = data.clone());
    assert_eq!(s.get("/healthz").json()["storage"], "ok");

    // 40 distinct simulations of about 100 KB stored each: more than 3 MB.
    let mut accepted = Vec::new();
    let mut refused = 0;
    for n in 0..40 {
        let r = s.post("/api/v1/simulations", &request(n));
        match r.status {
            202 => accepted.push((r.json()["id"].as_str().unwrap_or_default().to_string(), n)),
            503 => {
                assert_eq!(r.json()["type"], "urn:slidecheck:problem:storage-full");
                assert!(r.header("retry-after").is_some());
                refused += 1;
            }
            other => panic!("submission {n}: {other} {}", r.text()),
        }
    }
    let start = Instant::now();
    let mut failed = Vec::new();
    let mut done = 0;
    for (id, n) in &accepted {
        let left = crate::harness::EVENTUALLY.saturating_sub(start.elapsed());
        let doc = poll_until(s.addr, id, left, |st| st == "done" || st == "failed");
        match doc["status"].as_str() {
            Some("done") => done += 1,
            Some("failed") => {
                assert_eq!(doc["error"]["type"], "urn:slidecheck:problem:storage-full");
                let detail = doc["error"]["detail"].as_str().unwrap_or_default();
                assert!(detail.contains("disk holding"), "{detail}");
                failed.push(*n);
            }
            other => panic!("job {id} stayed {other:?}: {doc}"),
        }
    }
    eprintln!(
        "full disk: {} accepted ({done} done, {} failed with storage-full), {refused} refused \
         with 503 storage-full, in {:.1} s",
        accepted.len(),
        failed.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(!failed.is_empty() || refused > 0, "the disk never filled");
    let listed = |status: &str| {
        let list = s.get(&format!("/api/v1/simulations?status={status}&limit=200"));
        list.json()["jobs"].as_array().map_or(0, Vec::len)
    };
    assert_eq!((listed("running"), listed("queued")), (0, 0));
    assert_eq!(listed("failed"), failed.len());
    let h = s.get("/healthz");
    assert_eq!(h.status, 503, "{}", h.text());
    assert_eq!(h.json()["status"], "degraded");
    assert_eq!(h.json()["storage"], "full");
    // Not ready for requests, but alive: a restart would mend no disk.
    let ready = s.get("/readyz");
    assert_eq!(ready.status, 503, "{}", ready.text());
    assert_eq!(ready.json()["status"], "storage_full");
    assert_eq!(s.get("/livez").status, 200);
    assert!(
        s.get("/metrics")
            .text()
            .lines()
            .any(|l| l == "slidecheck_storage_degraded 1"),
        "the storage gauge says degraded"
    );

    // Space returns: health recovers, and a failed job's input runs anew.
    disk.resize("64m");
    let h = s.get("/healthz");
    assert_eq!((h.status, h.json()["storage"].clone()), (200, json!("ok")));
    let ready = s.get("/readyz");
    assert_eq!(
        (ready.status, ready.json()["status"].clone()),
        (200, json!("ready"))
    );
    assert!(
        s.get("/metrics")
            .text()
            .lines()
            .any(|l| l == "slidecheck_storage_degraded 0"),
        "the storage gauge says recovered"
    );
    // The ends kept in memory reach storage: nothing is left `running`.
    let start = Instant::now();
    let settled = |m: String| {
        ["running", "queued"]
            .iter()
            .all(|st| m.contains(&format!("slidecheck_jobs{{status=\"{st}\"}} 0")))
    };
    while !settled(s.get("/metrics").text()) {
        assert!(
            start.elapsed() < crate::harness::EVENTUALLY,
            "jobs left running in storage"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let again = failed.first().copied().unwrap_or(40);
    let r = s.post("/api/v1/simulations?wait=600", &request(again));
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(
        (r.json()["status"].clone(), r.json()["reused"].clone()),
        (json!("done"), json!(false))
    );
    drop(s);
    drop(disk);
}

#[test]
fn a_full_disk_at_start_says_disk_full() {
    if sqlite_only("fills the disk under the SQLite data directory") {
        return;
    }
    let root = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let data = root.path().join("data");
    std::fs::create_dir(&data).unwrap_or_else(|e| panic!("{e}"));
    let Some(disk) = Tmpfs::mount(&data, "1m") else {
        return;
    };
    // Fill it to the last byte.
    let filler = vec![0u8; 4096];
    let mut f = std::fs::File::create(data.join("filler")).unwrap_or_else(|e| panic!("{e}"));
    while std::io::Write::write_all(&mut f, &filler).is_ok() {}
    drop(f);
    let (code, err) = serve_refused(&data);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("disk full"), "{err}");
    assert!(err.contains(&data.display().to_string()), "{err}");
    assert!(!err.contains("disk I/O error"), "{err}");
    drop(disk);
}
