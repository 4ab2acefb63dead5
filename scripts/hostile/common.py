"""Helpers shared by the hostile long runs: loopback only."""
import http.client, json, time


def rss_mib(pid):
    """The resident memory of process `pid` (MiB), or None."""
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except (OSError, TypeError):
        return None


def request(port, method, path, body=None, source="127.0.0.1", timeout=60):
    """One request from `source` to 127.0.0.1:`port`: (status, body bytes, seconds)."""
    t0 = time.time()
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout, source_address=(source, 0))
    headers = {"Host": "localhost"}
    if body is not None:
        headers["Content-Type"] = "application/json"
        body = json.dumps(body)
    c.request(method, path, body, headers)
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data, time.time() - t0


def timed(port, method, path, body=None, source="127.0.0.1", timeout=60):
    """[`request`] as (status, seconds); status 0 on failure."""
    t0 = time.time()
    try:
        status, _, dt = request(port, method, path, body, source, timeout)
        return status, dt
    except Exception:
        return 0, time.time() - t0


def verdict(worst_s, failed, max_latency):
    """Exit code: 1 when a normal request failed or took longer than `max_latency` s."""
    if failed or (max_latency is not None and worst_s > max_latency):
        print(f"FAIL: {failed} normal requests failed, worst {worst_s * 1000:.0f} ms (bound {max_latency} s)")
        return 1
    return 0
