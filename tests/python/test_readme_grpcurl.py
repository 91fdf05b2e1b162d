"""Sends the README's grpcurl commands, exactly as written, to a real `helm-all` server.

The commands are the `grpcurl ` lines inside the README's fenced code blocks, and the
`NAME=$(grpcurl ... | FILTER)` lines that keep a reply's field in a shell variable: the filter runs
(bash) on the reply, and `$NAME` in a later body is replaced by what it printed. They go through
our own reflection client (reflection_client.py), since grpcurl itself is not installed. The server
runs on free ports (the README's 50051..50056 are mapped onto them) with the shared DARE maps
when ../shared/maps/dare_train exists; without them, with a maps folder holding a small map of
our own named "1.png" (helm_server.write_dare_map), so every command is asserted either way. The
binary comes from $HELM_BIN_DIR (default: <repo>/build/bin); the server tests skip when it is
missing.

Run: cd <repo> && /usr/bin/python3 -m pytest -q tests/python/test_readme_grpcurl.py
"""

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import grpc
import pytest

HERE = Path(__file__).resolve().parent
REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
MAPS_DIR = Path(__file__).resolve().parents[3] / "shared" / "maps" / "dare_train"

README_PORTS = [50051, 50052, 50053, 50054, 50055, 50056]  # mission, simulation, ... llm_gateway
WATCH_TIMEOUT_S = 5.0  # the README's watched mission runs ~30 s; read its first events only
EXPECTED_COMMANDS = 8

sys.path.insert(0, str(HERE))
from helm_server import helm_all, log_tail, write_dare_map  # noqa: E402,F401
from reflection_client import (BodyParseError, ReflectionClient, RpcError,  # noqa: E402
                               list_services)


# -- the README's commands ------------------------------------------------------------------------
# NAME=$(grpcurl ... | FILTER): the reply goes through FILTER into $NAME.
CAPTURE = re.compile(r"(?P<var>[A-Za-z_][A-Za-z0-9_]*)=\$\((?P<command>grpcurl .*?) \| "
                     r"(?P<filter>.+)\)")
VARIABLE = re.compile(r"\$(?:\{(\w+)\}|(\w+))")


def readme_grpcurl_lines(path=README):
    """Every line inside a fenced code block that starts with 'grpcurl ' or captures one's
    reply (NAME=$(grpcurl ...)), in order."""
    lines, fenced = [], False
    for line in path.read_text(encoding="utf-8").splitlines():
        stripped = line.strip()
        if stripped.startswith("```"):
            fenced = not fenced
            continue
        if fenced and (stripped.startswith("grpcurl ") or CAPTURE.fullmatch(stripped)):
            lines.append(stripped)
    return lines


def split_capture(line):
    """(grpcurl command, variable or None, filter or None)."""
    match = CAPTURE.fullmatch(line)
    if not match:
        return line, None, None
    return match.group("command"), match.group("var"), match.group("filter")


def substitute(body, variables, line):
    """$NAME / ${NAME} in a body, from the variables captured so far."""
    def value(match):
        name = match.group(1) or match.group(2)
        assert name in variables, f"${name} is used before a line sets it: {line}"
        return variables[name]
    return VARIABLE.sub(value, body) if body is not None else None


def parse_grpcurl(line):
    """'grpcurl -plaintext [-d BODY] HOST:PORT (list | METHOD)' -> dict."""
    words = shlex.split(line)
    assert words and words[0] == "grpcurl", line
    plaintext, body, positional = False, None, []
    i = 1
    while i < len(words):
        word = words[i]
        if word in ("-plaintext", "--plaintext"):
            plaintext = True
        elif word in ("-d", "--d"):
            if i + 1 >= len(words):
                raise ValueError(f"-d without a body in: {line}")
            body = words[i + 1]
            i += 1
        elif word.startswith("-"):
            raise ValueError(f"unsupported grpcurl flag {word!r} in: {line}")
        else:
            positional.append(word)
        i += 1
    if len(positional) != 2:
        raise ValueError(f"expected ADDRESS and (list | METHOD), got {positional} in: {line}")
    address, target = positional
    match = re.fullmatch(r"(.+):(\d+)", address)
    if not match:
        raise ValueError(f"address {address!r} is not host:port in: {line}")
    return {"line": line, "plaintext": plaintext, "body": body, "host": match.group(1),
            "port": int(match.group(2)), "target": target}


COMMANDS_LINES = readme_grpcurl_lines()


