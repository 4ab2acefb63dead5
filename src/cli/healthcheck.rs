//! `slidecheck healthcheck`: asks a running service's `/healthz` (or, with
//! `--probe`, `/livez` or `/readyz`) and exits 0 when it answers 200, 1
//! otherwise: the Docker image's HEALTHCHECK, which has no curl. Plain
//! HTTP/1.1 over a socket, with a timeout, so it cannot hang.

use clap::Args;
use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Args)]
pub struct HealthcheckArgs {
    /// The service's address, as `serve --addr` (0.0.0.0 is asked on 127.0.0.1).
    #[arg(
        long,
        env = "SLIDECHECK_ADDR",
        default_value = super::serve::DEFAULT_ADDR,
        value_name = "HOST:PORT"
    )]
    addr: String,
    /// How long to wait for the answer (s).
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    timeout: f64,
    /// What to ask: health (/healthz: answering, storage included), live
    /// (/livez: the process answers, for a probe that restarts it) or ready
    /// (/readyz: storage takes writes and no drain has begun, for a probe
    /// that sends it requests).
    #[arg(long, value_enum, default_value = "health")]
    probe: Probe,
}

/// The route a probe asks.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Probe {
    Health,
    Live,
    Ready,
}

impl Probe {
    fn path(self) -> &'static str {
        match self {
            Probe::Health => "/healthz",
            Probe::Live => "/livez",
            Probe::Ready => "/readyz",
        }
    }
}

/// Exit 0 on `200 OK` from the probe's route, 1 on anything else (printed
/// to standard error).
pub fn healthcheck(a: &HealthcheckArgs) -> Result<ExitCode, super::Invalid> {
    let addr = a.addr.replace("0.0.0.0", "127.0.0.1");
    if !(a.timeout > 0.0 && a.timeout <= 600.0) {
        return Err(super::Invalid(format!(
            "--timeout: {} s is not in (0, 600]",
            a.timeout
        )));
    }
    let path = a.probe.path();
    match ask(&addr, path, Duration::from_secs_f64(a.timeout)) {
        Ok(status) if status.starts_with("HTTP/1.1 200") => Ok(ExitCode::SUCCESS),
        Ok(status) => {
            eprintln!("slidecheck: {addr}{path} answered {status}");
            Ok(ExitCode::from(1))
        }
        Err(e) => {
            eprintln!("slidecheck: {addr}{path}: {e}");
            Ok(ExitCode::from(1))
        }
    }
}

/// The status line of `GET path` at `addr`.
fn ask(addr: &str, path: &str, timeout: Duration) -> std::io::Result<String> {
    let sock = addr
        .to_socket_addrs()?
        .next()
        .ok_or_else(|| std::io::Error::other("no address"))?;
    let mut s = TcpStream::connect_timeout(&sock, timeout)?;
    s.set_read_timeout(Some(timeout))?;
    s.set_write_timeout(Some(timeout))?;
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )?;
    let mut head = Vec::new();
    let mut buf = [0u8; 512];
    while !head.contains(&b'\n') && head.len() < 4096 {
        let n = s.read(&mut buf)?;
        if n == 0 {
            break;
        }
        head.extend_from_slice(&buf[..n]);
    }
    let text = String::from_utf8_lossy(&head);
    Ok(text.lines().next().unwrap_or("").trim().to_string())
}

impl super::Deferred for HealthcheckArgs {}
