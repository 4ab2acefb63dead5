#!/usr/bin/env python3
"""Slow bodies, against a running slidecheck on loopback.
Opens CONNS connections from loopback addresses 127.0.0.10 ..., each
declaring a 100 kB body and sending one byte a second, while a normal client
on 127.0.0.1 posts a small simulation every second. Prints the normal
submissions' statuses and latency, and how the trickles ended (408 past the
minimum rate). Exit 1 when a normal submission fails or is slower than
--max-latency.

    python3 scripts/hostile/slow_bodies.py --port 8080 --conns 40 --seconds 20

Bounded: it stops after --seconds and closes everything.
"""
import argparse, json, os, socket, statistics, time
from common import timed, verdict


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=8080)
    p.add_argument("--conns", type=int, default=40)
    p.add_argument("--seconds", type=float, default=20)
    p.add_argument("--max-latency", type=float)
    a = p.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    design = json.load(open(os.path.join(here, "../../examples/designs/family-short.json")))
    conns = []
    for i in range(a.conns):
        s = socket.socket()
        s.bind((f"127.0.0.{10 + i % 50}", 0))
        s.connect(("127.0.0.1", a.port))
        s.sendall(b"POST /api/v1/simulations HTTP/1.1\r\nHost: localhost\r\n"
                  b"Content-Type: application/json\r\nContent-Length: 100000\r\n\r\n")
        s.setblocking(False)
        conns.append(s)
    codes, lat, cut = [], [], {}
    t_end = time.time() + a.seconds
    k = 0
    while time.time() < t_end:
        for s in conns:
            if s.fileno() < 0:
                continue
            try:
                s.send(b" ")
            except OSError:
                pass
            try:
                data = s.recv(4096)
                if data:
                    head = data.split(b"\r\n", 1)[0].decode(errors="replace")
                    cut[head] = cut.get(head, 0) + 1
                s.close()
            except BlockingIOError:
                pass
            except OSError:
                s.close()
        k += 1
        st, dt = timed(a.port, "POST", "/api/v1/simulations",
                       {"design": design, "options": {"rider": "child", "start_speed_mps": 1 + k * 1e-3 + (time.time() % 1) * 1e-6}})
        codes.append(st)
        lat.append(dt)
        time.sleep(1)
    for s in conns:
        s.close()
    ok = [dt for st, dt in zip(codes, lat) if st in (200, 202)]
    failed = len(codes) - len(ok)
    print(f"slow bodies: {a.conns} connections declaring 100 kB, 1 byte/s, for {a.seconds:.0f} s; ended: {cut or 'none yet'}")
    print(f"normal POST: {len(codes)} sent, statuses {sorted(set(codes))}, median {statistics.median(ok) * 1000:.1f} ms, worst {max(ok) * 1000:.1f} ms" if ok else "no normal POST accepted")
    raise SystemExit(verdict(max(ok, default=float("inf")), failed, a.max_latency))


if __name__ == "__main__":
    main()