def test_readme_lists_the_grpcurl_commands():
    assert len(COMMANDS_LINES) == EXPECTED_COMMANDS, COMMANDS_LINES
    commands = [parse_grpcurl(split_capture(line)[0]) for line in COMMANDS_LINES]
    assert all(c["plaintext"] for c in commands)
    assert all(c["port"] in README_PORTS for c in commands)
    assert commands[0]["target"] == "list" and commands[0]["body"] is None
    for c in commands[1:]:
        assert c["target"].startswith(("helm.v1.MissionService/",
                                       "helm.v1.LlmGatewayService/")), c["line"]
        json.loads(c["body"])  # every body is valid JSON as written
    assert commands[-1]["target"] == "helm.v1.LlmGatewayService/CompilePreference"
    assert commands[-1]["port"] == 50056


# -- the server -----------------------------------------------------------------------------------
# -- the server -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """helm-all on free ports; yields {README port: actual port}; SIGTERMs it afterwards."""
    log_dir = tmp_path_factory.mktemp("helm-all")
    maps_dir = MAPS_DIR
    if not maps_dir.is_dir():  # the README's "1.png": a map of our own, four rooms in a row
        maps_dir = tmp_path_factory.mktemp("maps")
        write_dare_map(maps_dir / "1.png", rooms=4)
    extra = ["--maps_dir", str(maps_dir)]
    with helm_all(log_dir, extra) as ports:
        yield {"ports": dict(zip(README_PORTS, ports)), "log": log_dir / "helm-all.log"}


def local_address(command, server):
    port = server["ports"].get(command["port"])
    if port is None:
        raise AssertionError(f"README port {command['port']} is none of {README_PORTS}: "
                             f"{command['line']}")
    return f"{command['host']}:{port}"


def mission_address(server):
    return f"127.0.0.1:{server['ports'][50051]}"


@pytest.fixture(scope="module")
def readme_results(server):
    """Sends the README's commands in order; one outcome per command, in README order:
    {"command", "services" | "responses" (parsed JSON), "error" (RpcError or None), and for a
    line that captures the reply, "captured": (variable, value)}."""
    outcomes, variables = [], {}
    for line in COMMANDS_LINES:
        grpcurl_line, variable, shell_filter = split_capture(line)
        command = parse_grpcurl(grpcurl_line)
        command["body"] = substitute(command["body"], variables, line)
        outcome = {"command": command, "error": None}
        with ReflectionClient(local_address(command, server), plaintext=command["plaintext"],
                              stream_timeout=WATCH_TIMEOUT_S) as client:
            if command["target"] == "list":
                outcome["services"] = client.list_services()
            else:
                try:
                    texts = client.invoke(command["target"], command["body"])
                except RpcError as e:
                    texts = e.responses
                    outcome["error"] = e
                outcome["responses"] = [json.loads(t) for t in texts]
        if variable:  # the README's filter, on the reply as grpcurl prints it
            done = subprocess.run(["bash", "-c", shell_filter],
                                  input="".join(t + "\n" for t in texts), capture_output=True,
                                  text=True, timeout=10)
            assert done.returncode == 0, f"{shell_filter}: {done.stderr}"
            variables[variable] = done.stdout.strip()
            outcome["captured"] = (variable, variables[variable])
        outcomes.append(outcome)
    return outcomes


def outcomes_for(results, method):
    return [r for r in results if r["command"]["target"] == f"helm.v1.MissionService/{method}"]


def only_response(outcome, server):
    assert outcome["error"] is None, (f"{outcome['command']['line']}\n-> {outcome['error']}\n"
                                      f"{log_tail(server['log'])}")
    assert len(outcome["responses"]) == 1, outcome
    return outcome["responses"][0]


# -- the README's commands against the server -----------------------------------------------------
def test_list(readme_results):
    (listed,) = [r for r in readme_results if r["command"]["target"] == "list"]
    assert "helm.v1.MissionService" in listed["services"]
    assert "grpc.health.v1.Health" in listed["services"]


def captured_id(readme_results):
    (captured,) = [r["captured"] for r in readme_results if "captured" in r]
    return captured[1]


def test_start_mission_returns_ids_in_order(readme_results, server):
    starts = outcomes_for(readme_results, "StartMission")
    assert len(starts) == 2
    assert [only_response(s, server).get("missionId") for s in starts] == ["m-0001", "m-0002"]
    # Where a preference is given, the planner reads it.
    for start in starts:
        body = json.loads(start["command"]["body"])
        if body.get("preference"):
            assert body.get("planner") in ("compiled", "llm"), start["command"]["line"]


