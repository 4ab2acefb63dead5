#!/usr/bin/env python3
"""Long polls that hold connections, against a running
slidecheck on loopback. Starts a check (ending during the hold by default), then opens CONNS
connections from ADDRS loopback addresses (127.0.0.10 ...), each waiting on
`GET /api/v1/checks/{id}?wait=60`, while a normal client on 127.0.0.1 times
`/healthz` every 0.5 s. Prints how many polls were held and how many answered
at once (past the per-address bound), the normal latency, and the server's
memory (with --pid). Exit 1 when a normal request fails or is slower than
--max-latency.

    python3 scripts/hostile/long_polls.py --port 8080 --conns 1100 --addrs 60 --seconds 20 --pid PID

Bounded: it stops after --seconds, closes everything and cancels the check.
"""
import argparse, json, os, selectors, socket, statistics, time
from common import rss_mib, timed, verdict
import http.client


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=8080)
    p.add_argument("--conns", type=int, default=1100)
    p.add_argument("--addrs", type=int, default=60)
    p.add_argument("--seconds", type=float, default=20)
    p.add_argument("--pid", type=int)
    p.add_argument("--max-latency", type=float)
    p.add_argument("--rides", type=int, default=4000,
                   help="rides of the check waited on; about 6 s at 4,000 on 2 cores, so that it ends during the hold "
                        "and every poll is answered with its result at once (the worst case)")
    a = p.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    design = json.load(open(os.path.join(here, "../../examples/designs/family-short.json")))
    c = http.client.HTTPConnection("127.0.0.1", a.port, timeout=30)
    c.request("POST", "/api/v1/checks", json.dumps({"design": design, "options": {"sample": {"count": a.rides, "seed": int(time.time())}}}),
              {"Content-Type": "application/json", "Host": "localhost"})
    job = json.loads(c.getresponse().read())
    path = f"/api/v1/checks/{job['id']}?wait=60"
    sel = selectors.DefaultSelector()
    for i in range(a.conns):
        s = socket.socket()
        s.bind((f"127.0.0.{10 + i % a.addrs}", 0))
        s.connect(("127.0.0.1", a.port))
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n".encode())
        s.setblocking(False)
        sel.register(s, selectors.EVENT_READ)
    answered_at_once = 0
    lat, peak = [], rss_mib(a.pid) or 0
    t_end = time.time() + a.seconds
    while time.time() < t_end:
        for key, _ in sel.select(0.01):
            try:
                key.fileobj.recv(65536)
            except OSError:
                pass
            sel.unregister(key.fileobj)
            key.fileobj.close()
            answered_at_once += 1
        st, dt = timed(a.port, "GET", "/healthz")
        lat.append((st, dt))
        peak = max(peak, rss_mib(a.pid) or 0)
        time.sleep(0.5)
    held = len(sel.get_map())
    for key in list(sel.get_map().values()):
        key.fileobj.close()
    timed(a.port, "DELETE", f"/api/v1/checks/{job['id']}")
    ok = [dt for st, dt in lat if st in (200, 503)]
    failed = len(lat) - len(ok)
    print(f"long polls: {a.conns} from {a.addrs} addresses for {a.seconds:.0f} s; held {held}, answered at once {answered_at_once}")
    print(f"normal /healthz: {len(lat)} probes, failed {failed}, median {statistics.median(ok) * 1000:.1f} ms, worst {max(ok) * 1000:.1f} ms" if ok else "no probe answered")
    if a.pid:
        time.sleep(1)
        print(f"server RSS: peak {peak:.0f} MiB, after {rss_mib(a.pid):.0f} MiB")
    raise SystemExit(verdict(max(ok, default=float("inf")), failed, a.max_latency))


if __name__ == "__main__":
    main()
