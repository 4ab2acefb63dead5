//! The `Host` allowlist (against DNS rebinding) and the security headers on
//! every answer (docs/security.md).
//!
//! DNS rebinding: a page on `evil.example` makes its name resolve to
//! 127.0.0.1, then its scripts talk to a service on the user's loopback as
//! "same origin". The browser still sends `Host: evil.example`, so a service
//! that answers only its own names defeats it. On a loopback address the
//! default allows `localhost`, `127.0.0.1` and `[::1]` on any port; on other
//! addresses there is no check unless `--allowed-hosts` names them.

use super::problem::Problem;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::net::SocketAddr;
use std::sync::Arc;

/// Names a loopback service answers to by default.
pub const LOOPBACK_NAMES: [&str; 3] = ["localhost", "127.0.0.1", "[::1]"];

/// The `Host` values a service answers; each entry a name (any port) or
/// `name:port` (that port only), compared without case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AllowedHosts(Vec<String>);

impl AllowedHosts {
    /// The allowlist for a service bound to `bound`: `given` when not empty
    /// (`*` turns the check off), else the loopback names on a loopback
    /// address, else none (no check).
    pub fn resolve(given: &[String], bound: SocketAddr) -> Option<AllowedHosts> {
        if given.iter().any(|h| h == "*") {
            return None;
        }
        if !given.is_empty() {
            return Some(AllowedHosts(
                given.iter().map(|h| h.to_ascii_lowercase()).collect(),
            ));
        }
        bound
            .ip()
            .is_loopback()
            .then(|| AllowedHosts(LOOPBACK_NAMES.iter().map(|h| (*h).to_string()).collect()))
    }

    /// Whether `host` (a `Host` header value, or the authority of an
    /// absolute-form target) is on the list. A value that is not a host with
    /// an optional port (`[::1]evil`, `a.example:80x`, `a:b:c`) is not.
    pub fn allows(&self, host: &str) -> bool {
        let host = host.trim().to_ascii_lowercase();
        let Some((name, port)) = split_host(&host) else {
            return false;
        };
        let with_port = port.map(|p| format!("{name}:{p}"));
        self.0
            .iter()
            .any(|e| *e == name || with_port.as_deref() == Some(e.as_str()))
    }

    pub fn names(&self) -> &[String] {
        &self.0
    }
}

/// `host` (RFC 9110 `Host` = uri-host [ ":" port ]) as its name and port:
/// `[::1]:8080` -> (`[::1]`, 8080), `a.example` -> (`a.example`, none).
/// `None` for anything else: text after an IP literal's `]` that is not a
/// port, a port that is not 1-5 digits, an empty name, or a bare `:` in a
/// name (an IPv6 address outside brackets).
fn split_host(host: &str) -> Option<(&str, Option<u16>)> {
    let (name, rest) = if host.starts_with('[') {
        let end = host.find(']')?;
        (&host[..=end], &host[end + 1..])
    } else {
        match host.find(':') {
            Some(i) => (&host[..i], &host[i..]),
            None => (host, ""),
        }
    };
    let port = match rest.strip_prefix(':') {
        None if rest.is_empty() => None,
        None => return None,
        Some(p) if (1..=5).contains(&p.len()) && p.bytes().all(|b| b.is_ascii_digit()) => {
            Some(p.parse::<u16>().ok()?)
        }
        Some(_) => return None,
    };
    let valid_name = name.len() > 2 && name.starts_with('[')
        || (!name.is_empty()
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"-._~".contains(&b)));
    valid_name.then_some((name, port))
}

