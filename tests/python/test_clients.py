"""End-to-end tests of the Python mission clients against the real `helm-all` server.

The server binary comes from $HELM_BIN_DIR (default: <repo>/build/bin). Tests that need it skip
when it is missing; the usage tests (--help, bad arguments, a closed port) run without it.

Run: cd <repo> && /usr/bin/python3 -m pytest -q tests/python
"""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CLIENT_DIR = REPO / "clients" / "python"
HELM_MISSION = CLIENT_DIR / "helm_mission.py"
SET_PREFERENCE = CLIENT_DIR / "set_preference.py"
# Debian's interpreter sees python3-grpcio; fall back to the one running the tests.
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable

SCRIPT_TIMEOUT_S = 30.0
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

sys.path.insert(0, str(CLIENT_DIR))
import helm_mission  # noqa: E402
from helm_client import (HelmError, MissionClient, MissionEvent, MissionState,  # noqa: E402
                         mission_pb2)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from helm_server import free_ports, helm_all  # noqa: E402


# -- helpers --------------------------------------------------------------------------------------
def script_cmd(script, *args, address=None):
    cmd = [PYTHON, str(script)]
    if address is not None:
        cmd += ["--address", address]
    return cmd + [a if isinstance(a, bytes) else str(a) for a in args]  # bytes: not UTF-8


def script_env():
    env = dict(os.environ)
    env.pop("HELM_MISSION_ADDRESS", None)
    return env


def run_script(script, *args, address=None, timeout=SCRIPT_TIMEOUT_S):
    return subprocess.run(script_cmd(script, *args, address=address), capture_output=True,
                          text=True, errors="replace", timeout=timeout, env=script_env(),
                          cwd=str(REPO))


def args_id(args):
    """A test id: the script's name and its arguments (bytes as escapes, '' for empty)."""
    def word(x):
        if isinstance(x, Path):
            return x.name
        if isinstance(x, bytes):
            return ascii(x)[2:-1]
        return str(x) or "''"
    return " ".join(word(x) for x in args)


def describe(proc):
    return f"rc={proc.returncode}\n--- stdout\n{proc.stdout}\n--- stderr\n{proc.stderr}"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """Starts helm-all on free ports; yields the mission service's address; SIGTERMs it after."""
    with helm_all(tmp_path_factory.mktemp("helm-all")) as ports:
        yield f"127.0.0.1:{ports[0]}"


@pytest.fixture(scope="module")
def finished_mission(server):
    """A mission on generated dungeon 3 with the nearest planner, watched to its end."""
    started = run_script(HELM_MISSION, "start", "--generate", 3, "--planner", "nearest",
                         address=server)
    assert started.returncode == 0, describe(started)
    mission_id = started.stdout.strip()
    assert re.fullmatch(r"\S+", mission_id), f"start must print only the id: {started.stdout!r}"
    assert started.stdout == mission_id + "\n"
    watched = run_script(HELM_MISSION, "watch", mission_id, address=server)
    return server, mission_id, watched


# -- without a server -----------------------------------------------------------------------------
@pytest.mark.parametrize("args", [
    [HELM_MISSION, "--help"],
    [HELM_MISSION, "start", "--help"],
    [HELM_MISSION, "watch", "--help"],
    [HELM_MISSION, "status", "--help"],
    [HELM_MISSION, "pause", "--help"],
    [HELM_MISSION, "resume", "--help"],
    [HELM_MISSION, "stop", "--help"],
    [HELM_MISSION, "report", "--help"],
    [HELM_MISSION, "list", "--help"],
    [SET_PREFERENCE, "--help"],
], ids=lambda a: " ".join(Path(str(x)).name for x in a))
def test_help_exits_0(args):
    proc = run_script(*args)
    assert proc.returncode == 0, describe(proc)
    assert "usage:" in proc.stdout


