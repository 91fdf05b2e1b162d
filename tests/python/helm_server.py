"""Starts and stops the real `helm-all` server for the Python tests (shared by the test files).

helm_all(log_dir, extra_args) is a context manager: it picks six free ports, starts helm-all on
them, waits until the mission port accepts connections, yields the ports (mission first, then
simulation, mapping, graph, prompt, llm_gateway), and on exit stops the server with SIGTERM —
failing the test if it has to be killed.
"""

import contextlib
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import grpc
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
    address = f"127.0.0.1:{ports[0]}"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=str(REPO))
    try:
        deadline = time.monotonic() + READY_TIMEOUT_S
        with grpc.insecure_channel(address) as channel:
            while True:
                if proc.poll() is not None:
                    pytest.fail(f"helm-all exited with {proc.returncode} before serving:\n"
                                f"{' '.join(cmd)}\n{log_tail(log_path)}")
                left = deadline - time.monotonic()
                if left <= 0:
                    pytest.fail(f"helm-all not ready at {address} after {READY_TIMEOUT_S:g} s:\n"
                                f"{log_tail(log_path)}")
                try:
                    grpc.channel_ready_future(channel).result(timeout=min(0.5, left))
                    break
                except grpc.FutureTimeoutError:
                    pass
        yield ports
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
