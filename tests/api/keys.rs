//! API keys and job ownership through real HTTP: two client keys and an
//! admin, each seeing what it may; revoked and missing keys refused; keys
//! stored hashed; the legacy token in keys mode (docs/security.md).

use crate::harness::{Server, check_sample, database_for, id_of, key_book, slow_check, strings};
use crate::http::Response;
use crate::support::example_json;
use serde_json::{Value, json};
use slidecheck::service::keys::Role;

const SIMS: &str = "/api/v1/simulations";
const CHECKS: &str = "/api/v1/checks";

/// A key for `s`, created as `slidecheck keys create` does, while it runs.
fn key(s: &Server, name: &str, role: Role) -> (String, String) {
    let book = key_book(s.dir.path());
    let (row, key) = book
        .create(name, role)
        .unwrap_or_else(|e| panic!("create: {e}"));
    (row.id, key)
}

fn call(s: &Server, method: &str, path: &str, key: Option<&str>, body: Option<&Value>) -> Response {
    let auth = key.map(|k| format!("Bearer {k}"));
    let mut h = vec![("Content-Type", "application/json")];
    if let Some(a) = &auth {
        h.push(("Authorization", a.as_str()));
    }
    let text = body.map(Value::to_string);
    s.send(method, path, &h, text.as_deref().map(str::as_bytes))
}

fn ids(list: &Response) -> Vec<String> {
    strings(&list.json()["jobs"], "id")
}

#[test]
fn each_client_sees_only_its_own_jobs_and_the_admin_all() {
    let s = Server::start(|_| {});
    let (alice_id, alice) = key(&s, "alice", Role::Client);
    let (_, bob) = key(&s, "bob", Role::Client);
    let (_, root) = key(&s, "root", Role::Admin);
    let sim = json!({"design": example_json("family-short")});
    let post = |k: &str, path: &str, body: &Value| {
        let r = call(&s, "POST", &format!("{path}?wait=600"), Some(k), Some(body));
        assert_eq!(r.status, 200, "{}", r.text());
        r
    };
    let a_sim = post(&alice, SIMS, &sim);
    let a_check = post(&alice, CHECKS, &check_sample(1, 3));
    // The same design from bob is a new job of his: reuse never crosses owners.
    let b_sim = post(&bob, SIMS, &sim);
    assert_eq!(b_sim.json()["reused"], json!(false));
    assert_ne!(id_of(&b_sim), id_of(&a_sim));
    let again = post(&alice, SIMS, &sim);
    assert_eq!(again.json()["reused"], json!(true));
    assert_eq!(id_of(&again), id_of(&a_sim));

    let (a, c, b) = (id_of(&a_sim), id_of(&a_check), id_of(&b_sim));
    let alices = [
        format!("{SIMS}/{a}"),
        format!("{SIMS}/{a}?wait=1"),
        format!("{SIMS}/{a}/design"),
        format!("{SIMS}/{a}/series"),
        format!("{SIMS}/{a}/series?format=csv"),
        format!("{CHECKS}/{c}"),
        format!("{CHECKS}/{c}/design"),
        format!("{CHECKS}/{c}/report"),
    ];
    for path in &alices {
        assert_eq!(
            call(&s, "GET", path, Some(&alice), None).status,
            200,
            "{path}"
        );
        assert_eq!(
            call(&s, "GET", path, Some(&root), None).status,
            200,
            "{path}"
        );
        // Another client's job is not found, worded as one that does not exist.
        let r = call(&s, "GET", path, Some(&bob), None);
        assert_eq!(r.status, 404, "{path}");
        assert!(
            r.json()["detail"].as_str().unwrap_or("").starts_with("no "),
            "{}",
            r.text()
        );
    }
    let missing = call(
        &s,
        "GET",
        &format!("{SIMS}/0123456789abcdef01234567"),
        Some(&bob),
        None,
    );
    assert_eq!(missing.status, 404);
    assert_eq!(
        call(&s, "GET", &format!("{SIMS}/{a}"), Some(&bob), None).json()["title"],
        missing.json()["title"]
    );

    // Lists: each client its own, the admin all.
    assert_eq!(
        ids(&call(&s, "GET", SIMS, Some(&alice), None)),
        std::slice::from_ref(&a)
    );
    assert_eq!(
        ids(&call(&s, "GET", SIMS, Some(&bob), None)),
        std::slice::from_ref(&b)
    );
    assert_eq!(
        ids(&call(&s, "GET", CHECKS, Some(&bob), None)),
        Vec::<String>::new()
    );
    let all = ids(&call(&s, "GET", SIMS, Some(&root), None));
    assert!(all.contains(&a) && all.contains(&b), "{all:?}");
    assert_eq!(
        ids(&call(&s, "GET", CHECKS, Some(&root), None)),
        std::slice::from_ref(&c)
    );
    // A filter by another client's design finds nothing of theirs: a
    // confidential design's name or hash does not tell that it was checked.
    let check_hash = a_check.json()["design_sha256"]
        .as_str()
        .unwrap_or("")
        .to_string();
    let name = a_check.json()["design_name"]
        .as_str()
        .unwrap_or("")
        .replace(' ', "%20");
    for q in [
        format!("{CHECKS}?design_sha256={check_hash}"),
        format!("{CHECKS}?design_name={name}"),
    ] {
        assert_eq!(
            ids(&call(&s, "GET", &q, Some(&alice), None)),
            std::slice::from_ref(&c),
            "{q}"
        );
        assert_eq!(
            ids(&call(&s, "GET", &q, Some(&bob), None)),
            Vec::<String>::new(),
            "{q}"
        );
        assert_eq!(
            ids(&call(&s, "GET", &q, Some(&root), None)),
            std::slice::from_ref(&c),
            "{q}"
        );
    }

    // Cancel: only the owner (or the admin); others get 404, the job runs on.
    let slow = call(&s, "POST", CHECKS, Some(&alice), Some(&slow_check(7)));
    assert_eq!(slow.status, 202, "{}", slow.text());
    let path = format!("{CHECKS}/{}", id_of(&slow));
    assert_eq!(call(&s, "DELETE", &path, Some(&bob), None).status, 404);
    let st = call(&s, "GET", &path, Some(&alice), None).json()["status"].clone();
    assert!(st == "queued" || st == "running", "{st}");
    let cancelled = call(&s, "DELETE", &path, Some(&alice), None);
    assert_eq!(cancelled.status, 200, "{}", cancelled.text());
    assert_eq!(cancelled.json()["status"], "cancelled");

    // The owner's id is the key's, never shown in the job.
    assert!(!a_sim.text().contains(&alice_id));
}