@pytest.mark.parametrize("args", [
    [HELM_MISSION],
    [HELM_MISSION, "bogus"],
    [HELM_MISSION, "start"],
    [HELM_MISSION, "start", "--map", "a.png", "--generate", "1"],
    [HELM_MISSION, "start", "--generate", "x"],
    [HELM_MISSION, "start", "--generate", "1", "--motion", "teleport"],
    [HELM_MISSION, "watch"],
    [HELM_MISSION, "report", "m-0001"],
    [HELM_MISSION, "--timeout", "0", "list"],
    [SET_PREFERENCE, "m-0001"],
], ids=lambda a: " ".join(Path(str(x)).name for x in a))
def test_bad_usage_exits_2(args):
    proc = run_script(*args)
    assert proc.returncode == 2, describe(proc)
    assert "usage:" in proc.stderr


# Each option is checked when the arguments are parsed, and the error names it.
BAD_OPTION_VALUES = [
    ([HELM_MISSION, "--timeout", "inf", "list"], "argument --timeout: must be > 0"),
    ([HELM_MISSION, "--timeout", "1e400", "list"], "argument --timeout: must be > 0"),
    ([HELM_MISSION, "--timeout", "nan", "list"], "argument --timeout: must be > 0"),
    ([HELM_MISSION, "list", "--timeout", "-1"], "argument --timeout: must be > 0"),
    ([HELM_MISSION, "list", "--timeout", "2e6"], "at most 1000000: '2e6'"),
    ([SET_PREFERENCE, "m-0001", "x", "--timeout", "inf"], "argument --timeout: must be > 0"),
    ([HELM_MISSION, "start", "--generate", "1", "--max-moves", "99999999999"],
     "argument --max-moves: must be in 0..2147483647 (int32): '99999999999'"),
    ([HELM_MISSION, "start", "--generate", "1", "--step-interval-ms", "2147483648"],
     "argument --step-interval-ms: must be in 0..2147483647 (int32)"),
    ([HELM_MISSION, "start", "--generate", "18446744073709551616"],
     "argument --generate: must be in 0..18446744073709551615 (uint64)"),
    ([HELM_MISSION, "start", "--generate", "1", "--seed", "-1"],
     "argument --seed: must be in 0..18446744073709551615 (uint64): '-1'"),
    ([HELM_MISSION, "watch", "m-0001", "--every", "-2"], "argument --every: must be in 0.."),
    ([SET_PREFERENCE, "m-0001", "x", "--after-step", "99999999999"],
     "argument --after-step: must be in 0..2147483647"),
    ([HELM_MISSION, "start", "--generate", "0x10"], "argument --generate: not a decimal integer"),
    ([HELM_MISSION, "start", "--generate", "1_0"], "argument --generate: not a decimal integer"),
    ([HELM_MISSION, "start", "--generate", " 1"], "argument --generate: not a decimal integer"),
    ([SET_PREFERENCE, "m-0001", "x", "--after-step", "1e3"],
     "argument --after-step: not a decimal integer"),
    ([HELM_MISSION, "start", "--generate", "1", "--preference", b"left \xff"],
     "argument --preference: not valid UTF-8: 'left \\xff'"),
    ([HELM_MISSION, "start", "--map", b"\xff.png"], "argument --map: not valid UTF-8"),
    ([HELM_MISSION, "status", b"m-\xff"], "argument MISSION_ID: not valid UTF-8"),
    ([SET_PREFERENCE, "m-0001", b"\xff"], "argument TEXT: not valid UTF-8: '\\xff'"),
    ([HELM_MISSION, "--address", "", "list"], "argument --address: must not be empty"),
    ([HELM_MISSION, "--address", b"\xff:1", "list"], "argument --address: not valid UTF-8"),
    ([SET_PREFERENCE, "--address", "", "m-0001", "x"], "argument --address: must not be empty"),
    ([HELM_MISSION, "watch", "m-0001", "--stream-timeout", "-1"],
     "argument --stream-timeout: must be >= 0"),
    ([HELM_MISSION, "watch", "m-0001", "--stream-timeout", "nan"],
     "argument --stream-timeout: must be >= 0"),
    ([HELM_MISSION, "watch", "m-0001", "--stream-timeout", "inf"],
     "argument --stream-timeout: must be >= 0"),
]


