"""tools/healthcheck.py against the real helm-all: the whole server and each service by name."""

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from helm_server import REPO, free_ports, helm_all  # noqa: E402

HEALTHCHECK = REPO / "tools" / "healthcheck.py"
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable


def healthcheck(*args):
    return subprocess.run([PYTHON, str(HEALTHCHECK), *args], capture_output=True, text=True,
                          timeout=30)


@pytest.fixture(scope="module")
def ports(tmp_path_factory):
    with helm_all(tmp_path_factory.mktemp("helm-all")) as p:
        yield p


def test_every_server_and_its_own_service_are_serving(ports):
    names = ["MissionService", "SimulationService", "MappingService", "GraphService",
             "PromptService", "LlmGatewayService"]
    addresses = [f"127.0.0.1:{p}" for p in ports]
    assert healthcheck(*addresses).returncode == 0
    for address, name in zip(addresses, names):
        done = healthcheck("--service", f"helm.v1.{name}", address)
        assert done.returncode == 0, (name, done.stderr)


def test_a_service_the_server_does_not_hold_is_not_serving(ports):
    done = healthcheck("--service", "helm.v1.GraphService", f"127.0.0.1:{ports[0]}")
    assert done.returncode == 1
    assert f"not serving: 127.0.0.1:{ports[0]}" in done.stderr


def test_a_closed_port_is_not_serving():
    (port,) = free_ports(1)
    done = healthcheck(f"127.0.0.1:{port}")
    assert done.returncode == 1 and "not serving" in done.stderr


def test_an_overlong_service_name_is_a_usage_error():
    done = healthcheck("--service", "x" * 200, "127.0.0.1:1")
    assert done.returncode == 2 and "longer than 127 bytes" in done.stderr


@pytest.mark.parametrize("args, says", [
    (["--wait", "nan", "127.0.0.1:1"], "argument --wait: must be in 0..86400 seconds: 'nan'"),
    (["--wait", "inf", "127.0.0.1:1"], "argument --wait: must be in 0..86400 seconds: 'inf'"),
    (["--wait", "1e300", "127.0.0.1:1"], "argument --wait: must be in 0..86400 seconds"),
    (["--wait", "-1", "127.0.0.1:1"], "argument --wait: must be in 0..86400 seconds: '-1'"),
    (["--wait", "soon", "127.0.0.1:1"], "argument --wait: not a number: 'soon'"),
    (["--service", b"\xff", "127.0.0.1:1"], "argument --service: not valid UTF-8: '\\xff'"),
    ([b"\xff:1"], "argument HOST:PORT: not valid UTF-8: '\\xff:1'"),
    ([""], "argument HOST:PORT: must not be empty"),
    (["127.0.0.1:1", ""], "argument HOST:PORT: must not be empty"),
], ids=["wait-nan", "wait-inf", "wait-huge", "wait-negative", "wait-word", "service-not-utf8",
        "address-not-utf8", "address-empty", "second-address-empty"])
def test_bad_arguments_are_usage_errors(args, says):
    done = subprocess.run([PYTHON, str(HEALTHCHECK), *args], capture_output=True, timeout=30)
    stderr = done.stderr.decode(errors="replace")
    assert done.returncode == 2, stderr
    assert "usage:" in stderr and says in stderr, stderr
    assert "Traceback" not in stderr, stderr


def test_wait_zero_is_one_try():
    (port,) = free_ports(1)
    done = healthcheck("--wait", "0", f"127.0.0.1:{port}")
    assert done.returncode == 1 and f"not serving: 127.0.0.1:{port}" in done.stderr
