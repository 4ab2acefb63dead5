//! Fair shares of the bounded resources behind the connections: the parse
//! slots of request bodies, and the turns and memory of large answers. A
//! flood of heavy bodies or large answers from other clients must not make
//! a small request wait for all of them. Each test judges by the order of
//! events (how much of the flood is still unanswered when the small request
//! is answered), not by a clock, so a slow machine changes nothing; the
//! latencies are printed.

use crate::harness::Server;
use crate::http::{self, connect_from};
use crate::support::example_json;
use std::io::{Read, Write};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

/// A dense CAD export of a 200 m helix: `n` points of CSV (2.35 MB for 100,000).
fn dense_csv(n: usize) -> String {
    let mut csv = String::from("x,y,z\n");
    for i in 0..n {
        let t = i as f64 / (n - 1) as f64 * 200.0;
        let a = t / 8.0;
        csv.push_str(&format!(
            "{:.4},{:.4},{:.4}\n",
            8.0 * a.cos(),
            8.0 * a.sin(),
            -0.1 * t
        ));
    }
    csv
}

/// Reads one whole answer from `c` (it is sent with `Connection: close`)
/// and gives its status.
fn status_of(c: &mut std::net::TcpStream) -> u16 {
    let mut raw = Vec::new();
    let _ = c.read_to_end(&mut raw);
    String::from_utf8_lossy(&raw[..raw.len().min(16)])
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

/// `clients` heavy bodies from as many addresses (127.0.0.10...), each sent
/// but for its last byte, then all finished at once; returns the threads
/// (each gives its answer's status) and the count of answers received.
fn heavy_bodies(
    addr: SocketAddr,
    clients: usize,
    body: Arc<String>,
) -> (Vec<std::thread::JoinHandle<u16>>, Arc<AtomicUsize>) {
    let ready = Arc::new(Barrier::new(clients + 1));
    let answered = Arc::new(AtomicUsize::new(0));
    let threads = (0..clients)
        .map(|i| {
            let (ready, answered, body) = (ready.clone(), answered.clone(), body.clone());
            std::thread::spawn(move || {
                let mut c = connect_from(10 + i as u8, addr).unwrap_or_else(|e| panic!("{e}"));
                c.set_read_timeout(Some(Duration::from_secs(300)))
                    .unwrap_or_else(|e| panic!("{e}"));
                let head = format!(
                    "POST /api/v1/geometry?tube_radius_m=0.5 HTTP/1.1\r\nHost: localhost\r\n\
                     Connection: close\r\nContent-Type: text/csv\r\nContent-Length: {}\r\n\r\n",
                    body.len()
                );
                let bytes = body.as_bytes();
                let (most, last) = bytes.split_at(bytes.len() - 1);
                let sent = c
                    .write_all(head.as_bytes())
                    .and_then(|()| c.write_all(most));
                ready.wait();
                let status = match sent.and_then(|()| c.write_all(last)) {
                    Ok(()) => status_of(&mut c),
                    Err(_) => 0,
                };
                answered.fetch_add(1, Ordering::SeqCst);
                status
            })
        })
        .collect();
    ready.wait();
    (threads, answered)
}

#[test]
fn a_small_post_goes_through_while_heavy_bodies_wait_for_the_parse_slots() {
    let s = Server::start(|c| c.workers = 1);
    let heavy = 16;
    let body = Arc::new(dense_csv(100_000));
    let (threads, answered) = heavy_bodies(s.addr, heavy, body.clone());
    // Let the heavy bodies arrive and queue for the four slots.
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    let small = serde_json::json!({"design": example_json("family-short")});
    let r =
        http::post_json(s.addr, "/api/v1/simulations", &small).unwrap_or_else(|e| panic!("{e}"));
    let took = t0.elapsed();
    let pending = heavy - answered.load(Ordering::SeqCst);
    assert_eq!(r.status, 202, "{}", r.text());
    let statuses: Vec<u16> = threads.into_iter().map(|t| t.join().unwrap_or(0)).collect();
    println!(
        "a small POST among {heavy} heavy {:.2} MB bodies: 202 in {:.0} ms, {pending} heavy ones \
         still unanswered then; theirs: {statuses:?}",
        body.len() as f64 / 1e6,
        took.as_secs_f64() * 1000.0
    );
    // Served ahead of the queue: before, it waited behind every heavy body
    // that had arrived first (a FIFO of four slots), so at most the last
    // few were still being parsed when it was answered.
    assert!(
        pending >= heavy / 2,
        "only {pending} of {heavy} heavy bodies were still waiting when the small one was answered"
    );
    // The heavy ones are parsed too, or refused as the contract allows.
    assert!(
        statuses.iter().all(|s| matches!(s, 200 | 503)),
        "{statuses:?}"
    );
    assert!(
        statuses.iter().filter(|s| **s == 200).count() >= 4,
        "{statuses:?}"
    );
}

/// A connection from 127.0.0.`n` with a small receive buffer: what it does
/// not read stays on the server's side.
fn small_window_from(n: u8, to: SocketAddr) -> std::net::TcpStream {
    use socket2::{Domain, Socket, Type};
    let s = Socket::new(Domain::IPV4, Type::STREAM, None).unwrap_or_else(|e| panic!("{e}"));
    s.set_recv_buffer_size(16 * 1024)
        .unwrap_or_else(|e| panic!("{e}"));
    s.bind(&SocketAddr::from(([127, 0, 0, n], 0)).into())
        .unwrap_or_else(|e| panic!("{e}"));
    s.connect(&to.into()).unwrap_or_else(|e| panic!("{e}"));
    s.into()
}

#[test]
fn a_small_get_is_answered_while_32_clients_read_large_series() {
    let s = Server::start(|c| c.workers = 1);
    let big = crate::harness::big_series_job(&s);
    let small = s.post(
        "/api/v1/simulations?wait=600",
        &serde_json::json!({"design": example_json("family-short")}),
    );
    assert_eq!(small.status, 200, "{}", small.text());
    let small_path = format!("/api/v1/simulations/{}", crate::harness::id_of(&small));
    // 32 clients, each asking for the series in a form of its own (CSV at a
    // step of its own), so that none is served from another's answer.
    let clients = 32;
    let go = Arc::new(Barrier::new(clients + 1));
    let answered = Arc::new(AtomicUsize::new(0));
    let addr = s.addr;
    let flood: Vec<_> = (0..clients)
        .map(|i| {
            let (go, answered, big) = (go.clone(), answered.clone(), big.clone());
            std::thread::spawn(move || {
                go.wait();
                let path = format!(
                    "/api/v1/simulations/{big}/series?format=csv&step_m={}",
                    0.01 + i as f64 * 1e-4
                );
                let r = http::request_from(10 + i as u8, addr, "GET", &path, None);
                answered.fetch_add(1, Ordering::SeqCst);
                r.map(|r| (r.status, r.body.len())).unwrap_or((0, 0))
            })
        })
        .collect();
    go.wait();
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    let r = http::get(addr, &small_path).unwrap_or_else(|e| panic!("{e}"));
    let took = t0.elapsed();
    let pending = clients - answered.load(Ordering::SeqCst);
    assert_eq!(r.status, 200, "{}", r.text());
    let got: Vec<(u16, usize)> = flood
        .into_iter()
        .map(|t| t.join().unwrap_or((0, 0)))
        .collect();
    println!(
        "a small job document among {clients} large series reads: 200 in {:.0} ms with \
         {pending} of them unanswered; theirs: {:?}",
        took.as_secs_f64() * 1000.0,
        got.iter().map(|g| g.0).collect::<Vec<_>>()
    );
    // Before, the document took a build turn behind the series' builds.
    assert!(
        pending >= clients / 2,
        "only {pending} of {clients} series reads were unanswered when the small one was"
    );
    assert!(got.iter().all(|(st, _)| matches!(st, 200 | 503)), "{got:?}");
}

#[test]
fn a_thousand_long_polls_woken_by_a_big_result_are_all_answered_and_small_gets_go_through() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let bin =
        crate::harness::Binary::start(dir.path(), &["--workers", "1", "--max-answer-memory", "32"]);
    let small = http::post_json(
        bin.addr,
        "/api/v1/simulations?wait=600",
        &serde_json::json!({"design": example_json("family-short")}),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let small_path = format!("/api/v1/simulations/{}", crate::harness::id_of(&small));
    // A check of 10,000 rides down a short straight: a result of about 4 MB,
    // as large as the kernel's socket buffers, so that an unread answer
    // stalls and holds what it holds.
    let check = serde_json::json!({"design": {"name": "Short straight", "tube_radius_m": 0.5,
        "friction": 0.08,
        "start": {"position_m": [0, 0, 3], "heading_deg": 90, "slope_deg": -20},
        "elements": [{"type": "straight", "length_m": 6}]},
        "options": {"sample": {"count": 10000, "seed": 3}}});
    let id = crate::harness::id_of(
        &http::post_json(bin.addr, "/api/v1/checks", &check).unwrap_or_else(|e| panic!("{e}")),
    );
    let floor = bin.peak_rss_kib();
    // 1,100 long polls from 70 addresses (at most 16 each, the share) that
    // read nothing until the check ends: each is answered with its result.
    let polls = 1100;
    let request = format!("GET /api/v1/checks/{id}?wait=600 HTTP/1.1\r\nHost: localhost\r\n\r\n");
    let mut conns: Vec<std::net::TcpStream> = (0..polls)
        .map(|i| {
            let mut c = small_window_from(10 + (i % 70) as u8, bin.addr);
            c.write_all(request.as_bytes())
                .unwrap_or_else(|e| panic!("{e}"));
            c
        })
        .collect();
    let doc = crate::harness::poll_job(
        bin.addr,
        &format!("/api/v1/checks/{id}"),
        crate::harness::EVENTUALLY,
        |s| s == "done",
    );
    assert_eq!(doc["status"], "done", "{doc}");
    let bytes = doc.to_string().len();
    // While the woken polls are answered: small GETs of a job document.
    let mut worst = Duration::ZERO;
    for _ in 0..10 {
        let t0 = Instant::now();
        let r = http::get(bin.addr, &small_path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.status, 200, "{}", r.text());
        worst = worst.max(t0.elapsed());
    }
    let mut codes = std::collections::BTreeMap::<String, usize>::new();
    for c in &mut conns {
        c.set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap_or_else(|e| panic!("{e}"));
        let mut head = [0u8; 12];
        let code = match c.read_exact(&mut head) {
            Ok(()) => String::from_utf8_lossy(&head[9..12]).into_owned(),
            Err(e) => format!("{:?}", e.kind()),
        };
        if code != "200" && !codes.contains_key(&code) {
            let mut more = [0u8; 600];
            let n = c.read(&mut more).unwrap_or(0);
            println!("a {code}: {}", String::from_utf8_lossy(&more[..n]));
        }
        *codes.entry(code).or_default() += 1;
    }
    let peak = bin.peak_rss_kib();
    println!(
        "{polls} long polls woken by a {bytes}-byte result: {codes:?}; small GETs meanwhile \
         worst {:.0} ms; peak {} MiB (floor {} MiB)",
        worst.as_secs_f64() * 1000.0,
        peak / 1024,
        floor / 1024
    );
    // One copy, shared by every answer: all fit in the 32 MiB budget. Before,
    // each woken poll built its own and held it until sent, and most got a
    // 503 after the wait.
    assert_eq!(codes.get("200"), Some(&polls), "{codes:?}");
    assert!(worst < Duration::from_secs(10), "worst small GET {worst:?}");
    assert!(peak < 150 * 1024, "peak {} MiB", peak / 1024);
    drop(conns);
    bin.kill9();
}
