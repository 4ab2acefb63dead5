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
    // One hash to cite on page 1 (the identification), every hash with
    // what it covers in the appendix after the approval block.
    assert_eq!(h.matches("SHA-256 to cite").count(), 1);
    let cite = h.find("SHA-256 to cite").unwrap();
    let appendix = h
        .find("<span class=\"secno\">Appendix A</span> Identifiers</h2>")
        .expect("the appendix");
    assert!(cite < h.find("</span> Verdict</h2>").unwrap());
    assert!(h.find("</span> Approval</h2>").unwrap() < appendix);
    for hash in [
        &r.design_sha256.submitted,
        &r.design_sha256.resolved,
        &r.design.sha256,
    ] {
        assert!(h[appendix..].contains(hash.as_str()));
        assert_eq!(
            h[..appendix].matches(hash.as_str()).count(),
            usize::from(hash == &r.design_sha256.submitted)
        );
    }
    assert_eq!(r.design_sha256.resolved.len(), 64);
    // A contents list before the first section, one entry per section in
    // order, each linking to its numbered heading.
    let nav = h.find("<nav class=\"contents\">").expect("a contents list");
    assert!(nav < h.find("<h2 id=").unwrap());
    let headings: Vec<&str> = h
        .split("<h2 id=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    let links: Vec<&str> = h[nav..h.find("</nav>").unwrap()]
        .split("<a href=\"#")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert_eq!(links, headings);
    assert_eq!(headings.first(), Some(&"sec-1"));
    assert_eq!(headings.last(), Some(&"sec-A"));
    assert!(headings.len() >= 10, "{headings:?}");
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
    // The set, its revision (not an edition) and the edition it follows;
    // each rule's kind and confidence.
    assert!(h.contains("slidecheck's rule set en1069-1, revision 2026.1, after EN 1069-1:2017"));
    assert!(!h.contains("EN 1069-1 2026.1"));
    assert!(h.contains(
        "Kind: a limit EN 1069-1 is reported to set, not verified against its text (by the seed paper, Sect. 5)."
    ));
    assert!(h.contains("Confidence: from the seed only."));
    // Print furniture.
    assert!(h.contains("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"));
    assert!(h.contains("@page{") && h.contains("counter(page)") && h.contains("counter(pages)"));
    assert!(h.contains("@top-left") && h.contains("@bottom-center"));
    for want in [
        "</span> Approval</h2>",
        "&#9744; accepted &nbsp; &#9744; rejected &nbsp; &#9744; accepted with conditions",
        "<th>Conditions</th>",
        "<th>Role</th>",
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

/// The rule file's table for a rule table's row: the rule's own table, or
/// the envelope of that id.
fn rule_entry<'t>(file: &'t toml::Table, rule: &str) -> &'t toml::Table {
    if let Some(t) = file.get(rule).and_then(|v| v.as_table()) {
        return t;
    }
    file["envelope"]
        .as_array()
        .and_then(|a| {
            a.iter()
                .filter_map(|e| e.as_table())
                .find(|e| e["id"].as_str() == Some(rule))
        })
        .unwrap_or_else(|| panic!("no entry for {rule} in the rule file"))
}

#[test]
fn every_citation_reads_as_the_rule_file_states_it() {
    // Each built-in set on a design that passes and one that fails: every
    // row's source, kind and clause are the rule file's, the report prints
    // each source whole with its kind, and nothing credits the standard
    // with a clause or an acceptance the file does not state.
    for (id, text) in slidecheck::safety::rulebook::BUILT_IN {
        let file: toml::Table = toml::from_str(text).unwrap();
        for design in ["family-short", "speed-slide"] {
            let r = run_check(example_json(design), json!({"rule_set": id}));
            let h = html::report(&r);
            assert!(r.rule_set.built_in, "{id}");
            for row in &r.rule_table {
                let e = rule_entry(&file, &row.rule);
                assert_eq!(
                    row.source,
                    e["source"].as_str().unwrap(),
                    "{id} {}",
                    row.rule
                );
                assert_eq!(row.basis, e["basis"].as_str().unwrap(), "{id} {}", row.rule);
                assert_eq!(
                    row.clause.as_deref(),
                    e.get("clause").and_then(|c| c.as_str()),
                    "{id} {}",
                    row.rule
                );
                assert!(
                    h.contains(&html::esc(&row.source)),
                    "{id} {}: its source is not in the report",
                    row.rule
                );
                let kind = slidecheck::check::basis_text(&r.rule_set, row);
                assert!(h.contains(&format!("Kind: {}.", html::esc(&kind))));
                // No clause is stated in the built-in files (the
                // standards' texts were not read), so none is claimed.
                assert_ne!(row.basis, "clause", "{id} {}", row.rule);
            }
            assert!(
                !h.contains(", clause "),
                "{id} {design}: a clause is claimed"
            );
            assert!(!h.contains("under EN 1069-1"), "{id} {design}");
            assert!(
                !r.verdict.headline.contains(" under "),
                "{}",
                r.verdict.headline
            );
        }
    }
}

