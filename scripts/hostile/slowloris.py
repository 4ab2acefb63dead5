#!/usr/bin/env python3
"""Slowloris against a running slidecheck, on loopback only.

Opens CONNS connections spread over ADDRS loopback source addresses
(127.0.0.10 ...; with --addrs 0, all from 127.0.0.1, the normal client's
own address, as every local process shares it), each sending a request's headers one line every TRICKLE
seconds (reconnecting when the server closes it), while a normal client on
127.0.0.1 times `GET /api/v1/examples` once a second. Prints the normal
client's latency (median and worst), how many hostile connections were held
and refused, and the server's resident memory (with --pid).

    python3 scripts/hostile/slowloris.py --port 8080 --conns 3000 --addrs 60 --seconds 30 --pid PID

Exit 1 when a normal request fails or is slower than --max-latency.
Bounded: it stops after --seconds and closes everything. Loopback only: the
target is 127.0.0.1 and cannot be changed.
"""
import argparse, socket, statistics, time, http.client, selectors
from common import rss_mib, verdict


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=8080)
    p.add_argument("--conns", type=int, default=1100)
    p.add_argument("--addrs", type=int, default=1, help="source addresses 127.0.0.10...; 0: 127.0.0.1, the normal client's own")
    p.add_argument("--trickle", type=float, default=2.0)
    p.add_argument("--seconds", type=float, default=30)
    p.add_argument("--pid", type=int)
    p.add_argument("--max-latency", type=float, help="exit 1 when a normal request is slower (s) or fails")
    a = p.parse_args()
    target = ("127.0.0.1", a.port)
    lines = [b"GET /api/v1/examples HTTP/1.1\r\n", b"Host: x\r\n"] + [b"X-Pad-%d: y\r\n" % i for i in range(1000)]

    sel = selectors.DefaultSelector()

    def open_one(i):
        s = socket.socket()
        s.bind((f"127.0.0.{10 + i % a.addrs}" if a.addrs else "127.0.0.1", 0))
        s.setblocking(False)
        try:
            s.connect(target)
        except BlockingIOError:
            pass
        sel.register(s, selectors.EVENT_READ, i)
        return [s, 0]

    conns = [open_one(i) for i in range(a.conns)]
    refused = reconnects = 0
    lat, peak = [], 0.0
    t_end = time.time() + a.seconds
    next_line = time.time()
    next_probe = time.time() + 1
    while time.time() < t_end:
        now = time.time()
        if now >= next_line:
            for i, c in enumerate(conns):
                try:
                    c[0].send(lines[c[1] % len(lines)])
                    c[1] += 1
                except (BlockingIOError, OSError):
                    pass
            next_line = now + a.trickle
        # Answers to the hostile ones are refusals (503) or closes: count, reconnect.
        for key, _ in sel.select(0.05):
            i = key.data
            c = conns[i]
            try:
                data = c[0].recv(4096)
            except OSError:
                data = b""
            if data.startswith(b"HTTP/1.1 503"):
                refused += 1
            sel.unregister(c[0])
            c[0].close()
            conns[i] = open_one(i)
            reconnects += 1
        if now >= next_probe:
            t0 = time.time()
            try:
                h = http.client.HTTPConnection(*target, timeout=60)
                h.request("GET", "/api/v1/examples")
                h.getresponse().read()
                lat.append(time.time() - t0)
            except Exception as e:
                lat.append(float("inf"))
            if a.pid:
                peak = max(peak, rss_mib(a.pid) or 0)
            next_probe = time.time() + 1
    for c in conns:
        c[0].close()
    finite = [x for x in lat if x != float("inf")]
    src = f"{a.addrs} addresses" if a.addrs else "the normal client's own address"
    print(f"hostile: {a.conns} connections from {src}, trickling a header line every {a.trickle} s for {a.seconds} s")
    print(f"  refused (503): {refused}, closed or refused and reconnected: {reconnects}")
    print(f"normal GET /api/v1/examples: {len(lat)} probes, failed {len(lat) - len(finite)}, "
          f"median {statistics.median(finite) * 1000:.1f} ms, worst {max(finite) * 1000:.1f} ms" if finite else "no probe answered")
    if a.pid:
        time.sleep(1)
        print(f"server RSS: peak {peak:.0f} MiB, after {rss_mib(a.pid):.0f} MiB")
    raise SystemExit(verdict(max(finite, default=float("inf")), len(lat) - len(finite), a.max_latency))

if __name__ == "__main__":
    main()
