//! Floods from hostile addresses: many connections
//! that trickle their headers, or hold `?wait` long polls, from other loopback
//! addresses (127.0.0.N, which Linux routes to the loopback interface), while
//! a normal client on 127.0.0.1 is still answered. Bounded passes: a long run
//! with thousands of connections is `scripts/hostile/flood.py`.

use crate::harness::{Server, check_sample, id_of, slow_check};
use crate::http::{self, connect_from};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// What the server sent on `c` within `limit` (nothing, when it waits).
fn answered(c: &mut TcpStream, limit: Duration) -> String {
    c.set_read_timeout(Some(limit))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut buf = [0u8; 2048];
    match c.read(&mut buf) {
        Ok(n) => String::from_utf8_lossy(&buf[..n]).into_owned(),
        Err(_) => String::new(),
    }
}

/// What became of a connection that sent half a request: `None` while the
/// server holds it open (nothing within `limit`), else what it sent before
/// closing (empty: closed without a word).
fn fate(c: &mut TcpStream, limit: Duration) -> Option<String> {
    c.set_read_timeout(Some(limit))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut buf = [0u8; 2048];
    match c.read(&mut buf) {
        Ok(n) => Some(String::from_utf8_lossy(&buf[..n]).into_owned()),
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
            ) =>
        {
            None
        }
        // Reset: closed.
        Err(_) => Some(String::new()),
    }
}

#[test]
fn one_address_gets_its_share_of_connections_and_others_are_answered() {
    let s = Server::start(|c| {
        c.max_connections_per_addr = 16;
        c.header_read_timeout_s = 30.0;
    });
    // 200 connections from one address that send half a request and wait:
    // each one past the share closes the address's quietest, so the
    // address holds its 16 newest and the older ones are closed.
    let mut hostile: Vec<TcpStream> = (0..200)
        .map(|_| {
            let mut c = connect_from(2, s.addr).unwrap_or_else(|e| panic!("{e}"));
            let _ = c.write_all(b"GET /api/v1/examples HTTP/1.1\r\nHost: localhost\r\n");
            c
        })
        .collect();
    let mut closed = 0;
    let mut held = Vec::new();
    for (i, c) in hostile.iter_mut().enumerate() {
        // A closed one's end arrives at once; wait on those the server
        // should hold, to see it holds them.
        let limit = Duration::from_millis(if i < 184 { 5000 } else { 50 });
        match fate(c, limit) {
            None => held.push(i),
            Some(a) => {
                assert!(a.is_empty(), "closed without an answer, got {a}");
                closed += 1;
            }
        }
    }
    assert_eq!(
        (held.len(), closed),
        (16, 184),
        "one address holds its share, its newest: {held:?}"
    );
    assert_eq!(held.first(), Some(&184), "{held:?}");
    // Everyone else is answered as usual.
    for _ in 0..5 {
        let r = http::get(s.addr, "/api/v1/examples").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.status, 200);
    }
    // Many addresses, each within its share: 60 x 16 = 960 held connections,
    // and the service still answers.
    let crowd: Vec<TcpStream> = (10..70)
        .flat_map(|n| (0..16).map(move |_| n))
        .map(|n| {
            let mut c = connect_from(n, s.addr).unwrap_or_else(|e| panic!("{e}"));
            let _ = c.write_all(b"GET /healthz HTTP/1.1\r\nHost: localhost\r\n");
            c
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let r = http::get(s.addr, "/api/v1/examples").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.status, 200);
    drop((hostile, crowd));
}