@pytest.mark.parametrize("args, says",
                         [pytest.param(a, says, id=args_id(a)) for a, says in BAD_OPTION_VALUES])
def test_bad_option_values_exit_2_naming_the_option(args, says):
    proc = run_script(*args)
    assert proc.returncode == 2, describe(proc)
    assert "usage:" in proc.stderr and says in proc.stderr, describe(proc)
    assert "Traceback" not in proc.stderr, describe(proc)


@pytest.mark.parametrize("args", [
    [HELM_MISSION, "start", "--generate", "3"],
    [HELM_MISSION, "start", "--generate", "010", "--max-moves", "+0400"],  # decimal, zeros: fine
    [HELM_MISSION, "--timeout", "0.5", "watch", "m-0001", "--stream-timeout", "0"],
    [HELM_MISSION, "status", "m-0001"],
    [HELM_MISSION, "watch", "m-0001"],
    [HELM_MISSION, "list"],
    [SET_PREFERENCE, "m-0001", "left first"],
], ids=lambda a: " ".join(Path(str(x)).name for x in a))
def test_closed_port_exits_4(args):
    (port,) = free_ports(1)  # released again: nothing listens there
    proc = run_script(*args, address=f"127.0.0.1:{port}")
    assert proc.returncode == 4, describe(proc)
    assert "error: UNAVAILABLE" in proc.stderr
    assert proc.stdout == ""


# -- against helm-all -----------------------------------------------------------------------------
def test_watch_until_succeeded(finished_mission):
    _, mission_id, watched = finished_mission
    assert watched.returncode == 0, describe(watched)
    assert "succeeded" in watched.stdout
    # Not a TTY: plain lines, no progress-bar control characters; one line per decision.
    assert "\r" not in watched.stdout and "\x1b" not in watched.stdout
    step_lines = [l for l in watched.stdout.splitlines() if l.startswith("step ")]
    assert step_lines, describe(watched)
    assert "target (" in step_lines[0] and "pose (" in step_lines[0]
    assert watched.stdout.splitlines()[-1].startswith("final state: succeeded")


def test_status_json_and_summary(finished_mission):
    address, mission_id, _ = finished_mission
    proc = run_script(HELM_MISSION, "status", mission_id, "--json", address=address)
    assert proc.returncode == 0, describe(proc)
    status = json.loads(proc.stdout)
    assert status["mission_id"] == mission_id
    assert status["state"] == "MISSION_STATE_SUCCEEDED"
    assert status["planner"] == "nearest"
    assert status["step"] > 0
    assert status["explored_ratio"] > 0.9
    proc = run_script(HELM_MISSION, "status", mission_id, address=address)
    assert proc.returncode == 0, describe(proc)
    assert mission_id in proc.stdout and "succeeded" in proc.stdout


def test_set_preference_on_finished_mission_exits_3(finished_mission):
    address, mission_id, _ = finished_mission
    proc = run_script(SET_PREFERENCE, mission_id, "explore the left half first", address=address)
    assert proc.returncode == 3, describe(proc)
    assert "set_preference: error: FAILED_PRECONDITION" in proc.stderr


