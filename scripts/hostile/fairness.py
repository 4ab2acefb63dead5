#!/usr/bin/env python3
"""A client that fills the workers with big checks, and another's small jobs
behind them, against a running slidecheck on loopback.

Client A (127.0.0.2) submits BIG checks of RIDES rides each (a seeded sample
of examples/designs/family-short.json). Once they run, client B (127.0.0.3)
submits a single ride and then a 30-ride check, each with ?wait, and the
script prints how long each took, and how far A's checks had got. Then it
cancels A's checks.

    python3 scripts/hostile/fairness.py --port 8080 --big 3 --rides 10000

Bounded: B's waits are cut at 120 s, and A's checks are cancelled at the end.
Loopback only: the target is 127.0.0.1 and cannot be changed.
"""
import argparse, json, os, time
from common import request


def call(port, source, method, path, body=None, timeout=130):
    status, data, _ = request(port, method, path, body, source, timeout)
    return status, json.loads(data or b"null")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=8080)
    p.add_argument("--big", type=int, default=3)
    p.add_argument("--rides", type=int, default=10000)
    p.add_argument("--small-rides", type=int, default=30)
    a = p.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    design = json.load(open(os.path.join(here, "../../examples/designs/family-short.json")))
    big = []
    for k in range(a.big):
        st, doc = call(a.port, "127.0.0.2", "POST", "/api/v1/checks",
                       {"design": design, "options": {"sample": {"count": a.rides, "seed": 9000 + k}}})
        assert st == 202, (st, doc)
        big.append(doc["id"])
    # Wait until A's checks have started.
    t_end = time.time() + 30
    while time.time() < t_end:
        states = [call(a.port, "127.0.0.2", "GET", f"/api/v1/checks/{i}")[1] for i in big]
        if any(s["status"] == "running" and s.get("progress", 0) > 0 for s in states):
            break
        time.sleep(0.2)
    t0 = time.time()
    st, ride = call(a.port, "127.0.0.3", "POST", "/api/v1/simulations?wait=120",
                    {"design": design, "options": {"rider": "child", "start_speed_mps": 1.0 + (time.time() % 1) * 1e-3}})
    ride_s = time.time() - t0
    t0 = time.time()
    st2, small = call(a.port, "127.0.0.3", "POST", "/api/v1/checks?wait=120",
                      {"design": design, "options": {"sample": {"count": a.small_rides, "seed": int(time.time())}}})
    small_s = time.time() - t0
    states = [call(a.port, "127.0.0.2", "GET", f"/api/v1/checks/{i}")[1] for i in big]
    print(f"behind {a.big} checks of {a.rides} rides from another client:")
    print(f"  a single ride: {ride.get('status')} in {ride_s * 1000:.0f} ms "
          f"(its own ride time {ride.get('result', {}).get('summary', {}).get('ride_time_s', '?')} s simulated)")
    print(f"  a {a.small_rides}-ride check: {small.get('status')} in {small_s:.2f} s")
    print("  the big checks then: " + ", ".join(f"{s['status']} {s.get('progress', 0):.0%}" for s in states))
    for i in big:
        call(a.port, "127.0.0.2", "DELETE", f"/api/v1/checks/{i}")
    ok = ride.get("status") == "done" and small.get("status") == "done"
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()