/// Every local client shares 127.0.0.1: 1,100 connections from it that
/// send half a request and wait must not shut out a normal client on the
/// same address. Each slow one past the address's share closes its oldest
/// quiet one; a normal request's headers arrive at once, which makes its
/// connection busy and so never the one closed. Before, the 65th
/// connection and every normal request after it got a 503.
#[test]
fn a_flood_from_the_clients_own_address_does_not_shut_it_out() {
    let s = Server::start(|c| c.header_read_timeout_s = 60.0);
    let addr = s.addr;
    let (opened_tx, opened) = std::sync::mpsc::channel::<usize>();
    let flood = std::thread::spawn(move || {
        let mut conns = Vec::new();
        for i in 0..1100 {
            let Ok(mut c) = TcpStream::connect(addr) else {
                continue;
            };
            let _ = c.write_all(b"GET /api/v1/examples HTTP/1.1\r\nHost: localhost\r\nX-Pad: ");
            conns.push(c);
            if i % 100 == 99 {
                let _ = opened_tx.send(conns.len());
            }
        }
        conns
    });
    let mut worst = Duration::ZERO;
    let mut probes = 0;
    let mut probe = |path: &str| {
        let t0 = Instant::now();
        let r = http::get(addr, path).unwrap_or_else(|e| panic!("GET {path}: {e}"));
        assert_eq!(r.status, 200, "GET {path} during the flood: {}", r.text());
        worst = worst.max(t0.elapsed());
        probes += 1;
    };
    // A probe after each hundred connections opened, then a few after all.
    while let Ok(n) = opened.recv() {
        probe("/healthz");
        probe("/api/v1/examples");
        if n >= 1000 {
            break;
        }
    }
    let conns = flood.join().unwrap_or_else(|_| panic!("the flood thread"));
    for _ in 0..5 {
        probe("/api/v1/examples");
    }
    println!(
        "{} slow connections from 127.0.0.1; {probes} normal requests from it, all 200, worst {:.1} ms",
        conns.len(),
        worst.as_secs_f64() * 1000.0
    );
    // A wide margin for a loaded machine (the figure is in the printout).
    assert!(worst < Duration::from_secs(10), "worst {worst:?}");
    // Every one past the share closed one of the address's quiet ones, as
    // /metrics counts.
    let m = http::get(addr, "/metrics").unwrap_or_else(|e| panic!("{e}"));
    let closed: u64 = m
        .text()
        .lines()
        .find_map(|l| l.strip_prefix("slidecheck_connections_closed_for_room_total "))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0);
    assert!(
        closed as usize + 64 >= conns.len(),
        "{closed} closed for room of {} opened",
        conns.len()
    );
    drop(conns);
}