#[test]
fn the_headline_names_each_failing_rule_and_its_kind() {
    let r = run_check(example_json("family-tube"), json!({}));
    assert_eq!(r.verdict.outcome, "fail");
    assert_eq!(
        r.verdict.headline,
        "FAIL: 1 of 9 rules, run-out speed, slidecheck's limit (after DIN EN 1069-1:2010, not verified against EN 1069-1:2017)"
    );
    assert_eq!(r.verdict.failing_rules.len(), 1);
    assert_eq!(r.verdict.failing_rules[0].rule, "run_out");
    assert_eq!(r.verdict.failing_rules[0].basis, "own");
    let h = html::report(&r);
    assert!(h.contains(
        "<span class=\"badge fail\">FAIL</span> 1 of 9 rules, run-out speed, slidecheck&#39;s limit (after DIN EN 1069-1:2010, not verified against EN 1069-1:2017). 9 of 27 cases fail."
    ));

    // Several failing rules of one kind are named together.
    let r = run_check(example_json("speed-slide"), json!({}));
    assert!(r.verdict.headline.starts_with(
        "FAIL: 3 of 9 rules, time above the safe G level and never-exceed G, a limit EN 1069-1 is reported to set, not verified against its text (by the seed paper, Sect. 5); time without contact, slidecheck's limit"
    ), "{}", r.verdict.headline);

    // A limit the user changed is named as changed, with the file's value.
    let r = run_check(
        example_json("family-tube"),
        json!({"limits": {"run_out.max_exit_speed_mps": 9.0}}),
    );
    assert!(r.rule_set.built_in);
    let run_out = r.rule_table.iter().find(|x| x.rule == "run_out").unwrap();
    assert_eq!(run_out.changed.len(), 1);
    assert_eq!(
        (run_out.changed[0].value, run_out.changed[0].was),
        (9.0, 10.0)
    );
    assert!(r.verdict.headline.contains(
        "run-out speed, a limit changed by the user (options `limits`, `--limit`): run_out.max_exit_speed_mps = 9 (the rule file's 10)"
    ), "{}", r.verdict.headline);

    // A passing check counts the rules by kind.
    let r = run_check(example_json("family-short"), json!({}));
    assert_eq!(
        r.verdict.headline,
        "PASS: none of 9 rules broken (3 limits EN 1069-1 is reported to set, not verified against its text; 6 slidecheck's own)"
    );
}

#[test]
fn only_a_set_of_verified_clauses_judges_under_its_edition() {
    // A rule file of the user's whose every limit is a clause it names:
    // only then does the headline say "under" the edition. Its basis words
    // are the file's, not slidecheck's.
    let mut text = slidecheck::safety::rulebook::BUILT_IN[0].1.to_string();
    for basis in ["\"reported\"", "\"own\""] {
        text = text.replace(
            &format!("basis = {basis}"),
            "basis = \"clause\"\nclause = \"9.9\"",
        );
    }
    let text = text.replace("id = \"en1069-1\"", "id = \"mine\"");
    let r = run_check(example_json("family-tube"), json!({"rules_toml": text}));
    assert!(!r.rule_set.built_in);
    assert!(
        r.verdict.headline.starts_with(
            "FAIL under EN 1069-1:2017: 1 of 9 rules, run-out speed, EN 1069-1:2017, clause 9.9"
        ),
        "{}",
        r.verdict.headline
    );
    // One limit left without a basis: no longer all clauses, no "under".
    let partial = text.replacen("basis = \"clause\"\nclause = \"9.9\"", "", 1);
    let r = run_check(example_json("family-tube"), json!({"rules_toml": partial}));
    assert!(
        r.verdict.headline.starts_with("FAIL: "),
        "{}",
        r.verdict.headline
    );
    let g_safe = r.rule_table.iter().find(|x| x.rule == "g_safe").unwrap();
    assert_eq!(g_safe.basis, "unstated");
    // A clause basis without its clause is refused, naming the field.
    let bad = slidecheck::safety::rulebook::BUILT_IN[0].1.replacen(
        "basis = \"reported\"",
        "basis = \"clause\"",
        1,
    );
    let e = slidecheck::safety::RuleBook::from_toml(&bad, &[]).unwrap_err();
    assert_eq!(e.paths, ["g_safe.clause"]);
}

#[test]
fn an_informative_set_gives_no_acceptance() {
    let r = run_check(
        example_json("speed-slide"),
        json!({"rule_set": "astm-f2291"}),
    );
    assert!(r.rule_set.informative);
    assert_eq!(r.verdict.outcome, "outside");
    assert!(
        r.verdict
            .headline
            .starts_with("INFORMATIVE: outside ASTM F2291's envelopes: "),
        "{}",
        r.verdict.headline
    );
    let h = html::report(&r);
    assert!(h.contains("<span class=\"badge informative\">INFORMATIVE</span>"));
    assert!(!h.contains("badge pass") && !h.contains("badge fail"));
    assert!(h.contains("<h1>Informative check: "));
    let r = run_check(
        example_json("family-short"),
        json!({"rule_set": "astm-f2291"}),
    );
    assert_eq!(r.verdict.outcome, "within");
    assert!(
        r.verdict
            .headline
            .starts_with("INFORMATIVE: within ASTM F2291's envelopes")
    );
}
