//! openapi.yaml against the real service: every operation it lists is called,
//! with every request content type it documents (a body the service takes
//! must match the request schema), and every answer's status, content type,
//! headers and body must be the ones it documents (bodies validated with JSON
//! Schema 2020-12, the dialect of OpenAPI 3.1). Answers the document does not
//! describe fail, so neither side can drift.

use crate::harness::{Server, id_of, poll_job, poll_until, slow_check, slow_request};
use crate::http::Response;
use crate::support::example_json;
use serde_json::{Value, json};
use std::collections::BTreeSet;

const DOC: &str = include_str!("../../openapi.yaml");
const JSON: &str = "application/json";
/// A short CAD centreline, as the CSV bodies the document describes.
const CSV_CENTRELINE: &str = "x,y,z\n0,0,6\n2,0,5.5\n4,0,5\n6,0,4.5\n8,0,4\n";

/// JSON pointer escaping (RFC 6901).
fn escape(segment: &str) -> String {
    segment.replace('~', "~0").replace('/', "~1")
}

struct Checker {
    doc: Value,
    covered: BTreeSet<(String, String)>,
    /// (method, template, request content type) of the bodies sent.
    bodies: BTreeSet<(String, String, String)>,
}

impl Checker {
    fn new() -> Checker {
        let doc: Value =
            serde_yaml_ng::from_str(DOC).unwrap_or_else(|e| panic!("openapi.yaml: {e}"));
        Checker {
            doc,
            covered: BTreeSet::new(),
            bodies: BTreeSet::new(),
        }
    }

    /// The node at `pointer`, following a `$ref` there; with its own pointer.
    fn resolve(&self, pointer: String) -> (String, Value) {
        let node = self.doc.pointer(&pointer).cloned().unwrap_or(Value::Null);
        match node.get("$ref").and_then(Value::as_str) {
            Some(r) => self.resolve(r.trim_start_matches('#').to_string()),
            None => (pointer, node),
        }
    }

    /// Checks `r` as an answer of `method template`.
    fn check(&mut self, method: &str, template: &str, r: &Response) {
        let op = format!("/paths/{}/{method}", escape(template));
        assert!(
            self.doc.pointer(&op).is_some(),
            "{method} {template} is not in openapi.yaml"
        );
        self.covered
            .insert((method.to_string(), template.to_string()));
        let status = r.status.to_string();
        let mut resp = format!("{op}/responses/{status}");
        if self.doc.pointer(&resp).is_none() {
            resp = format!("{op}/responses/default");
            assert!(
                r.status >= 500 && self.doc.pointer(&resp).is_some(),
                "{method} {template}: status {status} is not documented: {}",
                r.text()
            );
        }
        let (resp, spec) = self.resolve(resp);
        if let Some(headers) = spec.get("headers").and_then(Value::as_object) {
            for name in headers.keys() {
                assert!(
                    r.header(name).is_some(),
                    "{method} {template} {status}: no {name} header"
                );
            }
        }
        // An answer documented without content (a 304) has no body.
        if spec.get("content").is_none() {
            assert!(
                r.body.is_empty(),
                "{method} {template} {status}: a body where none is documented"
            );
            return;
        }
        let ct = r.header("content-type").unwrap_or("");
        let essence = ct.split(';').next().unwrap_or("").trim();
        let schema_at = format!("{resp}/content/{}/schema", escape(essence));
        assert!(
            self.doc.pointer(&schema_at).is_some(),
            "{method} {template} {status}: content type {ct:?} is not documented"
        );
        let instance = if essence.ends_with("json") {
            serde_json::from_slice(&r.body)
                .unwrap_or_else(|e| panic!("{method} {template}: body is not JSON: {e}"))
        } else {
            Value::String(r.text())
        };
        let errors = self.validate(&schema_at, &instance);
        assert!(
            errors.is_empty(),
            "{method} {template} {status} does not match openapi.yaml:\n{}",
            errors.join("\n")
        );
    }

