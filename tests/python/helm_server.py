"""Starts and stops the real `helm-all` server for the Python tests (shared by the test files).

helm_all(log_dir, extra_args) is a context manager: it picks six free ports, starts helm-all on
them, waits until every port accepts connections, yields the ports (mission first, then
simulation, mapping, graph, prompt, llm_gateway; a list whose `proc` is the server's Popen, for
tests that stop it themselves), and on exit stops the server with SIGTERM — failing the test if
it has to be killed.
"""

import contextlib
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("HELM_BIN_DIR") or (REPO / "build" / "bin"))
HELM_ALL = BIN_DIR / "helm-all"
READY_TIMEOUT_S = 10.0


def free_ports(n):
    """n distinct ports that were free a moment ago (all bound at once, then released)."""
    socks = []
    try:
        for _ in range(n):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def write_dare_map(path, rooms=3, room_px=120):
    """A DARE-format map (8-bit grey PNG: 127 wall, 195 free, a 25 px block of 208 marking the
    start): a row of `rooms` square rooms joined by doorways, for tests that run without the
    shared maps. Written with zlib alone (no imaging library)."""
    import struct
    import zlib
    wall, free, start = 127, 195, 208
    border = 20
    width, height = 2 * border + rooms * room_px, 2 * border + room_px
    rows = [bytearray([wall]) * width for _ in range(height)]
    for y in range(border, border + room_px):
        for x in range(border, border + rooms * room_px):
            rows[y][x] = free
    for k in range(1, rooms):  # a wall between rooms, with a doorway in its middle
        x0 = border + k * room_px - 4
        for y in range(border, border + room_px):
            if abs(y - (border + room_px // 2)) > 12:
                rows[y][x0:x0 + 8] = bytes([wall]) * 8
    for y in range(border + 30, border + 55):
        rows[y][border + 30:border + 55] = bytes([start]) * 25

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    raw = b"".join(b"\x00" + bytes(r) for r in rows)  # filter 0 on every row
    png = (b"\x89PNG\r\n\x1a\n" +
           chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    Path(path).write_bytes(png)


class Ports(list):
    """The six ports, and the server's process as `proc`."""

    def __init__(self, ports, proc):
        super().__init__(ports)
        self.proc = proc


def log_tail(path, limit=4000):
    try:
        return Path(path).read_text(errors="replace")[-limit:]
    except OSError:
        return "(no log)"


@contextlib.contextmanager
def helm_all(log_dir, extra_args=()):
    if not (HELM_ALL.is_file() and os.access(HELM_ALL, os.X_OK)):
        pytest.skip(f"server binary {HELM_ALL} not found (build it, or set HELM_BIN_DIR)")
    ports = free_ports(6)
    names = ["mission", "simulation", "mapping", "graph", "prompt", "llm_gateway"]
    cmd = [str(HELM_ALL), "--host", "127.0.0.1", "--metrics_port", "-1"]
    for name, port in zip(names, ports):
        cmd += [f"--{name}_port", str(port)]
    cmd += [str(a) for a in extra_args]
    log_path = Path(log_dir) / "helm-all.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=str(REPO))
    try:
        # Plain TCP connects, to each of the six ports in turn (grpc.channel_ready_future leaves
        # a polling thread behind that raises "Channel closed!" once the channel is closed: a
        # warning in whichever test comes next).
        deadline = time.monotonic() + READY_TIMEOUT_S
        waiting = list(ports)
        while waiting:
            if proc.poll() is not None:
                pytest.fail(f"helm-all exited with {proc.returncode} before serving:\n"
                            f"{' '.join(cmd)}\n{log_tail(log_path)}")
            left = deadline - time.monotonic()
            if left <= 0:
                pytest.fail(f"helm-all not serving on 127.0.0.1:{waiting[0]} after "
                            f"{READY_TIMEOUT_S:g} s:\n{log_tail(log_path)}")
            try:
                socket.create_connection(("127.0.0.1", waiting[0]), timeout=min(0.5, left)).close()
                waiting.pop(0)
            except OSError:
                time.sleep(0.05)
        yield Ports(ports, proc)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
                pytest.fail(f"helm-all ignored SIGTERM for 10 s and was killed:\n"
                            f"{log_tail(log_path)}")