#[test]
fn one_address_gets_its_share_of_long_polls() {
    let s = Server::start(|c| {
        c.max_waiters_per_addr = 2;
        c.workers = 1;
    });
    let job = s.post("/api/v1/checks", &slow_check(31));
    assert_eq!(job.status, 202, "{}", job.text());
    let id = job.json()["id"].as_str().unwrap_or_default().to_string();
    let wait = format!(
        "GET /api/v1/checks/{id}?wait=30 HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n"
    );
    // Two long polls from 127.0.0.2 wait; the third is answered at once with
    // the job as it is.
    let mut waiting: Vec<TcpStream> = (0..2)
        .map(|_| {
            let mut c = connect_from(2, s.addr).unwrap_or_else(|e| panic!("{e}"));
            c.write_all(wait.as_bytes())
                .unwrap_or_else(|e| panic!("{e}"));
            c
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let mut third = connect_from(2, s.addr).unwrap_or_else(|e| panic!("{e}"));
    third
        .write_all(wait.as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    let a = answered(&mut third, Duration::from_secs(5));
    assert!(a.starts_with("HTTP/1.1 200"), "{a}");
    assert!(
        a.contains("\"status\":\"running\"") || a.contains("\"status\":\"queued\""),
        "{a}"
    );
    for c in &mut waiting {
        assert_eq!(
            answered(c, Duration::from_millis(200)),
            "",
            "a long poll within the share waits"
        );
    }
    // Another address still waits (and sees the end of the job once cancelled).
    let addr = s.addr;
    let path = format!("/api/v1/checks/{id}?wait=30");
    let other = std::thread::spawn(move || http::get(addr, &path));
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        s.send("DELETE", &format!("/api/v1/checks/{id}"), &[], None)
            .status,
        200
    );
    let o = other
        .join()
        .unwrap_or_else(|_| panic!("the other client panicked"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(o.json()["status"], "cancelled", "{}", o.text());
    for c in &mut waiting {
        let a = answered(c, Duration::from_secs(5));
        assert!(a.contains("\"status\":\"cancelled\""), "{a}");
    }
}

#[test]
fn slow_bodies_take_no_body_slot_and_are_cut_below_the_minimum_rate() {
    let s = Server::start(|c| {
        c.max_parallel_bodies = 4;
        c.body_read_timeout_s = 30.0;
    });
    // 40 connections (10 addresses) that declare 100 kB and send a byte at a time.
    let mut slow: Vec<TcpStream> = (0..40)
        .map(|i| {
            let mut c = connect_from(20 + (i % 10) as u8, s.addr).unwrap_or_else(|e| panic!("{e}"));
            c.write_all(
                b"POST /api/v1/simulations HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: 100000\r\n\r\n{",
            )
            .unwrap_or_else(|e| panic!("{e}"));
            c
        })
        .collect();
    // Meanwhile normal submissions go through, each at once (before: 503
    // after 30 s, the four body slots held by the trickle).
    let body = serde_json::json!({"design": crate::support::example_json("family-short"), "options": {"rider": "child"}});
    for _ in 0..5 {
        for c in &mut slow {
            let _ = c.write_all(b" ");
        }
        let r = s.post("/api/v1/simulations", &body);
        assert_eq!(r.status, 202, "{}", r.text());
        std::thread::sleep(Duration::from_millis(300));
    }
    // Past the 2 s grace each trickle is cut with a 408 naming the rates.
    for c in &mut slow {
        let a = answered(c, Duration::from_secs(10));
        assert!(a.starts_with("HTTP/1.1 408"), "{a}");
        assert!(a.contains("bytes/s") && a.contains("min_body_rate"), "{a}");
    }
}

#[test]
fn clients_share_the_queue_and_a_ride_never_waits_behind_checks() {
    let s = Server::start(|c| {
        c.workers = 2;
        c.queue_capacity = 8;
    });
    let from = |n: u8, path: &str, body: &serde_json::Value| {
        http::request_from(n, s.addr, "POST", path, Some(body)).unwrap_or_else(|e| panic!("{e}"))
    };
    // One client sends three checks of several seconds each (3,000 rides).
    let big: Vec<String> = (0..3)
        .map(|k| {
            let r = from(2, "/api/v1/checks", &slow_check(40 + k));
            assert_eq!(r.status, 202, "{}", r.text());
            r.json()["id"].as_str().unwrap_or_default().to_string()
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // Another client's single ride is done at once: a worker stays free for
    // rides while checks run (before: it waited for a worker behind them).
    let ride = serde_json::json!({"design": crate::support::example_json("family-short"), "options": {"rider": "child"}});
    let r = from(3, "/api/v1/simulations?wait=600", &ride);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.json()["status"], "done");
    let still: Vec<String> = big
        .iter()
        .map(|id| {
            s.get(&format!("/api/v1/checks/{id}")).json()["status"]
                .as_str()
                .unwrap_or("")
                .to_string()
        })
        .collect();
    assert_eq!(
        still.iter().filter(|st| *st == "done").count(),
        0,
        "the checks were quick: {still:?}"
    );
    assert_eq!(
        still.iter().filter(|st| *st == "running").count(),
        2,
        "one client runs two checks at once (client_checks): {still:?}"
    );
    // The queue's share: one client holds half of the 8 places at most (two
    // running checks hold none).
    let mut codes = Vec::new();
    for k in 0..4 {
        let r = from(2, "/api/v1/checks", &slow_check(50 + k));
        codes.push(r.status);
        if r.status == 429 {
            assert!(r.text().contains("queue_share"), "{}", r.text());
        }
    }
    assert_eq!(
        codes,
        [202, 202, 202, 429],
        "1 queued + 3 more = the share of 4"
    );
    // Another client still finds room.
    let r = from(4, "/api/v1/checks", &slow_check(60));
    assert_eq!(r.status, 202, "{}", r.text());
    for id in s.get("/api/v1/checks?limit=20").json()["jobs"]
        .as_array()
        .into_iter()
        .flatten()
    {
        if let Some(id) = id["id"].as_str() {
            s.send("DELETE", &format!("/api/v1/checks/{id}"), &[], None);
        }
    }
}

/// A client holding its share of the queue is refused from the bytes of
/// its body alone: a body that is not even JSON gets the share's 429, not a
/// syntax error (it was never parsed), while the bytes of a job it has
/// waiting still get that job, and another client's bad body is parsed and
/// refused for its syntax as ever.
#[test]
fn a_client_past_its_share_is_refused_before_its_body_is_parsed() {
    let s = Server::start(|c| {
        c.workers = 1;
        c.check_jobs = 1;
        c.client_checks = 1;
        c.queue_capacity = 8;
    });
    let from = |n: u8, body: &serde_json::Value| {
        http::request_from(n, s.addr, "POST", "/api/v1/checks", Some(body))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let bad = |n: u8| {
        let json = [("Content-Type", "application/json")];
        http::request_bytes_from(
            n,
            s.addr,
            "POST",
            "/api/v1/checks",
            &json,
            Some(b"{not json"),
        )
        .unwrap_or_else(|e| panic!("{e}"))
    };
    // One check running, then the share of half the 8 places waiting.
    let running = id_of(&from(2, &slow_check(90)));
    let started = crate::harness::poll_job(
        s.addr,
        &format!("/api/v1/checks/{running}"),
        Duration::from_secs(60),
        |st| st != "queued",
    );
    assert_eq!(started["status"], "running", "{started}");
    let waiting: Vec<String> = (0..4)
        .map(|k| id_of(&from(2, &slow_check(91 + k))))
        .collect();
    let r = bad(2);
    assert_eq!(r.status, 429, "{}", r.text());
    assert!(r.text().contains("queue_share"), "{}", r.text());
    assert!(r.header("retry-after").is_some(), "{:?}", r.headers);
    // The bytes of a waiting job: that job, past the share or not.
    let again = from(2, &slow_check(93));
    assert_eq!(again.status, 202, "{}", again.text());
    assert_eq!(again.json()["id"], waiting[2].as_str());
    assert_eq!(again.json()["reused"], true);
    // New work from it is refused; another client's body is parsed.
    assert_eq!(from(2, &slow_check(99)).status, 429);
    let other = bad(3);
    assert_eq!(other.status, 400, "{}", other.text());
    for id in waiting.iter().chain([&running]) {
        s.send("DELETE", &format!("/api/v1/checks/{id}"), &[], None);
    }
}

#[test]
fn a_small_check_takes_turns_with_big_ones_ride_by_ride() {
    let s = Server::start(|c| c.workers = 2);
    let from = |n: u8, path: &str, body: &serde_json::Value| {
        http::request_from(n, s.addr, "POST", path, Some(body)).unwrap_or_else(|e| panic!("{e}"))
    };
    let status = |kind: &str, id: &str| {
        s.get(&format!("/api/v1/{kind}/{id}")).json()["status"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    // One client keeps both workers busy with three checks of 3,000 rides.
    let big: Vec<String> = (0..3)
        .map(|k| id_of(&from(2, "/api/v1/checks", &slow_check(70 + k))))
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // Another client's 30-ride check: its rides take every other turn, so
    // it ends while the big ones run (before: it waited for a whole big
    // check to end first).
    let t0 = Instant::now();
    let small = from(3, "/api/v1/checks?wait=600", &check_sample(7, 30));
    let small_s = t0.elapsed().as_secs_f64();
    assert_eq!(small.status, 200, "{}", small.text());
    assert_eq!(small.json()["status"], "done", "{}", small.text());
    let t1 = Instant::now();
    let ride = serde_json::json!({"design": crate::support::example_json("family-short"), "options": {"rider": "child"}});
    let r = from(4, "/api/v1/simulations?wait=600", &ride);
    let ride_s = t1.elapsed().as_secs_f64();
    assert_eq!(r.json()["status"], "done", "{}", r.text());
    let still: Vec<String> = big.iter().map(|id| status("checks", id)).collect();
    println!(
        "behind 3 checks of 3,000 rides: a 30-ride check took {small_s:.2} s, a ride {ride_s:.2} s; the big ones: {still:?}"
    );
    assert!(
        still.iter().all(|st| st == "running" || st == "queued"),
        "the big checks were still going: {still:?}"
    );
    for id in &big {
        s.send("DELETE", &format!("/api/v1/checks/{id}"), &[], None);
    }
}

#[test]
fn a_client_that_stops_reading_an_answer_is_cut_at_the_send_timeout() {
    let s = Server::start(|c| c.send_timeout_s = 1.0);
    let id = crate::harness::big_series_job(&s);
    let path = format!("/api/v1/simulations/{id}/series?format=csv");
    let full = s.get(&path);
    assert_eq!(full.status, 200);
    let size = full.body.len();
    assert!(
        size > 4 * 1024 * 1024,
        "{size} bytes: too small to fill the socket buffers"
    );
    // Ask for it from a socket with a small receive buffer, wait until the
    // answer has begun to arrive (the server is writing: on a loaded machine
    // building it may take seconds), then read nothing for five times the
    // 1 s send timeout: the server's writes stall once the buffers are full
    // (a few MB at most, far below the answer), and it cuts the connection.
    let c = {
        use socket2::{Domain, Socket, Type};
        let sock = Socket::new(Domain::IPV4, Type::STREAM, None).unwrap_or_else(|e| panic!("{e}"));
        sock.set_recv_buffer_size(16 * 1024)
            .unwrap_or_else(|e| panic!("{e}"));
        sock.connect(&s.addr.into())
            .unwrap_or_else(|e| panic!("{e}"));
        sock
    };
    let mut c: TcpStream = c.into();
    c.write_all(
        format!("GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").as_bytes(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    c.set_read_timeout(Some(Duration::from_secs(120)))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut first = [0u8; 1];
    let peeked = c
        .peek(&mut first)
        .unwrap_or_else(|e| panic!("no answer began: {e}"));
    assert_eq!(peeked, 1, "the answer began");
    std::thread::sleep(Duration::from_secs(5));
    c.set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut got = Vec::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        match c.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
        }
    }
    assert!(
        got.len() < size,
        "received {} of {size} bytes: the stalled answer was not cut",
        got.len()
    );
    assert!(
        !got.ends_with(b"0\r\n\r\n"),
        "the chunked answer was complete"
    );
    // Others are served meanwhile and after.
    assert_eq!(s.get("/healthz").status, 200);
}