    /// What `instance` breaks of the schema at `schema_at` (a JSON pointer).
    fn validate(&self, schema_at: &str, instance: &Value) -> Vec<String> {
        let mut root = self.doc.clone();
        let fragment = schema_at.replace('{', "%7B").replace('}', "%7D");
        root["$ref"] = Value::String(format!("#{fragment}"));
        let v = jsonschema::draft202012::new(&root)
            .unwrap_or_else(|e| panic!("schema {schema_at}: {e}"));
        v.iter_errors(instance)
            .map(|e| format!("{} at {}", e, e.instance_path()))
            .collect()
    }

    /// Sends `body` as `content_type` to `path` (an instance of `method
    /// template`) and checks the answer. The content type must be one the
    /// operation's request documents, and a body the service took (2xx) must
    /// match the request schema documented for it.
    fn send(
        &mut self,
        s: &Server,
        (method, template): (&str, &str),
        path: &str,
        content_type: &str,
        body: &[u8],
    ) -> Response {
        let op = format!("/paths/{}/{method}", escape(template));
        let schema_at = format!("{op}/requestBody/content/{}/schema", escape(content_type));
        assert!(
            self.doc.pointer(&schema_at).is_some(),
            "{method} {template}: request content type {content_type} is not documented"
        );
        self.bodies.insert((
            method.to_string(),
            template.to_string(),
            content_type.to_string(),
        ));
        let r = s.send(
            &method.to_ascii_uppercase(),
            path,
            &[("Content-Type", content_type)],
            Some(body),
        );
        if (200..300).contains(&r.status) {
            let instance = if content_type.ends_with("json") {
                serde_json::from_slice(body).unwrap_or(Value::Null)
            } else {
                Value::String(String::from_utf8_lossy(body).into_owned())
            };
            let errors = self.validate(&schema_at, &instance);
            assert!(
                errors.is_empty(),
                "{method} {template} took a {content_type} body openapi.yaml does not describe:\n{}",
                errors.join("\n")
            );
        }
        self.check(method, template, &r);
        r
    }

    /// Every request content type of every operation the document lists.
    fn request_bodies(&self) -> BTreeSet<(String, String, String)> {
        let mut out = BTreeSet::new();
        for (m, path) in self.operations() {
            let at = format!("/paths/{}/{m}/requestBody/content", escape(&path));
            for ct in self
                .doc
                .pointer(&at)
                .and_then(Value::as_object)
                .into_iter()
                .flatten()
            {
                out.insert((m.clone(), path.clone(), ct.0.clone()));
            }
        }
        out
    }

    /// Every operation the document lists.
    fn operations(&self) -> BTreeSet<(String, String)> {
        let mut out = BTreeSet::new();
        for (path, item) in self.doc["paths"].as_object().into_iter().flatten() {
            for m in ["get", "post", "put", "delete", "patch"] {
                if item.get(m).is_some() {
                    out.insert((m.to_string(), path.clone()));
                }
            }
        }
        out
    }
}

