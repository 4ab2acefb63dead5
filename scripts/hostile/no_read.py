#!/usr/bin/env python3
"""Clients that ask for a large answer and never read it,
against a running slidecheck on loopback. Submits a 100 s ride of the longest
slide in examples/real sampled every 2 ms (a series of about 8 MB as CSV),
then opens CLIENTS connections from other loopback addresses that each ask for
it as CSV and read nothing for HOLD seconds (or, with --what geometry, each post
a 100,000-point CAD design to the geometry preview and read nothing), while a normal client times
/healthz. Prints the server's peak and final resident memory (with --pid).
Exit 1 past --max-latency or --max-after-mib.

    python3 scripts/hostile/no_read.py --port 8080 --clients 64 --hold 40 --pid PID
"""
import argparse, json, math, socket, time, http.client, os
from common import rss_mib, verdict


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=8080)
    p.add_argument("--clients", type=int, default=64)
    p.add_argument("--hold", type=float, default=40)
    p.add_argument("--pid", type=int, required=True)
    p.add_argument("--max-latency", type=float, help="exit 1 when /healthz is slower (s) or fails")
    p.add_argument("--max-after-mib", type=float, help="exit 1 when the server holds more afterwards")
    p.add_argument("--what", choices=["series", "geometry"], default="series",
                   help="series: a 100 s ride's CSV series; geometry: the preview of a 100,000-point CAD design, posted")
    a = p.parse_args()
    if a.what == "geometry":
        # A helix of 100,000 points, 2.7 MB of JSON, posted by every client.
        n = 100000
        pts = [[round(8 * math.cos(i / n * 6 * math.pi), 4), round(8 * math.sin(i / n * 6 * math.pi), 4),
                round(40 - 0.0004 * i, 4)] for i in range(n)]
        payload = json.dumps({"name": "big", "points": pts}).encode()
        request = (b"POST /api/v1/geometry HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
                   b"Content-Length: %d\r\n\r\n" % len(payload)) + payload
        h = http.client.HTTPConnection("127.0.0.1", a.port, timeout=120)
        h.request("POST", "/api/v1/geometry", payload, {"Content-Type": "application/json", "Host": "localhost"})
        size = len(h.getresponse().read())
    else:
        here = os.path.dirname(os.path.abspath(__file__))
        design = json.load(open(os.path.join(here, "../../examples/real/escape-longest.json")))
        body = json.dumps({"design": design, "options": {"sample_interval_s": 0.002, "max_time_s": 100}})
        h = http.client.HTTPConnection("127.0.0.1", a.port, timeout=120)
        h.request("POST", "/api/v1/simulations?wait=60", body, {"Content-Type": "application/json", "Host": "localhost"})
        job = json.loads(h.getresponse().read())
        path = f"/api/v1/simulations/{job['id']}/series?format=csv"
        request = f"GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n".encode()
        h.request("GET", path, headers={"Host": "localhost"})
        size = len(h.getresponse().read())
    floor = rss_mib(a.pid)
    conns = []
    for i in range(a.clients):
        s = socket.socket()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        s.bind((f"127.0.0.{10 + i % 50}", 0))
        s.connect(("127.0.0.1", a.port))
        s.sendall(request)
        conns.append(s)
    peak, worst = floor, 0.0
    t_end = time.time() + a.hold
    while time.time() < t_end:
        peak = max(peak, rss_mib(a.pid))
        t0 = time.time()
        try:
            c = http.client.HTTPConnection("127.0.0.1", a.port, timeout=30)
            c.request("GET", "/healthz", headers={"Host": "localhost"})
            c.getresponse().read()
            worst = max(worst, time.time() - t0)
        except Exception:
            worst = float("inf")
        time.sleep(0.5)
    for s in conns:
        s.close()
    time.sleep(2)
    print(f"answer: {size / 1e6:.1f} MB ({a.what}); {a.clients} clients asked and read nothing for {a.hold:.0f} s")
    after = rss_mib(a.pid)
    print(f"server RSS: floor {floor:.0f} MiB, peak {peak:.0f} MiB, after {after:.0f} MiB; /healthz worst {worst * 1000:.0f} ms")
    code = verdict(worst, 0, a.max_latency)
    if a.max_after_mib is not None and after > a.max_after_mib:
        print(f"FAIL: {after:.0f} MiB held afterwards (bound {a.max_after_mib:.0f} MiB)")
        code = 1
    raise SystemExit(code)

if __name__ == "__main__":
    main()
