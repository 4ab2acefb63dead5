//! `slidecheck serve` set from the environment (every flag has a
//! `SLIDECHECK_*` variable), `slidecheck healthcheck`, and the completions
//! and man page (docs/contract.md, "Command line").

use crate::support::{command, scratch, slidecheck_with, text};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::Stdio;

/// A `slidecheck serve` started for a test, stopped when dropped.
pub struct Served {
    child: std::process::Child,
    addr: String,
}

impl Served {
    /// Starts `serve` with `args`, in `cwd`, with `env`, and reads the
    /// address it listens on.
    pub fn start(args: &[&str], cwd: &str, env: &[(&str, &str)]) -> Served {
        let mut child = command(&[&["serve"], args].concat())
            .current_dir(cwd)
            .envs(env.iter().copied())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("serve starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().expect("stdout"))
            .read_line(&mut line)
            .expect("a line");
        let addr = line
            .trim()
            .strip_prefix("listening on http://")
            .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
            .to_string();
        Served { child, addr }
    }

    /// The answer to GET `path`: status line, headers and body.
    pub fn get(&self, path: &str) -> String {
        self.get_as(path, None)
    }

    /// The answer to GET `path` with `Authorization: Bearer <key>`, if given.
    pub fn get_as(&self, path: &str, key: Option<&str>) -> String {
        let mut s = TcpStream::connect(&self.addr).expect("connects");
        let auth = key.map_or(String::new(), |k| format!("Authorization: Bearer {k}\r\n"));
        write!(
            s,
            "GET {path} HTTP/1.1\r\nHost: localhost\r\n{auth}Connection: close\r\n\r\n"
        )
        .expect("request");
        let mut answer = String::new();
        s.read_to_string(&mut answer).expect("answer");
        answer
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Started with no flags but `SLIDECHECK_ADDR` and `SLIDECHECK_DATA` (and a
/// queue capacity), the service listens where they say and answers; a bad
/// value in a variable is refused, naming the flag, with exit 2.
#[test]
fn serve_takes_its_settings_from_the_environment() {
    let data = scratch("serve-env-data");
    let _ = std::fs::remove_dir_all(&data);
    let env = [
        ("SLIDECHECK_ADDR", "127.0.0.1:0"),
        ("SLIDECHECK_DATA", data.as_str()),
        ("SLIDECHECK_QUEUE_CAPACITY", "7"),
    ];
    let served = Served::start(&[], env!("CARGO_MANIFEST_DIR"), &env);
    let answer = served.get("/healthz");
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    assert!(
        std::path::Path::new(&data).exists(),
        "the data directory is the variable's"
    );
    drop(served);
    let o = slidecheck_with(&["serve"], &[("SLIDECHECK_QUEUE_CAPACITY", "many")], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("--queue-capacity"),
        "{}",
        text(&o.stderr)
    );
}

/// `slidecheck healthcheck` (the Docker image's HEALTHCHECK) exits 0 while
/// the service answers, by `--addr` or `SLIDECHECK_ADDR`, and 1 once it is
/// gone, naming `/healthz`.
#[test]
fn healthcheck_says_by_its_exit_code_whether_the_service_answers() {
    let data = scratch("serve-health-data");
    let served = Served::start(
        &["--addr", "127.0.0.1:0", "--data", &data],
        env!("CARGO_MANIFEST_DIR"),
        &[],
    );
    let addr = served.addr.clone();
    let up = slidecheck_with(&["healthcheck", "--addr", &addr], &[], None);
    let up_env = slidecheck_with(&["healthcheck"], &[("SLIDECHECK_ADDR", &addr)], None);
    // The probes the Dockerfile and compose.yaml run, as they write them.
    let probes = [dockerfile_probe(), compose_probe()].map(|args| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        (
            args.join(" "),
            slidecheck_with(&[&args[..], &["--addr", &addr]].concat(), &[], None),
        )
    });
    drop(served);
    assert_eq!(up.status.code(), Some(0), "{}", text(&up.stderr));
    assert_eq!(up_env.status.code(), Some(0), "{}", text(&up_env.stderr));
    for (args, out) in &probes {
        assert_eq!(out.status.code(), Some(0), "{args}: {}", text(&out.stderr));
    }
    assert!(probes[0].0.contains("--probe live"), "{}", probes[0].0);
    assert!(probes[1].0.contains("--probe ready"), "{}", probes[1].0);
    let down = slidecheck_with(
        &["healthcheck", "--addr", &addr, "--timeout", "2"],
        &[],
        None,
    );
    assert_eq!(down.status.code(), Some(1));
    assert!(
        text(&down.stderr).contains("/healthz"),
        "{}",
        text(&down.stderr)
    );
}

/// Shell completions and the man page, from the same flag definitions.
#[test]
fn completions_and_the_man_page_come_from_the_flags() {
    for shell in ["bash", "zsh", "fish"] {
        let o = slidecheck_with(&["completions", shell], &[], None);
        assert_eq!(o.status.code(), Some(0), "{shell}");
        let script = text(&o.stdout);
        for word in ["simulate", "check", "serve", "friction", "max-body-bytes"] {
            assert!(script.contains(word), "{shell} completion lacks {word}");
        }
    }
    let o = slidecheck_with(&["completions", "tcsh"], &[], None);
    assert_eq!(o.status.code(), Some(2), "an unknown shell is refused");
    let man = slidecheck_with(&["man"], &[], None);
    assert_eq!(man.status.code(), Some(0));
    let page = text(&man.stdout);
    assert!(
        page.contains(".TH slidecheck 1") && page.contains("slidecheck\\-simulate(1)"),
        "{page}"
    );
}

/// The top page refers to `slidecheck-simulate(1)` and the others: each of
/// them exists, printed by `man COMMAND` and written by `man --dir`.
#[test]
fn every_page_the_top_man_page_refers_to_exists() {
    let sim = slidecheck_with(&["man", "simulate"], &[], None);
    assert_eq!(sim.status.code(), Some(0), "{}", text(&sim.stderr));
    let page = text(&sim.stdout);
    assert!(page.contains(".TH slidecheck-simulate 1"), "{page}");
    assert!(
        page.contains("\\-\\-friction"),
        "simulate's own flags: {page}"
    );
    let create = slidecheck_with(&["man", "keys", "create"], &[], None);
    assert_eq!(create.status.code(), Some(0), "{}", text(&create.stderr));
    assert!(text(&create.stdout).contains(".TH slidecheck-keys-create 1"));
    let unknown = slidecheck_with(&["man", "simulat"], &[], None);
    assert_eq!(unknown.status.code(), Some(2));
    let why = text(&unknown.stderr);
    assert!(
        why.contains("\"simulat\"") && why.contains("simulate, check"),
        "{why}"
    );

    let dir = scratch("man-pages");
    let _ = std::fs::remove_dir_all(&dir);
    let all = slidecheck_with(&["man", "--dir", &dir], &[], None);
    assert_eq!(all.status.code(), Some(0), "{}", text(&all.stderr));
    let top = std::fs::read_to_string(format!("{dir}/slidecheck.1")).expect("the top page");
    // Every "slidecheck-NAME(1)" the top page names is a file written.
    let named: Vec<&str> = top
        .split("slidecheck\\-")
        .skip(1)
        .filter_map(|rest| rest.split_once("(1)").map(|(name, _)| name))
        .collect();
    assert!(
        named.len() >= 7,
        "the top page lists the commands: {named:?}"
    );
    for name in named {
        let file = format!("{dir}/slidecheck-{}.1", name.replace("\\-", "-"));
        assert!(std::path::Path::new(&file).exists(), "{file} is missing");
    }
    for listed in text(&all.stdout).lines() {
        assert!(std::path::Path::new(listed).exists(), "{listed}");
    }
}

/// `slidecheck completions bash | head` and the like: a reader that stops
/// early ends the process by SIGPIPE, as it ends other tools, without a
/// panic's message or exit code.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let design = crate::support::example_path("family-short");
    for args in [
        vec!["completions", "bash"],
        vec!["man"],
        vec!["simulate", design.as_str()],
    ] {
        // The reading end is closed before the process starts, so its
        // first write meets a closed pipe however little it writes.
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader);
        let o = command(&args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .expect("the binary runs");
        let err = text(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            o.status.signal(),
            Some(libc::SIGPIPE),
            "{args:?}: {:?} {err}",
            o.status
        );
    }
}

/// Started outside the repository with no --static-dir, the service finds
/// the review page (in the source tree it was built from); pointed at a
/// folder without it, `/` says how to start it.
#[test]
fn a_service_started_elsewhere_finds_its_page_or_says_how() {
    let elsewhere = scratch("serve-elsewhere");
    let _ = std::fs::remove_dir_all(&elsewhere);
    std::fs::create_dir_all(&elsewhere).expect("a folder");
    let data = format!("{elsewhere}/data");
    let args = ["--addr", "127.0.0.1:0", "--data", data.as_str()];
    let page = Served::start(&args, &elsewhere, &[]).get("/");
    assert!(page.starts_with("HTTP/1.1 200"), "{page}");
    assert!(
        page.contains("id=\"design-text\""),
        "the review page itself"
    );
    let empty = format!("{elsewhere}/nothing");
    std::fs::create_dir_all(&empty).expect("a folder");
    let note = Served::start(&args, &elsewhere, &[("SLIDECHECK_STATIC_DIR", &empty)]).get("/");
    assert!(note.starts_with("HTTP/1.1 200"), "{note}");
    assert!(note.contains("--static-dir"), "{note}");
}

/// Polls GET `path` until its status line starts with `want`, for at most
/// a minute (an event, not a clock: the wait ends as soon as it is seen).
fn until_status(served: &Served, path: &str, want: &str) -> String {
    let start = std::time::Instant::now();
    loop {
        let answer = served.get(path);
        if answer.starts_with(want) {
            return answer;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(60),
            "{path} never answered {want}: {answer}"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Waits for the served process to exit, for at most a minute.
fn exit_of(served: &mut Served) -> std::process::ExitStatus {
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = served.child.try_wait().expect("the child") {
            return status;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(60),
            "still running a minute after the signal"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

fn sigterm(served: &Served) {
    let pid = served.child.id() as libc::pid_t;
    // SAFETY: signalling a child this test started and has not reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
}

/// `/livez` and `/readyz` answer 200 on a running service. After SIGTERM
/// with `--drain 3`, `/readyz` answers 503 `draining` while `/livez`,
/// `/healthz` and the API still answer, and `healthcheck --probe ready`
/// exits 1 where `--probe live` exits 0; the process ends once the drain
/// is over, not before, and exits 0.
#[test]
fn sigterm_fails_readiness_for_the_drain_time_before_the_service_stops() {
    let data = scratch("serve-drain-data");
    let mut served = Served::start(
        &["--addr", "127.0.0.1:0", "--data", &data, "--drain", "3"],
        env!("CARGO_MANIFEST_DIR"),
        &[],
    );
    let addr = served.addr.clone();
    let probe = |p: &str| {
        slidecheck_with(&["healthcheck", "--addr", &addr, "--probe", p], &[], None)
            .status
            .code()
    };
    let live = served.get("/livez");
    assert!(
        live.starts_with("HTTP/1.1 200") && live.contains(r#""status":"ok""#),
        "{live}"
    );
    let ready = served.get("/readyz");
    assert!(
        ready.starts_with("HTTP/1.1 200") && ready.contains(r#""status":"ready""#),
        "{ready}"
    );
    assert_eq!(
        (probe("live"), probe("ready"), probe("health")),
        (Some(0), Some(0), Some(0))
    );

    let signalled = std::time::Instant::now();
    sigterm(&served);
    let draining = until_status(&served, "/readyz", "HTTP/1.1 503");
    assert!(draining.contains(r#""status":"draining""#), "{draining}");
    assert!(served.get("/livez").starts_with("HTTP/1.1 200"));
    assert!(served.get("/healthz").starts_with("HTTP/1.1 200"));
    assert!(served.get("/api/v1/examples").starts_with("HTTP/1.1 200"));
    assert_eq!((probe("ready"), probe("live")), (Some(1), Some(0)));

    let status = exit_of(&mut served);
    assert!(
        signalled.elapsed() >= std::time::Duration::from_secs(3),
        "stopped {:.2} s after SIGTERM, within its 3 s drain",
        signalled.elapsed().as_secs_f64()
    );
    assert!(status.success(), "{status:?}");
}

/// A second SIGTERM ends a long drain at once: the service stops.
#[test]
fn a_second_sigterm_ends_the_drain() {
    let data = scratch("serve-drain-cut-data");
    let mut served = Served::start(
        &["--addr", "127.0.0.1:0", "--data", &data, "--drain", "600"],
        env!("CARGO_MANIFEST_DIR"),
        &[],
    );
    sigterm(&served);
    until_status(&served, "/readyz", "HTTP/1.1 503");
    sigterm(&served);
    let status = exit_of(&mut served);
    assert!(status.success(), "{status:?}");
}

/// The Dockerfile's `HEALTHCHECK ... CMD [..]`, after the program name.
fn dockerfile_probe() -> Vec<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Dockerfile"))
        .expect("the Dockerfile");
    let from = text.find("HEALTHCHECK").expect("a HEALTHCHECK");
    let rest = &text[from..];
    let cmd = &rest[rest.find("CMD [").expect("its CMD") + 4..];
    let array = &cmd[..=cmd.find(']').expect("the array's end")];
    let args: Vec<String> = serde_json::from_str(array).expect("a JSON array");
    assert_eq!(args.first().map(String::as_str), Some("slidecheck"));
    args[1..].to_vec()
}

/// compose.yaml's health check of the slidecheck instances, after `CMD` and
/// the program name.
fn compose_probe() -> Vec<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/compose.yaml"))
        .expect("compose.yaml");
    let mut doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).expect("YAML");
    doc.apply_merge().expect("merge keys");
    let test = &doc["services"]["slidecheck-a"]["healthcheck"]["test"];
    let args: Vec<String> = test
        .as_sequence()
        .expect("a list")
        .iter()
        .map(|v| v.as_str().expect("text").to_string())
        .collect();
    assert_eq!(&args[..2], ["CMD", "slidecheck"]);
    args[2..].to_vec()
}