def test_set_preference_on_live_mission(server):
    # A nearest mission on a dungeon ends within a second, faster than a script starts; so the
    # mission is started and paused in-process (it is then not ended), then the scripts act on it.
    with MissionClient(server, timeout_s=10) as client:
        mission_id = client.start(generator_seed=3, planner="nearest", max_moves=400,
                                  step_interval_ms=20)
        client.pause(mission_id)
        status = client.get(mission_id)
        assert status.max_moves == 400
        assert status.state not in (MissionState.MISSION_STATE_SUCCEEDED,
                                    MissionState.MISSION_STATE_FAILED,
                                    MissionState.MISSION_STATE_STOPPED)
    proc = run_script(SET_PREFERENCE, mission_id, "explore the left half first", address=server)
    assert proc.returncode == 0, describe(proc)
    match = re.search(r"applies from step: (\d+)", proc.stdout)
    assert match, describe(proc)
    assert int(match.group(1)) >= 1
    assert "understood:" in proc.stdout

    # Wait until the pause has taken effect, then resume through the CLI.
    deadline = time.monotonic() + 5
    with MissionClient(server, timeout_s=10) as client:
        while client.get(mission_id).state != MissionState.MISSION_STATE_PAUSED:
            assert time.monotonic() < deadline, "the mission did not pause"
            time.sleep(0.02)
        assert client.get(mission_id).preference == "explore the left half first"
    proc = run_script(HELM_MISSION, "resume", mission_id, address=server)
    assert proc.returncode == 0, describe(proc)
    watched = run_script(HELM_MISSION, "watch", mission_id, address=server)
    assert watched.returncode in (0, 1), describe(watched)
    assert "preference changed" in watched.stdout
    assert "paused" in watched.stdout
    # It has ended now: stopping it again is a FAILED_PRECONDITION.
    proc = run_script(HELM_MISSION, "stop", mission_id, address=server)
    assert proc.returncode == 3, describe(proc)
    assert "helm_mission: error: FAILED_PRECONDITION" in proc.stderr


def test_set_preference_on_a_compiled_mission_says_who_compiled_it(server):
    # helm-all's gateway is the local backend: the rule-based compiler compiles the words.
    with MissionClient(server, timeout_s=10) as client:
        mission_id = client.start(generator_seed=3, planner="compiled",
                                  preference="explore the bottom-left corner first",
                                  max_moves=400, step_interval_ms=20)
        client.pause(mission_id)
    proc = run_script(SET_PREFERENCE, mission_id, "now the bottom-right corner", address=server)
    assert proc.returncode == 0, describe(proc)
    assert "understood: first the bottom-right corner\n" in proc.stdout, describe(proc)
    assert "source: rules (the rule-based compiler)\n" in proc.stdout, describe(proc)
    assert "fallback" not in proc.stdout, describe(proc)
    proc = run_script(SET_PREFERENCE, mission_id, "the kitchen", address=server)
    assert proc.returncode == 3, describe(proc)
    assert "INVALID_ARGUMENT" in proc.stderr and "could not use: kitchen" in proc.stderr
    with MissionClient(server, timeout_s=10) as client:
        client.stop(mission_id)
    watched = run_script(HELM_MISSION, "watch", mission_id, address=server)
    assert "(understood: first the bottom-left corner; by rules)" in watched.stdout, \
        describe(watched)
    assert "(understood: first the bottom-right corner; by rules)" in watched.stdout, \
        describe(watched)


def test_set_preference_after_step_waits_for_that_decision(server):
    with MissionClient(server, timeout_s=10) as client:
        mission_id = client.start(generator_seed=3, planner="compiled",
                                  preference="explore the bottom-left corner first",
                                  max_moves=400, step_interval_ms=200)
    # At 200 ms a step the script (a fresh Python process) has over a second to start before
    # step 12; it waits for step 5, so the change applies from the decision after it.
    proc = run_script(SET_PREFERENCE, mission_id, "now the bottom-right corner", "--after-step", 5,
                      address=server)
    assert proc.returncode == 0, describe(proc)
    match = re.search(r"applies from step: (\d+)", proc.stdout)
    assert match, describe(proc)
    assert 6 <= int(match.group(1)) <= 12, describe(proc)  # the next decision, not the first
    with MissionClient(server, timeout_s=10) as client:
        client.stop(mission_id)
    # A mission that ends first: exit 3, saying so; the preference is not changed.
    proc = run_script(SET_PREFERENCE, mission_id, "the left half", "--after-step", 100000,
                      address=server)
    assert proc.returncode == 3, describe(proc)
    assert "before step 100000" in proc.stderr, describe(proc)
    proc = run_script(SET_PREFERENCE, mission_id, "the left half", "--after-step", -1,
                      address=server)
    assert proc.returncode == 2, describe(proc)


