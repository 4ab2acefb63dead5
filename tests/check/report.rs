//! The printed report an inspector files,
//! made from a check of the example designs through the library: the rule
//! table, citations, cases from 1, clean zone numbers, speeds and the print
//! furniture. The hashes of files are tested through the binary in
//! `tests/cli/check.rs`.

use crate::support::*;
use serde_json::json;
use slidecheck::report::check as html;

fn is_rfc3339_utc(s: &str) -> bool {
    let b = s.as_bytes();
    s.len() == 20
        && b[4] == b'-'
        && b[7] == b'-'
        && b[10] == b'T'
        && b[13] == b':'
        && b[16] == b':'
        && b[19] == b'Z'
        && s.chars()
            .enumerate()
            .all(|(i, c)| [4, 7, 10, 13, 16, 19].contains(&i) || c.is_ascii_digit())
}

#[test]
fn the_report_identifies_the_check_and_lists_every_rule() {
    let r = run_check(example_json("speed-slide"), json!({}));
    let h = html::report(&r);
    // When, which software, both hashes, description.
    assert!(is_rfc3339_utc(&r.checked_at), "{}", r.checked_at);
    assert!(h.contains(&r.checked_at));
    assert!(h.contains(&format!("slidecheck version {}", env!("CARGO_PKG_VERSION"))));
    assert!(h.contains(&r.design_sha256.submitted) && h.contains(&r.design_sha256.resolved));
    assert_eq!(r.design_sha256.resolved.len(), 64);
    let desc = r
        .design
        .description
        .as_deref()
        .expect("the example has one");
    assert!(h.contains(&html::esc(desc)));
    // One row per rule of the set, the passed ones too.
    let rules: Vec<&str> = r.rule_table.iter().map(|x| x.rule.as_str()).collect();
    assert_eq!(
        rules,
        [
            "g_safe", "g_brief", "g_never", "filter", "run_out", "airborne", "ejection", "stall",
            "rollover"
        ]
    );
    for row in &r.rule_table {
        assert!(
            h.contains(&format!("data-rule=\"{}\"", row.rule)),
            "{}",
            row.rule
        );
    }
    let by = |id: &str| r.rule_table.iter().find(|x| x.rule == id).unwrap();
    let never = by("g_never");
    assert_eq!(never.status, "fail");
    let worst_case = r
        .cases
        .iter()
        .max_by(|a, b| a.max_g.total_cmp(&b.max_g))
        .unwrap();
    assert!((never.worst.unwrap() - worst_case.max_g).abs() < 1e-6);
    assert!((never.margin.unwrap() - (4.0 - worst_case.max_g)).abs() < 1e-6);
    // The speed slide gets out below 10 m/s: the run-out rule passes, with its margin.
    let run_out = by("run_out");
    let fastest = r
        .cases
        .iter()
        .filter_map(|c| c.exit_speed_mps)
        .fold(0.0, f64::max);
    assert_eq!(run_out.status, "pass");
    assert!((run_out.margin.unwrap() - (10.0 - fastest)).abs() < 1e-6);
    assert_eq!(by("stall").worst, Some(0.0));
    // Edition, clause (or that none was verified), confidence; the
    // rule set's revision is not an edition.
    assert!(
        h.contains("EN 1069-1:2017 as applied by slidecheck rule set en1069-1, revision 2026.1")
    );
    assert!(!h.contains("EN 1069-1 2026.1"));
    assert!(h.contains("EN 1069-1:2017, clause not verified"));
    assert!(h.contains("EN 1069-1:2017, clause 7.1"));
    assert!(h.contains("Confidence: from the seed only."));
    // Print furniture.
    assert!(h.contains("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"));
    assert!(h.contains("@page{") && h.contains("counter(page)") && h.contains("counter(pages)"));
    assert!(h.contains("@top-left") && h.contains("@bottom-center"));
    for want in [
        "<h2>Approval</h2>",
        "Checked by (name)",
        "<th>Date</th>",
        "<th>Signature</th>",
    ] {
        assert!(h.contains(want), "no {want}");
    }
}

#[test]
fn cases_are_numbered_from_1_and_zones_read_cleanly() {
    let r = run_check(example_json("speed-slide"), json!({}));
    let h = html::report(&r);
    // Cases from 1 in every text; the JSON's indices stay from 0.
    assert_eq!(r.cases[0].index, 0);
    assert!(h.contains("<tr><td>1</td><td>child</td>") && !h.contains("<tr><td>0</td>"));
    assert!(!h.contains("#0 "));
    let n = r.cases.len();
    assert!(h.contains(&format!("<tr><td>{n}</td>")));
    for z in r
        .danger_zones
        .iter()
        .filter(|z| z.zone.severity == slidecheck::safety::Severity::Fail)
    {
        let line = format!("governing case {}: ", z.case + 1);
        assert!(
            r.verdict.reasons.iter().any(|l| l.contains(&line)),
            "{line}"
        );
    }
    // No warning calls a peak above never-exceed allowed; no G or
    // airborne warning shares a stretch with a failure of its family.
    for z in &r.danger_zones {
        if z.zone.peak_g > 4.0 {
            assert!(!z.zone.reason.contains(": allowed"), "{:?}", z.zone);
        }
        if z.zone.severity == slidecheck::safety::Severity::Warning {
            let fam = |k: &str| -> &'static str {
                if k == "airborne" {
                    "air"
                } else if k.starts_with("g_") {
                    "g"
                } else {
                    "other"
                }
            };
            assert!(
                !r.danger_zones.iter().any(|f| f.zone.severity
                    == slidecheck::safety::Severity::Fail
                    && fam(f.zone.kind) == fam(z.zone.kind)
                    && f.zone.from_m <= z.zone.to_m
                    && z.zone.from_m <= f.zone.to_m),
                "{:?} beside a failure",
                z.zone
            );
        }
    }
    // Average and maximum speed for every case and the representative one.
    let rep = &r.cases[slidecheck::check::representative(n)];
    assert!(rep.mean_speed_mps > 0.0 && rep.mean_speed_mps < rep.max_speed_mps);
    assert!(h.contains(&format!(
        "average {:.2} m/s, maximum {:.2} m/s",
        rep.mean_speed_mps, rep.max_speed_mps
    )));
    assert!(h.contains("<th>average speed (m/s)</th><th>max speed (m/s)</th>"));
}

#[test]
fn an_exit_speed_zone_shows_the_exit_speed_not_a_peak_g() {
    // The family tube fails only by its run-out speed at the lowest friction.
    let r = run_check(example_json("family-tube"), json!({}));
    let z = r
        .danger_zones
        .iter()
        .find(|z| z.zone.kind == "exit_speed")
        .expect("an exit_speed zone");
    let h = html::report(&r);
    let at = h.find("data-zone-kind=\"exit_speed\"").unwrap();
    let row = &h[at..at + h[at..].find("</tr>").unwrap()];
    let v = r.cases[z.case].exit_speed_mps.unwrap();
    assert!(row.contains(&format!("exit speed {v:.2} m/s")), "{row}");
    assert!(!row.contains("peak") && !row.contains("0.000"), "{row}");
    let run_out = r.rule_table.iter().find(|x| x.rule == "run_out").unwrap();
    assert_eq!(run_out.status, "fail");
    assert!(run_out.margin.unwrap() < 0.0);
}
