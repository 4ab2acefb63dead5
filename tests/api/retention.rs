//! Retention: finished jobs past the setting are deleted with everything
//! stored for them; unfinished ones are kept; 30 days by default, 0 keeps
//! every job.

use crate::harness::{Server, id_of, poll_job, slow_check};
use crate::support::example_json;
use serde_json::json;
use std::time::Duration;

#[test]
fn finished_jobs_past_retention_are_deleted_and_unfinished_ones_kept() {
    // 0.2 s of retention, swept every 20 ms.
    let s = Server::start(|c| {
        c.retention_days = 0.2 / 86_400.0;
        c.workers = 1;
    });
    let done = s.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(done.status, 200);
    let id = id_of(&done);
    // Two checks of several seconds each: with one worker, one runs and one
    // waits for longer than the retention (a slow simulation no longer takes
    // long enough: 1.45 M steps run in a quarter of a second).
    let slow = id_of(&s.post("/api/v1/checks", &slow_check(300)));
    let queued = id_of(&s.post("/api/v1/checks", &slow_check(301)));
    poll_job(
        s.addr,
        &format!("/api/v1/checks/{slow}"),
        crate::harness::EVENTUALLY,
        |st| st != "queued",
    );
    std::thread::sleep(Duration::from_millis(600));
    assert_eq!(s.get(&format!("/api/v1/simulations/{id}")).status, 404);
    assert_eq!(
        s.get(&format!("/api/v1/simulations/{id}/series")).status,
        404
    );
    for kept in [&slow, &queued] {
        let r = s.get(&format!("/api/v1/checks/{kept}"));
        assert_eq!(r.status, 200, "an unfinished job is kept");
    }
    // Posting the deleted job's input again runs it anew.
    let again = s.post(
        "/api/v1/simulations",
        &json!({"design": example_json("family-tube")}),
    );
    assert_eq!(again.json()["reused"], false);
    for j in [&slow, &queued] {
        s.send("DELETE", &format!("/api/v1/checks/{j}"), &[], None);
    }

    // 30 days by default, and 0 keeps every job: a fresh job is kept by both.
    assert_eq!(
        slidecheck::service::Config::default().retention_days,
        slidecheck::service::config::DEFAULT_RETENTION_DAYS
    );
    assert_eq!(slidecheck::service::config::DEFAULT_RETENTION_DAYS, 30.0);
    let help = crate::support::slidecheck(&["serve", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.lines()
            .skip_while(|l| !l.contains("--retention-days"))
            .take(3)
            .any(|l| l.contains("[default: 30]")),
        "{help}"
    );
    let keep = Server::start(|c| c.retention_days = 0.0);
    let done = keep.post(
        "/api/v1/simulations?wait=600",
        &json!({"design": example_json("family-tube")}),
    );
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        keep.get(&format!("/api/v1/simulations/{}", id_of(&done)))
            .status,
        200
    );
}