#[test]
fn without_a_live_key_the_api_is_closed_but_the_page_needs_are_open() {
    let s = Server::start(|_| {});
    let (bob_id, bob) = key(&s, "bob", Role::Client);
    let design = json!({"design": example_json("family-short")});
    let protected = [
        ("GET", SIMS.to_string()),
        ("POST", SIMS.to_string()),
        ("GET", CHECKS.to_string()),
        ("POST", "/api/v1/geometry".to_string()),
        ("GET", format!("{SIMS}/0123456789abcdef01234567")),
        ("DELETE", format!("{CHECKS}/0123456789abcdef01234567")),
    ];
    // The last hex digit changed (to 1 when it is 0: "0" alone would leave
    // one key in 16 unchanged).
    let last = if bob.ends_with('0') { '1' } else { '0' };
    let forged = format!("{}{last}", &bob[..bob.len() - 1]);
    for (method, path) in &protected {
        for k in [None, Some("s3cret"), Some(forged.as_str())] {
            let r = call(&s, method, path, k, Some(&design));
            assert_eq!(r.status, 401, "{method} {path} {k:?}: {}", r.text());
            assert_eq!(r.header("content-type"), Some("application/problem+json"));
            assert_eq!(
                r.header("www-authenticate"),
                Some("Bearer realm=\"slidecheck\"")
            );
        }
    }
    for path in [
        "/healthz",
        "/api/v1/defaults",
        "/api/v1/examples",
        "/openapi.yaml",
    ] {
        assert_eq!(s.get(path).status, 200, "{path}");
    }
    assert_eq!(
        call(&s, "POST", "/api/v1/geometry", Some(&bob), Some(&design)).status,
        200
    );
    // Revoked: refused from the next request on, saying so.
    key_book(s.dir.path())
        .revoke(&bob_id)
        .unwrap_or_else(|e| panic!("revoke: {e}"));
    let r = call(&s, "GET", SIMS, Some(&bob), None);
    assert_eq!(r.status, 401);
    assert!(
        r.json()["detail"]
            .as_str()
            .unwrap_or("")
            .contains("revoked"),
        "{}",
        r.text()
    );
}

#[test]
fn keys_are_stored_hashed() {
    let s = Server::start(|_| {});
    let made: Vec<String> = (0..3)
        .map(|i| key(&s, &format!("k{i}"), Role::Client).1)
        .collect();
    assert_eq!(call(&s, "GET", SIMS, Some(&made[0]), None).status, 200);
    let dir = s.stop();
    let text = match database_for(dir.path()) {
        // PostgreSQL: every column of every row of the keys table.
        Some(url) => postgres::Client::connect(&url, postgres::NoTls)
            .and_then(|mut c| c.query_one("SELECT string_agg(k::TEXT, ' ') FROM keys k", &[]))
            .map(|r| r.get::<_, String>(0))
            .unwrap_or_else(|e| panic!("read keys: {e}")),
        None => {
            let mut bytes = Vec::new();
            for f in ["slidecheck.sqlite3", "slidecheck.sqlite3-wal"] {
                if let Ok(b) = std::fs::read(dir.path().join(f)) {
                    bytes.extend(b);
                }
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
    };
    for k in &made {
        let secret = k.rsplit('_').next().unwrap_or(k);
        assert!(!text.contains(secret), "a secret is in the database");
        let hash = slidecheck::service::keys::hash(k);
        assert!(text.contains(hash.as_str()), "its hash is");
    }
}

#[test]
fn require_keys_closes_the_api_before_any_key_and_the_legacy_token_is_an_admin() {
    let s = Server::start(|c| {
        c.require_keys = true;
        c.api_token = Some("s3cret".into());
    });
    assert_eq!(s.get(SIMS).status, 401);
    let body = json!({"design": example_json("family-short")});
    let mine = call(&s, "POST", SIMS, Some("s3cret"), Some(&body));
    assert_eq!(mine.status, 202, "{}", mine.text());
    let (_, carol) = key(&s, "carol", Role::Client);
    let path = format!("{SIMS}/{}", id_of(&mine));
    // A job submitted with the token belongs to no key: the token (an
    // admin) sees it, a client does not.
    assert_eq!(call(&s, "GET", &path, Some("s3cret"), None).status, 200);
    assert_eq!(call(&s, "GET", &path, Some(&carol), None).status, 404);
    assert_eq!(
        ids(&call(&s, "GET", SIMS, Some(&carol), None)),
        Vec::<String>::new()
    );
    assert_eq!(
        ids(&call(&s, "GET", SIMS, Some("s3cret"), None)),
        [id_of(&mine)]
    );
}