def test_report_writes_png(finished_mission, tmp_path):
    address, mission_id, _ = finished_mission
    out = tmp_path / "report.png"
    proc = run_script(HELM_MISSION, "report", mission_id, "--out", out, address=address)
    assert proc.returncode == 0, describe(proc)
    data = out.read_bytes()
    assert data.startswith(PNG_SIGNATURE)
    assert len(data) > 100
    assert str(out) in proc.stdout
    for figure in ("travel distance", "steps", "coverage done", "p50", "p99"):
        assert figure in proc.stdout, describe(proc)


def test_list_shows_the_mission(finished_mission):
    address, mission_id, _ = finished_mission
    proc = run_script(HELM_MISSION, "list", address=address)
    assert proc.returncode == 0, describe(proc)
    assert mission_id in proc.stdout
    proc = run_script(HELM_MISSION, "list", "--json", address=address)
    assert proc.returncode == 0, describe(proc)
    assert mission_id in [m["mission_id"] for m in json.loads(proc.stdout)]


@pytest.mark.parametrize("command", [
    ["status", "m-nope"], ["watch", "m-nope"], ["report", "m-nope", "--out", "/dev/null"],
    ["pause", "m-nope"],
])
def test_unknown_mission_exits_3(server, command):
    proc = run_script(HELM_MISSION, *command, address=server)
    assert proc.returncode == 3, describe(proc)
    assert "helm_mission: error: NOT_FOUND" in proc.stderr


def test_unknown_mission_set_preference_exits_3(server):
    proc = run_script(SET_PREFERENCE, "m-nope", "x", address=server)
    assert proc.returncode == 3, describe(proc)
    assert "set_preference: error: NOT_FOUND" in proc.stderr


def test_bad_planner_is_invalid_argument(server):
    proc = run_script(HELM_MISSION, "start", "--generate", 3, "--planner", "no-such-planner",
                      address=server)
    assert proc.returncode == 3, describe(proc)
    assert "INVALID_ARGUMENT" in proc.stderr
    assert proc.stdout == ""


def test_llm_mission_through_the_client(server, tmp_path):
    """The paper's planner on the offline reasoner: watch shows its reasoning, report its figures,
    and a preference change is acknowledged as going to the model."""
    started = run_script(HELM_MISSION, "start", "--generate", 4, "--planner", "llm",
                         "--preference", "the rooms on the left first", "--step-interval-ms", 50,
                         address=server)  # paced so that it still runs when the change comes
    assert started.returncode == 0, describe(started)
    mission_id = started.stdout.strip()
    pref = run_script(SET_PREFERENCE, mission_id, "now the right side", address=server)
    assert pref.returncode == 0, describe(pref)
    assert "language model" in pref.stdout, describe(pref)
    watched = run_script(HELM_MISSION, "watch", mission_id, address=server, timeout=120)
    assert watched.returncode == 0, describe(watched)
    assert "local chose" in watched.stdout, describe(watched)
    assert "utility per metre" in watched.stdout or "frontier per metre" in watched.stdout
    report = run_script(HELM_MISSION, "report", mission_id, "--out", tmp_path / "llm.png",
                        address=server)
    assert report.returncode == 0, describe(report)
    assert re.search(r"language model\s+\d+ questions \(local\), \d+ calls, 0 fallbacks",
                     report.stdout), describe(report)


# -- watch when the mission service goes away -----------------------------------------------------
class _Stream:
    def __init__(self, events):
        self._events = iter(events)

    def __iter__(self):
        return self._events

    def cancel(self):
        pass


class _ShutDownService:
    """The mission service as `watch` sees it while it shuts down: GetMission answers once, the
    stream delivers `events`, and every later GetMission is UNAVAILABLE."""

    def __init__(self, events):
        self.events = events
        self.gets = 0

    def get(self, mission_id):
        self.gets += 1
        if self.gets > 1:
            raise HelmError("UNAVAILABLE", "failed to connect to all addresses")
        return mission_pb2.MissionStatus(mission_id=mission_id, max_moves=512,
                                         state=MissionState.MISSION_STATE_RUNNING)

    def watch(self, mission_id, timeout_s):
        return _Stream(self.events)


