#!/usr/bin/env python3
"""Peak memory of `slidecheck serve` while N clients post the largest body the
service takes (8 MiB of a dense CAD point list, which is refused after
parsing: it has more points than a design may). Usage:

    python3 .ci/measure-body-memory.py target/release/slidecheck 16

Prints the service's idle and peak resident memory (VmHWM)."""

import socket
import subprocess
import sys
import tempfile
import threading

binary, clients = sys.argv[1], int(sys.argv[2])
data = tempfile.mkdtemp()
server = subprocess.Popen(
    [binary, "serve", "--addr", "127.0.0.1:0", "--data", data],
    stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
host, port = server.stdout.readline().strip().split("http://")[1].split(":")


def peak_mib():
    with open(f"/proc/{server.pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM"):
                return int(line.split()[1]) // 1024
    return 0


idle = peak_mib()
limit = 8 * 1024 * 1024
points, size, i = [], 40, 0
while True:
    p = f"[{i},0,0],"
    if size + len(p) > limit:
        break
    points.append(p)
    size += len(p)
    i += 1
body = ('{"design": {"points": [' + "".join(points)[:-1] + "]}}").encode()
statuses = []


def post():
    s = socket.create_connection((host, int(port)))
    s.sendall(
        f"POST /api/v1/geometry HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
        f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n".encode() + body)
    answer = b""
    while chunk := s.recv(65536):
        answer += chunk
    statuses.append(answer.split(b" ")[1].decode())


threads = [threading.Thread(target=post) for _ in range(clients)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(f"{clients} clients x {len(body)} bytes ({i} points): statuses {sorted(set(statuses))}, "
      f"idle {idle} MiB, peak {peak_mib()} MiB")
server.kill()