def test_the_started_missions_id_is_captured_from_the_reply(readme_results):
    (captured,) = [r for r in readme_results if "captured" in r]
    assert captured["command"]["target"] == "helm.v1.MissionService/StartMission"
    assert captured["captured"] == ("ID", captured["responses"][0]["missionId"]), captured
    assert json.loads(captured["command"]["body"])["planner"] == "compiled"
    # Every later mission_id is the captured one, none written out.
    later = readme_results[readme_results.index(captured) + 1:]
    ids = [json.loads(r["command"]["body"])["mission_id"] for r in later
           if r["command"]["body"] and "mission_id" in json.loads(r["command"]["body"])]
    assert ids and set(ids) == {captured["captured"][1]}, ids
    assert all('"$ID"' in r["command"]["line"] for r in later
               if '"mission_id"' in r["command"]["line"])


def test_watch_mission_streams_events(readme_results):
    (watch,) = outcomes_for(readme_results, "WatchMission")
    error = watch["error"]
    # The mission takes up to 300 moves at 100 ms: the stream is read for WATCH_TIMEOUT_S only;
    # it either ended by itself or hit that deadline after delivering events.
    if error is not None:
        assert error.code == grpc.StatusCode.DEADLINE_EXCEEDED, str(error)
    events = watch["responses"]
    assert len(events) >= 1, f"no event within {WATCH_TIMEOUT_S:g} s ({error})"
    assert all(e.get("missionId") == captured_id(readme_results) for e in events), events[:3]


def test_set_preference(readme_results, server):
    (setp,) = outcomes_for(readme_results, "SetPreference")
    reply = only_response(setp, server)
    # The mission is compiled: the words became a region, compiled by the rules (local backend).
    assert reply.get("understood") == "first the bottom-right corner", reply
    assert reply.get("source") == "rules", reply
    assert "appliesFromStep" in reply, reply


def test_get_mission_shows_the_new_preference(readme_results, server):
    (get,) = outcomes_for(readme_results, "GetMission")
    status = only_response(get, server)
    assert status.get("missionId") == captured_id(readme_results), status
    assert status.get("preference") == "now the bottom-right corner", status


def test_list_missions_lists_both(readme_results, server):
    (lst,) = outcomes_for(readme_results, "ListMissions")
    reply = only_response(lst, server)
    ids = sorted(m.get("missionId") for m in reply.get("missions", []))
    assert ids == ["m-0001", "m-0002"], reply


def test_compile_preference_answers_the_structured_form(readme_results, server):
    (compiled,) = [r for r in readme_results
                   if r["command"]["target"] == "helm.v1.LlmGatewayService/CompilePreference"]
    reply = only_response(compiled, server)
    # helm-all's gateway runs the local backend: the rule-based compiler.
    assert reply.get("source") == "rules", reply
    assert reply.get("backend") == "local", reply
    assert not reply.get("fallback"), reply
    assert reply.get("understood") == ("first the bottom-left corner; then the right half; "
                                       "stay out of the centre"), reply
    stages = reply["structured"]["stages"]
    assert [s["regions"][0]["name"] for s in stages] == ["bottom-left corner", "right half"]
    first = stages[0]["regions"][0]
    assert first["frame"] == "FRAME_EXTENT" and first["shape"] == "SHAPE_BOX", first
    assert (first.get("x0", 0), first.get("y0", 0), first["x1"], first["y1"]) == (0, 0, 0.5, 0.5)
    assert reply["structured"]["avoid"][0]["name"] == "centre", reply


# -- errors ---------------------------------------------------------------------------------------
def test_unknown_field_is_a_clear_parse_error(server):
    with ReflectionClient(mission_address(server)) as client:
        with pytest.raises(BodyParseError) as caught:
            client.invoke("helm.v1.MissionService/GetMission", '{"mission_idd": "x"}')
    assert "mission_idd" in str(caught.value)
    assert "helm.v1.MissionRef" in str(caught.value)


def test_unknown_mission_is_not_found(server):
    with ReflectionClient(mission_address(server)) as client:
        with pytest.raises(RpcError) as caught:
            client.invoke("helm.v1.MissionService/GetMission", '{"mission_id": "m-0042"}')
    assert caught.value.code == grpc.StatusCode.NOT_FOUND
    assert "m-0042" in caught.value.details