def watch_in_process(service, capsys):
    """`helm_mission.py watch m-0007 --plain`, run in this process against `service`."""
    args = helm_mission.build_parser().parse_args(["watch", "m-0007", "--plain"])
    code = helm_mission.run_command(helm_mission.PROG,
                                    lambda _client, a: helm_mission.cmd_watch(service, a), args)
    return code, capsys.readouterr()


def event(kind, state, step, message=""):
    return MissionEvent(mission_id="m-0007", kind=kind, state=state, step=step,
                        travel_distance_m=4.0 * step, explored_ratio=0.01 * step, message=message)


@pytest.mark.parametrize("state, message, code, final", [
    (MissionState.MISSION_STATE_STOPPED, "stopped: the mission service is shutting down", 1,
     "final state: stopped after 1 steps, 4.00 m, 1.00 % explored "
     "(stopped: the mission service is shutting down)"),
    (MissionState.MISSION_STATE_SUCCEEDED, "", 0,
     "final state: succeeded after 1 steps, 4.00 m, 1.00 % explored"),
], ids=["stopped", "succeeded"])
def test_watch_takes_the_exit_code_from_the_final_event_when_the_service_is_gone(
        state, message, code, final, capsys):
    service = _ShutDownService([
        event(MissionEvent.KIND_STARTED, MissionState.MISSION_STATE_RUNNING, 0),
        event(MissionEvent.KIND_STEP, MissionState.MISSION_STATE_RUNNING, 1),
        event(MissionEvent.KIND_FINISHED, state, 1, message),
    ])
    rc, out = watch_in_process(service, capsys)
    assert rc == code, out
    assert service.gets == 2  # it did ask, and the answer was UNAVAILABLE
    assert out.out.splitlines()[-1] == final, out
    assert out.err == "", out


def test_watch_without_a_final_event_reports_the_failed_call(capsys):
    # The stream ended early (no KIND_FINISHED) and the service is gone: exit 4, as for any
    # call that cannot connect.
    service = _ShutDownService(
        [event(MissionEvent.KIND_STEP, MissionState.MISSION_STATE_RUNNING, 1)])
    rc, out = watch_in_process(service, capsys)
    assert rc == 4, out
    assert "helm_mission: error: UNAVAILABLE" in out.err, out


def test_watch_exits_1_when_the_mission_service_shuts_down(tmp_path):
    # SIGTERM: the service stops its missions ("stopped: the mission service is shutting down"),
    # their streams end with the final event, then the server goes: GetMission is UNAVAILABLE.
    with helm_all(tmp_path) as ports:
        address = f"127.0.0.1:{ports[0]}"
        with MissionClient(address, timeout_s=10) as client:
            mission_id = client.start(generator_seed=7, planner="nearest", step_interval_ms=100)
        watcher = subprocess.Popen(script_cmd(HELM_MISSION, "watch", mission_id, address=address),
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   env=script_env(), cwd=str(REPO))
        try:
            first_step = ""
            while not first_step.startswith("step "):  # it follows the mission
                first_step = watcher.stdout.readline()
                assert first_step, watcher.stderr.read()
            ports.proc.send_signal(signal.SIGTERM)
            assert ports.proc.wait(timeout=10) == 0
            out, err = watcher.communicate(timeout=SCRIPT_TIMEOUT_S)
        finally:
            if watcher.poll() is None:
                watcher.kill()
                watcher.wait()
    assert watcher.returncode == 1, f"rc={watcher.returncode}\n{out}\n{err}"
    assert "finished: stopped - stopped: the mission service is shutting down" in out, out
    assert out.splitlines()[-1].startswith("final state: stopped after "), out
    assert err == "", err