#[test]
fn every_documented_operation_answers_as_documented() {
    let mut c = Checker::new();
    let s = Server::start(|c| {
        c.workers = 1;
        c.queue_capacity = 1;
        c.api_token = None;
    });
    const SIMS: &str = "/api/v1/simulations";
    const SIM: &str = "/api/v1/simulations/{id}";
    const SERIES: &str = "/api/v1/simulations/{id}/series";

    let done = c.send(
        &s,
        ("post", SIMS),
        "/api/v1/simulations?wait=600",
        JSON,
        json!({"design": example_json("family-tube"), "options": {"rider": "child"}})
            .to_string()
            .as_bytes(),
    );
    let id = id_of(&done);
    // A CAD centreline as CSV, with design fields and options in the query.
    let r = c.send(
        &s,
        ("post", SIMS),
        "/api/v1/simulations?wait=600&name=cad&tube_radius_m=0.45&model=seed&rider=child",
        "text/csv",
        CSV_CENTRELINE.as_bytes(),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    c.check(
        "post",
        SIMS,
        &s.post(
            SIMS,
            &json!({"design": example_json("family-tube"), "options": {"rider": "child"}}),
        ),
    );
    c.check(
        "post",
        SIMS,
        &s.post(SIMS, &json!({"design": {"elements": []}})),
    );
    c.check(
        "post",
        SIMS,
        &s.send(
            "POST",
            SIMS,
            &[("Content-Type", "application/json")],
            Some(b"{"),
        ),
    );
    c.check(
        "post",
        SIMS,
        &s.send("POST", SIMS, &[("Content-Type", "text/plain")], Some(b"{}")),
    );
    c.check("get", SIM, &s.get(&format!("/api/v1/simulations/{id}")));
    c.check("get", SIM, &s.get("/api/v1/simulations/nope"));
    c.check("get", SIM, &s.get("/api/v1/simulations/nope?wait=x"));
    c.check(
        "get",
        SERIES,
        &s.get(&format!("/api/v1/simulations/{id}/series")),
    );
    c.check(
        "get",
        SERIES,
        &s.get(&format!(
            "/api/v1/simulations/{id}/series?format=csv&step_m=2"
        )),
    );
    c.check("get", SERIES, &s.get("/api/v1/simulations/nope/series"));
    const DESIGN: &str = "/api/v1/simulations/{id}/design";
    c.check(
        "get",
        DESIGN,
        &s.get(&format!("/api/v1/simulations/{id}/design")),
    );
    c.check("get", DESIGN, &s.get("/api/v1/simulations/nope/design"));

    // A queued and a running job, the queue full, a series not ready, cancels.
    let slow = s.post(SIMS, &slow_request(40));
    c.check("post", SIMS, &slow);
    let running = id_of(&slow);
    poll_until(s.addr, &running, crate::harness::EVENTUALLY, |st| {
        st != "queued"
    });
    c.check(
        "get",
        SIM,
        &s.get(&format!("/api/v1/simulations/{running}")),
    );
    let queued = s.post(SIMS, &slow_request(41));
    c.check("post", SIMS, &queued);
    let full = s.post(SIMS, &slow_request(42));
    assert_eq!(full.status, 429);
    c.check("post", SIMS, &full);
    c.check(
        "get",
        SERIES,
        &s.get(&format!("/api/v1/simulations/{running}/series")),
    );
    c.check("get", SIMS, &s.get("/api/v1/simulations?limit=5"));
    // A filtered page with a next page, and that next page.
    let page =
        s.get("/api/v1/simulations?limit=1&since=0&until=4102444800000&design_name=Family%20Tube");
    c.check("get", SIMS, &page);
    let next = page.json()["links"]["next"].as_str().map(str::to_string);
    assert!(next.is_some(), "{}", page.text());
    c.check("get", SIMS, &s.get(&next.unwrap_or_default()));
    c.check("get", SIMS, &s.get("/api/v1/simulations?cursor=x"));
    c.check("get", SIMS, &s.get("/api/v1/simulations?status=nope"));
    for j in [id_of(&queued), running] {
        c.check(
            "delete",
            SIM,
            &s.send("DELETE", &format!("/api/v1/simulations/{j}"), &[], None),
        );
    }
    c.check(
        "delete",
        SIM,
        &s.send("DELETE", &format!("/api/v1/simulations/{id}"), &[], None),
    );
    c.check(
        "delete",
        SIM,
        &s.send("DELETE", "/api/v1/simulations/nope", &[], None),
    );

    // A failed job carries its problem.
    let capped = Server::start(|c| c.job_wall_time_s = 0.02);
    let failed = capped.post("/api/v1/simulations?wait=600", &slow_request(43));
    assert_eq!(failed.json()["status"], "failed");
    c.check("post", SIMS, &failed);
    drop(capped);

    const GEOMETRY: (&str, &str) = ("post", "/api/v1/geometry");
    let g = c.send(
        &s,
        GEOMETRY,
        "/api/v1/geometry",
        JSON,
        example_json("family-tube").to_string().as_bytes(),
    );
    assert_eq!(g.status, 200);
    // A CAD centreline as CSV, with the design fields in the query; a bad
    // line; a type the route does not take.
    let g = c.send(
        &s,
        GEOMETRY,
        "/api/v1/geometry?name=cad&tube_radius_m=0.45&open_angle_deg=150&friction=0.1",
        "text/csv",
        CSV_CENTRELINE.as_bytes(),
    );
    assert_eq!(g.status, 200, "{}", g.text());
    let g = c.send(
        &s,
        GEOMETRY,
        "/api/v1/geometry",
        "text/csv",
        b"0,0,6\n1,0\n",
    );
    assert_eq!(g.status, 422);
    c.check(
        "post",
        "/api/v1/geometry",
        &s.send(
            "POST",
            "/api/v1/geometry",
            &[("Content-Type", "text/plain")],
            Some(CSV_CENTRELINE.as_bytes()),
        ),
    );
    c.check(
        "post",
        "/api/v1/geometry",
        &s.post(
            "/api/v1/geometry?friction=0.1",
            &example_json("family-tube"),
        ),
    );
    let d = s.get("/api/v1/defaults");
    assert_eq!(d.status, 200);
    c.check("get", "/api/v1/defaults", &d);
    let tag = d.header("etag").unwrap_or_default().to_string();
    let unchanged = s.send("GET", "/api/v1/defaults", &[("If-None-Match", &tag)], None);
    assert_eq!(unchanged.status, 304, "{}", unchanged.text());
    c.check("get", "/api/v1/defaults", &unchanged);
    c.check(
        "post",
        "/api/v1/geometry",
        &s.post("/api/v1/geometry", &json!({"design": {"points": []}})),
    );
    c.check(
        "post",
        "/api/v1/geometry",
        &s.post("/api/v1/geometry?step_m=0", &example_json("family-tube")),
    );
    c.check("get", "/api/v1/examples", &s.get("/api/v1/examples"));
    c.check(
        "get",
        "/api/v1/examples/{name}",
        &s.get("/api/v1/examples/helix-points"),
    );
    c.check(
        "get",
        "/api/v1/examples/{name}",
        &s.get("/api/v1/examples/nope"),
    );
    c.check("get", "/healthz", &s.get("/healthz"));
    c.check("get", "/livez", &s.get("/livez"));
    c.check("get", "/readyz", &s.get("/readyz"));
    c.check("get", "/metrics", &s.get("/metrics"));
    c.check("get", "/openapi.yaml", &s.get("/openapi.yaml"));
    c.check("get", "/", &s.get("/"));

    // With a token: 401 on the write routes.
    let guarded = Server::start(|c| c.api_token = Some("t".into()));
    c.check(
        "post",
        SIMS,
        &guarded.post(SIMS, &json!({"design": example_json("family-tube")})),
    );
    c.check(
        "delete",
        SIM,
        &guarded.send("DELETE", "/api/v1/simulations/x", &[], None),
    );
    check_keys_mode(&mut c);
    let limited = Server::start(|c| c.max_body_bytes = 1024);
    c.check(
        "post",
        SIMS,
        &limited.post(SIMS, &json!({"design": example_json("family-tube")})),
    );

    check_routes(&mut c);
    comparison_routes(&mut c);
    diff_routes(&mut c);

    let missing: Vec<_> = c.operations().difference(&c.covered).cloned().collect();
    assert!(
        missing.is_empty(),
        "operations in openapi.yaml never called: {missing:?}"
    );
    let missing: Vec<_> = c.request_bodies().difference(&c.bodies).cloned().collect();
    assert!(
        missing.is_empty(),
        "request content types in openapi.yaml never sent: {missing:?}"
    );
}

/// Keys mode with no key: 401 on every protected operation; a foreign
/// `Host`: 421 on any (docs/security.md).
fn check_keys_mode(c: &mut Checker) {
    let keyed = Server::start(|c| c.require_keys = true);
    let job = "0123456789abcdef01234567";
    for (method, template) in [
        ("get", "/api/v1/simulations"),
        ("get", "/api/v1/simulations/{id}"),
        ("get", "/api/v1/simulations/{id}/series"),
        ("get", "/api/v1/simulations/{id}/design"),
        ("get", "/api/v1/checks"),
        ("get", "/api/v1/checks/{id}"),
        ("get", "/api/v1/checks/{id}/report"),
        ("get", "/api/v1/checks/{id}/design"),
        ("post", "/api/v1/geometry"),
        ("post", "/api/v1/checks"),
        ("delete", "/api/v1/checks/{id}"),
        ("get", "/api/v1/comparisons"),
        ("get", "/api/v1/comparisons/{id}"),
        ("get", "/api/v1/comparisons/{id}/report"),
        ("get", "/api/v1/comparisons/{id}/design"),
        ("post", "/api/v1/comparisons"),
        ("delete", "/api/v1/comparisons/{id}"),
        ("get", "/api/v1/diffs"),
        ("get", "/api/v1/diffs/{id}"),
        ("get", "/api/v1/diffs/{id}/report"),
        ("get", "/api/v1/diffs/{id}/design"),
        ("post", "/api/v1/diffs"),
        ("delete", "/api/v1/diffs/{id}"),
    ] {
        let path = template.replace("{id}", job);
        let r = keyed.send(
            &method.to_uppercase(),
            &path,
            &[("Content-Type", JSON)],
            Some(b"{}"),
        );
        assert_eq!(r.status, 401, "{method} {path}");
        c.check(method, template, &r);
    }
    let foreign = keyed.send("GET", "/api/v1/defaults", &[("Host", "evil.example")], None);
    assert_eq!(foreign.status, 421);
    c.check("get", "/api/v1/defaults", &foreign);
}

/// The comparison's routes (docs/measured.md): a done one with its report,
/// a bad file, not found, cancelled.
fn comparison_routes(c: &mut Checker) {
    const CMPS: &str = "/api/v1/comparisons";
    const CMP: &str = "/api/v1/comparisons/{id}";
    const REPORT: &str = "/api/v1/comparisons/{id}/report";
    const DESIGN: &str = "/api/v1/comparisons/{id}/design";
    let s = Server::start(|_| {});
    let csv = include_str!("../../examples/measured/family-short-gates.csv");
    let body = json!({"design": example_json("family-short"), "measured": [{"csv": csv}],
        "comparison": {"filter": "butterworth4"}});
    let done = c.send(
        &s,
        ("post", CMPS),
        "/api/v1/comparisons?wait=600",
        JSON,
        body.to_string().as_bytes(),
    );
    assert_eq!(done.status, 200, "{}", done.text());
    let id = id_of(&done);
    let bad =
        json!({"design": example_json("family-short"), "measured": [{"csv": "t_s,ax_g\n0,1\n"}]});
    let r = c.send(&s, ("post", CMPS), CMPS, JSON, bad.to_string().as_bytes());
    assert_eq!(r.status, 422, "{}", r.text());
    c.check("get", CMP, &s.get(&format!("{CMPS}/{id}")));
    c.check("get", CMP, &s.get(&format!("{CMPS}/nope")));
    c.check("get", REPORT, &s.get(&format!("{CMPS}/{id}/report")));
    c.check("get", REPORT, &s.get(&format!("{CMPS}/nope/report")));
    c.check("get", DESIGN, &s.get(&format!("{CMPS}/{id}/design")));
    c.check("get", DESIGN, &s.get(&format!("{CMPS}/nope/design")));
    c.check("get", CMPS, &s.get(&format!("{CMPS}?limit=5")));
    c.check(
        "delete",
        CMP,
        &s.send("DELETE", &format!("{CMPS}/{id}"), &[], None),
    );
    c.check(
        "delete",
        CMP,
        &s.send("DELETE", &format!("{CMPS}/nope"), &[], None),
    );
}

/// The diff's routes (docs/contract.md, "Diffs"): a done one checked, with
/// its report and design, an invalid old design, not found, cancelled.
fn diff_routes(c: &mut Checker) {
    const DIFFS: &str = "/api/v1/diffs";
    const DIFF: &str = "/api/v1/diffs/{id}";
    const REPORT: &str = "/api/v1/diffs/{id}/report";
    const DESIGN: &str = "/api/v1/diffs/{id}/design";
    let s = Server::start(|_| {});
    let body = json!({"design": example_json("family-short"),
        "old_design": example_json("family-tube"), "check": true,
        "options": {"riders": ["adult"], "friction": [0.06], "start_speed_mps": [1]}});
    let done = c.send(
        &s,
        ("post", DIFFS),
        "/api/v1/diffs?wait=600",
        JSON,
        body.to_string().as_bytes(),
    );
    assert_eq!(done.status, 200, "{}", done.text());
    assert!(
        done.json()["result"]["check"]["rules"].is_array(),
        "{}",
        done.text()
    );
    let id = id_of(&done);
    let bad = json!({"design": example_json("family-short"),
        "old_design": {"elements": [{"type": "bend", "bend_radius_m": 0.1, "angle_deg": 90, "turn_deg": 0}]}});
    let r = c.send(&s, ("post", DIFFS), DIFFS, JSON, bad.to_string().as_bytes());
    assert_eq!(r.status, 422, "{}", r.text());
    assert!(
        r.text().contains("old_design.elements[0].bend_radius_m"),
        "{}",
        r.text()
    );
    c.check("get", DIFF, &s.get(&format!("{DIFFS}/{id}")));
    c.check("get", DIFF, &s.get(&format!("{DIFFS}/nope")));
    c.check("get", REPORT, &s.get(&format!("{DIFFS}/{id}/report")));
    c.check("get", REPORT, &s.get(&format!("{DIFFS}/nope/report")));
    c.check("get", DESIGN, &s.get(&format!("{DIFFS}/{id}/design")));
    c.check("get", DESIGN, &s.get(&format!("{DIFFS}/nope/design")));
    c.check("get", DIFFS, &s.get(&format!("{DIFFS}?limit=5")));
    c.check(
        "delete",
        DIFF,
        &s.send("DELETE", &format!("{DIFFS}/{id}"), &[], None),
    );
    c.check(
        "delete",
        DIFF,
        &s.send("DELETE", &format!("{DIFFS}/nope"), &[], None),
    );
}

/// The acceptance check's routes, on a server of their own.
fn check_routes(c: &mut Checker) {
    const CHECKS: &str = "/api/v1/checks";
    const CHECK: &str = "/api/v1/checks/{id}";
    const REPORT: &str = "/api/v1/checks/{id}/report";
    const DESIGN: &str = "/api/v1/checks/{id}/design";
    let s = Server::start(|c| {
        c.workers = 1;
        c.queue_capacity = 1;
        // One check at a time, so that the third waits and the fourth is refused.
        c.check_jobs = 1;
    });
    let body = json!({"design": example_json("family-short"), "options": {"riders": ["adult"]}});
    let done = c.send(
        &s,
        ("post", CHECKS),
        "/api/v1/checks?wait=600",
        JSON,
        body.to_string().as_bytes(),
    );
    let id = id_of(&done);
    let r = c.send(
        &s,
        ("post", CHECKS),
        "/api/v1/checks?wait=600&units=m&smoothing_m=0",
        "text/csv",
        CSV_CENTRELINE.as_bytes(),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    // A check with hints: every hint's fields as documented.
    let hinted = json!({"design": example_json("speed-slide"),
                        "options": {"riders": ["child"], "hints": {"max_rides": 200}}});
    let h = c.send(
        &s,
        ("post", CHECKS),
        "/api/v1/checks?wait=600",
        JSON,
        hinted.to_string().as_bytes(),
    );
    assert_eq!(h.status, 200, "{}", h.text());
    let items = h.json()["result"]["hints"]["items"].clone();
    assert!(
        items.as_array().is_some_and(|i| !i.is_empty()),
        "{}",
        h.text()
    );
    c.check("post", CHECKS, &s.post(CHECKS, &body));
    c.check(
        "post",
        CHECKS,
        &s.post(CHECKS, &json!({"design": {}, "options": {"friction": "x"}})),
    );
    c.check("get", CHECK, &s.get(&format!("{CHECKS}/{id}")));
    c.check("get", CHECK, &s.get(&format!("{CHECKS}/nope")));
    c.check("get", REPORT, &s.get(&format!("{CHECKS}/{id}/report")));
    c.check("get", REPORT, &s.get(&format!("{CHECKS}/nope/report")));
    c.check("get", DESIGN, &s.get(&format!("{CHECKS}/{id}/design")));
    c.check("get", DESIGN, &s.get(&format!("{CHECKS}/nope/design")));
    let slow = s.post(CHECKS, &slow_check(70));
    c.check("post", CHECKS, &slow);
    let running = id_of(&slow);
    poll_job(
        s.addr,
        &format!("{CHECKS}/{running}"),
        crate::harness::EVENTUALLY,
        |st| st != "queued",
    );
    c.check("get", CHECK, &s.get(&format!("{CHECKS}/{running}")));
    c.check("get", REPORT, &s.get(&format!("{CHECKS}/{running}/report")));
    let queued = s.post(CHECKS, &slow_check(71));
    c.check("post", CHECKS, &queued);
    let full = s.post(CHECKS, &slow_check(72));
    assert_eq!(full.status, 429);
    c.check("post", CHECKS, &full);
    c.check("get", CHECKS, &s.get(&format!("{CHECKS}?limit=5")));
    c.check("get", CHECKS, &s.get(&format!("{CHECKS}?limit=0")));
    for j in [id_of(&queued), running] {
        c.check(
            "delete",
            CHECK,
            &s.send("DELETE", &format!("{CHECKS}/{j}"), &[], None),
        );
    }
    c.check(
        "delete",
        CHECK,
        &s.send("DELETE", &format!("{CHECKS}/{id}"), &[], None),
    );
    c.check(
        "delete",
        CHECK,
        &s.send("DELETE", &format!("{CHECKS}/nope"), &[], None),
    );
    let capped = Server::start(|c| c.check_wall_time_s = 0.02);
    let failed = capped.post("/api/v1/checks?wait=600", &slow_check(73));
    assert_eq!(failed.json()["status"], "failed");
    c.check("post", CHECKS, &failed);
}

#[test]
fn the_example_designs_match_the_documented_design_schema() {
    let c = Checker::new();
    let mut root = c.doc.clone();
    root["$ref"] = json!("#/components/schemas/SimulationRequest");
    let v = jsonschema::draft202012::new(&root).unwrap_or_else(|e| panic!("{e}"));
    for (name, text) in slidecheck::service::routes::examples::EXAMPLES {
        let design: Value = serde_json::from_str(text).unwrap_or(Value::Null);
        let req = json!({"design": design, "options": {"rider": "child", "dt_s": 0.001}});
        let errors: Vec<String> = v
            .iter_errors(&req)
            .map(|e| format!("{e} at {}", e.instance_path()))
            .collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
    }
    let mut root = c.doc.clone();
    root["$ref"] = json!("#/components/schemas/CheckRequest");
    let checks = jsonschema::draft202012::new(&root).unwrap_or_else(|e| panic!("{e}"));
    let options = json!({"riders": ["child", "adult"], "friction": {"from": 0.05, "to": 0.1,
        "step": 0.01}, "start_speed_mps": [0, 1], "limits": {"g_never.limit_g": 4.5},
        "dispatch_gap_m": 4});
    assert!(checks.is_valid(&json!({"design": example_json("family-tube"), "options": options})));
    assert!(
        checks.is_valid(
            &json!({"design": example_json("family-tube"), "options": {"sample": {"count": 100, "seed": 3}}})
        )
    );
    assert!(
        !checks.is_valid(
            &json!({"design": example_json("family-tube"), "options": {"riders": "adult"}})
        )
    );
    // The request examples (schemathesis starts from them) match their schemas.
    for (path, v) in [("/api/v1/simulations", &v), ("/api/v1/checks", &checks)] {
        let at = format!(
            "/paths/{}/post/requestBody/content/application~1json/examples/short/value",
            escape(path)
        );
        let example = c.doc.pointer(&at).unwrap_or(&Value::Null);
        assert!(v.is_valid(example), "{path}: {example}");
    }
    // And the schema is not vacuous.
    assert!(!v.is_valid(&json!({"design": {"tube_radius_m": "wide"}})));
    assert!(!v.is_valid(&json!({"options": {"rider": "giant"}})));
}

/// The documented rider object has exactly the fields a custom rider may
/// have, and a rider giving every one of them (an inflated tube) matches
/// the schema and is read.
#[test]
fn the_rider_schema_lists_every_rider_field() {
    let c = Checker::new();
    let props = c.doc["components"]["schemas"]["Rider"]["properties"]
        .as_object()
        .expect("Rider properties");
    let documented: BTreeSet<&str> = props.keys().map(String::as_str).collect();
    let read: BTreeSet<&str> = slidecheck::rider::RIDER_FIELDS.iter().copied().collect();
    assert_eq!(documented, read);
    let rider = json!({"name": "my tube", "mass_kg": 80, "inertia_kgm2": [4, 8, 8],
        "spheres_m": [[0.4, 0, -0.13], [0, 0.4, -0.13], [-0.4, 0, -0.13], [0, -0.4, -0.13]],
        "sphere_radius_m": 0.13, "hull_radius_m": 0.15, "stiffness_n_per_m": 22000,
        "damping_ns_per_m2": 38000, "drag_area_m2": 0.48, "vehicle": "tube",
        "wetted_width_m": 1.06, "body_depth_m": 0.26, "hold_torque_nm": 0,
        "friction_factor": 0.5, "inflation_pressure_kpa": 13.8});
    assert_eq!(rider.as_object().map(|o| o.len()), Some(read.len()));
    assert!(c.validate("/components/schemas/Rider", &rider).is_empty());
    let r = slidecheck::rider::Rider::from_json(&rider, "options.rider").expect("read");
    assert!(r.inflated.is_some());
}

/// The operations the engine serves for `kind`: the shared ones under its
/// collection and one for each document it stores.
fn kind_operations(kind: slidecheck::service::jobs::JobKind) -> Vec<(&'static str, String)> {
    let base = kind.collection();
    let mut ops = vec![
        ("get", base.to_string()),
        ("post", base.to_string()),
        ("get", format!("{base}/{{id}}")),
        ("delete", format!("{base}/{{id}}")),
        ("get", format!("{base}/{{id}}/design")),
    ];
    let docs = kind.documents();
    if docs.series {
        ops.push(("get", format!("{base}/{{id}}/series")));
    }
    if docs.report {
        ops.push(("get", format!("{base}/{{id}}/report")));
    }
    ops
}

/// Every registered job kind's routes, derived from the kind as the engine
/// derives them, are documented and answered; and every job route the
/// document lists is a registered kind's. A new kind cannot be served
/// undocumented, nor documented unserved.
#[test]
fn every_registered_kind_has_its_routes_documented_and_served() {
    use slidecheck::service::jobs::kind::REGISTERED;
    let c = Checker::new();
    let documented = c.operations();
    let s = Server::start(|_| {});
    let mut served = BTreeSet::new();
    for &kind in REGISTERED {
        for (method, template) in kind_operations(kind) {
            assert!(
                documented.contains(&(method.to_string(), template.clone())),
                "{method} {template} ({kind} jobs) is not in openapi.yaml"
            );
            // A job that does not exist: the route answers 404 "no such job",
            // not the unmatched route's 404 nor a 405.
            let path = template.replace("{id}", "0123456789abcdef01234567");
            if method == "get" && template.contains("{id}") {
                let r = s.get(&path);
                assert_eq!(r.status, 404, "GET {path}: {}", r.text());
                assert!(
                    r.text().contains(&format!("no {kind} job")),
                    "GET {path}: {}",
                    r.text()
                );
            }
            served.insert((method.to_string(), template));
        }
    }
    let collections: Vec<&str> = REGISTERED.iter().map(|k| k.collection()).collect();
    for (method, path) in &documented {
        let is_job_route = collections
            .iter()
            .any(|c| path == c || path.starts_with(&format!("{c}/")));
        if is_job_route {
            assert!(
                served.contains(&(method.clone(), path.clone())),
                "{method} {path} is documented but no registered kind serves it"
            );
        }
    }
}
