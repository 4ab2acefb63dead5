//! The `Host` allowlist against DNS rebinding, and the security headers on
//! the page and the API (docs/security.md).

use crate::harness::Server;
use std::path::Path;

fn with_host(s: &Server, path: &str, host: &str) -> crate::http::Response {
    s.send("GET", path, &[("Host", host)], None)
}

#[test]
fn a_loopback_service_answers_only_its_own_names() {
    let s = Server::start(|_| {});
    let port = s.addr.port();
    for host in [
        format!("localhost:{port}"),
        format!("127.0.0.1:{port}"),
        "[::1]".into(),
    ] {
        assert_eq!(
            with_host(&s, "/api/v1/defaults", &host).status,
            200,
            "{host}"
        );
    }
    for host in [
        "evil.example",
        &format!("evil.example:{port}"),
        "localhost.evil.example",
    ] {
        let r = with_host(&s, "/api/v1/defaults", host);
        assert_eq!(r.status, 421, "{host}");
        assert_eq!(r.header("content-type"), Some("application/problem+json"));
        let detail = r.json()["detail"].as_str().unwrap_or("").to_string();
        assert!(
            detail.contains("Host") && detail.contains("--allowed-hosts"),
            "{detail}"
        );
        assert_eq!(r.header("x-content-type-options"), Some("nosniff"));
    }
    // Not a host and a port: an IP literal with text after it, a bad port.
    for host in [
        "[::1]evil",
        "[::1]evil:80",
        "localhost:80x",
        "localhost:1:2",
        "::1",
    ] {
        let r = with_host(&s, "/api/v1/defaults", host);
        assert_eq!(r.status, 421, "{host}: {}", r.text());
    }
    // Absolute form: the target's authority is the host, and the Host
    // header must be allowed too.
    for (target, host, want) in [
        (
            format!("http://localhost:{port}/api/v1/defaults"),
            "localhost",
            200,
        ),
        (
            "http://evil.example/api/v1/defaults".to_string(),
            "localhost",
            421,
        ),
        (
            format!("http://[::1]evil:{port}/api/v1/defaults"),
            "localhost",
            421,
        ),
        (
            format!("http://localhost:{port}/api/v1/defaults"),
            "evil.example",
            421,
        ),
    ] {
        let r = s.send("GET", &target, &[("Host", host)], None);
        assert_eq!(r.status, want, "{target} Host {host}: {}", r.text());
    }
    // Two Host headers: which one would count is ambiguous.
    let r = s.send(
        "GET",
        "/api/v1/defaults",
        &[("Host", "localhost"), ("Host", "evil.example")],
        None,
    );
    assert_eq!(r.status, 400, "{}", r.text());
    // The health probe answers whatever the name (a container asks on 127.0.0.1).
    assert_eq!(with_host(&s, "/healthz", "evil.example").status, 200);
}

#[test]
fn allowed_hosts_replace_the_default_and_star_turns_the_check_off() {
    let s = Server::start(|c| c.allowed_hosts = vec!["slides.example".into()]);
    assert_eq!(
        with_host(&s, "/api/v1/defaults", "slides.example:8443").status,
        200
    );
    assert_eq!(with_host(&s, "/api/v1/defaults", "localhost").status, 421);
    let any = Server::start(|c| c.allowed_hosts = vec!["*".into()]);
    assert_eq!(
        with_host(&any, "/api/v1/defaults", "evil.example").status,
        200
    );
}

#[test]
fn the_page_and_the_api_carry_csp_and_nosniff() {
    let static_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("static");
    let s = Server::start(|c| c.static_dir = static_dir.clone());
    for path in [
        "/",
        "/js/main.js",
        "/api/v1/defaults",
        "/healthz",
        "/api/v1/nothing-here",
    ] {
        let r = s.get(path);
        assert!(r.status == 200 || r.status == 404, "{path}: {}", r.status);
        assert_eq!(
            r.header("x-content-type-options"),
            Some("nosniff"),
            "{path}"
        );
        let csp = r.header("content-security-policy").unwrap_or_default();
        assert!(
            csp.contains("default-src 'self'")
                && csp.contains("script-src 'self';")
                && csp.contains("frame-ancestors 'none'"),
            "{path}: {csp}"
        );
        assert_eq!(r.header("x-frame-options"), Some("DENY"), "{path}");
        assert_eq!(r.header("referrer-policy"), Some("no-referrer"), "{path}");
    }
    // `script-src 'self'` allows no inline script: the page has none.
    let page = s.get("/").text();
    assert!(page.contains("<script src=\"js/errors.js\">"), "{page}");
    let inline = page
        .match_indices("<script")
        .filter(|(i, _)| !page[*i..].split('>').next().unwrap_or("").contains("src="))
        .count();
    assert_eq!(inline, 0, "inline scripts in index.html");
}