/// The middleware: 421 for a `Host` not on the list, 400 for none at all
/// or for two. A request in absolute form (`GET http://name/path`) is
/// judged by its target's authority, which RFC 9112 (section 3.2.2) says
/// stands for the host, and by its `Host` header too: both must be allowed.
pub async fn check_host(
    State(allowed): State<Arc<AllowedHosts>>,
    req: Request,
    next: Next,
) -> Response {
    // A container's or an orchestrator's probe asks on 127.0.0.1 or the
    // pod's address whatever the list; the probes show no job.
    if matches!(req.uri().path(), "/healthz" | "/livez" | "/readyz") {
        return next.run(req).await;
    }
    let hosts: Vec<String> = req
        .headers()
        .get_all(header::HOST)
        .iter()
        .map(|v| v.to_str().unwrap_or("(not text)").to_string())
        .collect();
    if hosts.len() > 1 {
        return Problem::new(
            StatusCode::BAD_REQUEST,
            "missing-host",
            "Host header given twice",
            "a request carries one Host header".into(),
        )
        .into_response();
    }
    let target = req.uri().authority().map(|a| a.as_str().to_string());
    let named: Vec<&String> = target.iter().chain(hosts.iter()).collect();
    if named.is_empty() {
        return Problem::new(
            StatusCode::BAD_REQUEST,
            "missing-host",
            "Host header missing",
            "the Host header is required by this service".into(),
        )
        .into_response();
    }
    match named.into_iter().find(|h| !allowed.allows(h)) {
        None => next.run(req).await,
        Some(h) => Problem::new(
            StatusCode::MISDIRECTED_REQUEST,
            "misdirected-request",
            "Host not allowed",
            format!(
                "the host {h:?} (the Host header, or the request target's authority) is not \
                 one this service answers ({}); start it with --allowed-hosts naming the host \
                 clients use",
                allowed.names().join(", ")
            ),
        )
        .into_response(),
    }
}

/// The page's policy: its own scripts only (no inline script, no eval);
/// inline styles are allowed for the colour swatches and the check report's
/// inline CSS and SVG; no framing, no plugins, no `<base>` tricks.
pub const CSP: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; \
img-src 'self' data: blob:; object-src 'none'; base-uri 'none'; form-action 'self'; \
frame-ancestors 'none'";

/// The middleware: `nosniff`, the CSP, no referrer and no framing on every
/// answer (API answers too: a JSON body must never be sniffed into HTML).
pub async fn security_headers(req: Request, next: Next) -> Response {
    let mut res = next.run(req).await;
    let h = res.headers_mut();
    for (name, value) in [
        (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        (header::CONTENT_SECURITY_POLICY, CSP),
        (header::REFERRER_POLICY, "no-referrer"),
        (header::X_FRAME_OPTIONS, "DENY"),
    ] {
        h.entry(name).or_insert(HeaderValue::from_static(value));
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn addr(s: &str) -> SocketAddr {
        s.parse().unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    #[test]
    fn the_default_follows_the_bound_address() {
        let lo = AllowedHosts::resolve(&[], addr("127.0.0.1:8080")).unwrap_or_else(|| panic!());
        for ok in ["localhost:8080", "127.0.0.1:1", "[::1]:9", "LOCALHOST"] {
            assert!(lo.allows(ok), "{ok}");
        }
        for bad in [
            "evil.example",
            "evil.example:8080",
            "localhost.evil.example",
            "[::1]evil",
            "[::1]evil:80",
            "[::1]:80x",
            "localhost:",
            "localhost:123456",
            "localhost:8080:1",
            "localhost@evil.example",
            "::1",
            "[::1",
            "",
        ] {
            assert!(!lo.allows(bad), "{bad}");
        }
        assert!(AllowedHosts::resolve(&[], addr("[::1]:0")).is_some());
        assert_eq!(AllowedHosts::resolve(&[], addr("0.0.0.0:8080")), None);
        assert_eq!(
            AllowedHosts::resolve(&["*".into()], addr("127.0.0.1:1")),
            None
        );
        let given = AllowedHosts::resolve(&["slides.example:443".into()], addr("0.0.0.0:1"))
            .unwrap_or_else(|| panic!());
        assert!(given.allows("slides.example:443"));
        assert!(!given.allows("slides.example:80"));
        assert!(!given.allows("localhost"));
    }
}
