"""The whole stack as a user runs it: `./run.sh up` (six separate service processes), a mission
through the Python client, a preference change at step 10, watched to completion, the report
PNG fetched, `./run.sh down` — and no service process left behind.

Uses the default ports (50051-50056); skips if something already listens on the mission port.
"""

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CLIENT_DIR = REPO / "clients" / "python"
PYTHON = "/usr/bin/python3"
SERVICE_BINARIES = ["helm-simulation", "helm-mapping", "helm-graph", "helm-prompt",
                    "helm-llm-gateway", "helm-mission"]

sys.path.insert(0, str(CLIENT_DIR))
from helm_client import MissionClient, MissionState, state_name  # noqa: E402


def port_in_use(port):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def started_pids():
    """The pids `./run.sh up` recorded (run/<service>.pid), by service."""
    pids = {}
    for f in sorted((REPO / "run").glob("*.pid")):
        pids[f.stem] = int(f.read_text().strip())
    return pids


def alive(pid):
    """Whether `pid` is a live process of one of our service binaries (not a reused pid)."""
    try:
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0].decode()
        state = next(line for line in Path(f"/proc/{pid}/status").read_text().splitlines()
                     if line.startswith("State:"))
    except (OSError, StopIteration):
        return False
    return Path(cmdline).name in SERVICE_BINARIES and "zombie" not in state


@pytest.fixture
def stack():
    if not (REPO / "build" / "bin" / "helm-mission").exists():
        pytest.skip("services not built (run ./run.sh build)")
    if port_in_use(50051):
        pytest.skip("something already listens on 127.0.0.1:50051")
    env = dict(os.environ)
    up = subprocess.run(["./run.sh", "up"], cwd=REPO, env=env, capture_output=True, text=True,
                        timeout=300)
    assert up.returncode == 0, up.stdout + up.stderr
    try:
        yield "127.0.0.1:50051"
    finally:
        down = subprocess.run(["./run.sh", "down"], cwd=REPO, capture_output=True, text=True,
                              timeout=60)
        assert down.returncode == 0, down.stdout + down.stderr


def test_mission_with_a_preference_change_at_step_10(stack, tmp_path):
    with MissionClient(stack, timeout_s=10) as client:
        mission_id = client.start(generator_seed=7, planner="tare_local",
                                  preference="explore the bottom-left corner first",
                                  step_interval_ms=30)
        changed_at = None
        kinds = []
        last = None
        for event in client.watch(mission_id, timeout_s=120):
            kinds.append(event.kind)
            last = event
            if changed_at is None and event.step >= 10:
                understood, applies = client.set_preference(mission_id,
                                                            "now the bottom-right corner")
                assert "bottom-right" in understood
                assert applies >= 11
                changed_at = applies
        assert changed_at is not None, "the mission ended before step 10"
        assert last is not None and state_name(last.state) == "succeeded", last
        status = client.get(mission_id)
        assert status.state == MissionState.MISSION_STATE_SUCCEEDED
        assert status.preference == "now the bottom-right corner"
        assert status.step > changed_at
        report = client.report(mission_id)
        png = tmp_path / "mission.png"
        png.write_bytes(report.png)
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(report.trajectory) == status.step + 1
    # the event stream had the start, the steps, the preference change and the end
    names = {k for k in kinds}
    assert len(names) >= 4


def test_no_orphan_processes_after_down(stack):
    # The processes this stack started (other helm processes on the machine are not ours).
    pids = started_pids()
    assert sorted(pids) == sorted(b.removeprefix("helm-").replace("-", "_")
                                  for b in SERVICE_BINARIES), pids
    assert all(alive(p) for p in pids.values()), pids
    subprocess.run(["./run.sh", "down"], cwd=REPO, check=True, capture_output=True, timeout=60)
    deadline = time.monotonic() + 30
    while any(alive(p) for p in pids.values()) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert [name for name, p in pids.items() if alive(p)] == []
    assert started_pids() == {}  # and `down` removed its pid files
