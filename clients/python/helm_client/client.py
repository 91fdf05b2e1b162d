"""A small synchronous client for helm.v1.MissionService.

Every unary call carries a deadline (``timeout_s``); ``watch`` takes its own, possibly unlimited,
deadline because a mission's event stream lasts as long as the mission. gRPC failures are raised
as :class:`HelmError` with the status code's name, so scripts can print
``error: NOT_FOUND: unknown mission 'x' ...``.
"""

import os
import sys

import grpc

# The generated modules import each other as ``from helm.v1 import types_pb2``: the ``gen``
# folder itself has to be on sys.path.
_GEN_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gen")
if _GEN_DIR not in sys.path:
    sys.path.insert(0, _GEN_DIR)

try:
    from helm.v1 import mission_pb2, mission_pb2_grpc, types_pb2  # noqa: E402
except ImportError as e:  # pragma: no cover - only without generated stubs
    raise ImportError(
        f"helm_client: the generated gRPC stubs are missing from {_GEN_DIR} ({e}); build the "
        "project (CMake regenerates them) or run: /usr/bin/python3 -m grpc_tools.protoc -I proto "
        "--python_out=clients/python/helm_client/gen --grpc_python_out=clients/python/helm_client/gen "
        "proto/helm/v1/*.proto") from e

DEFAULT_ADDRESS = "127.0.0.1:50051"

# Exit codes shared by the scripts.
EXIT_OK = 0
EXIT_MISSION_NOT_SUCCEEDED = 1  # watch: the mission failed or was stopped
EXIT_USAGE = 2                  # argparse
EXIT_RPC_ERROR = 3
EXIT_UNAVAILABLE = 4            # cannot connect

MissionState = mission_pb2.MissionState
MissionEvent = mission_pb2.MissionEvent

_STATE_PREFIX = "MISSION_STATE_"
TERMINAL_STATES = frozenset(
    (MissionState.MISSION_STATE_SUCCEEDED, MissionState.MISSION_STATE_FAILED,
     MissionState.MISSION_STATE_STOPPED))

_MOTIONS = {
    "jump": types_pb2.MOTION_MODE_GRAPH_JUMP,
    "graph_jump": types_pb2.MOTION_MODE_GRAPH_JUMP,
    "continuous": types_pb2.MOTION_MODE_CONTINUOUS,
}
MOTION_NAMES = ("jump", "continuous")

# A report carries a PNG; leave room above gRPC's 4 MiB default.
_CHANNEL_OPTIONS = [
    ("grpc.max_receive_message_length", 64 * 1024 * 1024),
    ("grpc.max_send_message_length", 16 * 1024 * 1024),
]


def state_name(value):
    """The MissionState enum value as a short lower-case word: "running", "succeeded", ..."""
    try:
        name = MissionState.Name(int(value))
    except ValueError:
        return f"unknown({int(value)})"
    if name.startswith(_STATE_PREFIX):
        name = name[len(_STATE_PREFIX):]
    return name.lower()


def event_kind_name(value):
    """The MissionEvent.Kind enum value as a short lower-case word: "step", "finished", ..."""
    try:
        name = MissionEvent.Kind.Name(int(value))
    except ValueError:
        return f"unknown({int(value)})"
    return name[len("KIND_"):].lower() if name.startswith("KIND_") else name.lower()


def is_terminal(value):
    """True for succeeded, failed and stopped."""
    return int(value) in TERMINAL_STATES


class HelmError(Exception):
    """A failed call: ``code_name`` is the gRPC status code's name ("NOT_FOUND", ...)."""

    def __init__(self, code_name, message):
        super().__init__(f"{code_name}: {message}")
        self.code_name = code_name
        self.message = message

    @property
    def unavailable(self):
        """The server could not be reached."""
        return self.code_name == "UNAVAILABLE"

    @property
    def exit_code(self):
        """The scripts' exit code for this error: 4 when unreachable, else 3."""
        return EXIT_UNAVAILABLE if self.unavailable else EXIT_RPC_ERROR

    @classmethod
    def from_rpc_error(cls, err):
        code = None
        details = None
        try:
            code = err.code()
            details = err.details()
        except Exception:  # not a grpc.Call
            pass
        code_name = code.name if isinstance(code, grpc.StatusCode) else "UNKNOWN"
        return cls(code_name, details if details else str(err))


class MissionClient:
    """Wraps a MissionServiceStub over an insecure channel.

    Usable as a context manager; ``close()`` releases the channel.
    """

    def __init__(self, address=DEFAULT_ADDRESS, timeout_s=10.0):
        self.address = address
        self.timeout_s = timeout_s
        self._channel = grpc.insecure_channel(address, options=_CHANNEL_OPTIONS)
        self._stub = mission_pb2_grpc.MissionServiceStub(self._channel)

    # -- lifetime -------------------------------------------------------------------------------
    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def wait_ready(self, timeout_s=None):
        """Blocks until the channel is connected; HelmError("UNAVAILABLE", ...) on timeout."""
        timeout = self.timeout_s if timeout_s is None else timeout_s
        try:
            grpc.channel_ready_future(self._channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise HelmError("UNAVAILABLE",
                            f"no server at {self.address} after {timeout:g} s") from None

    # -- helpers --------------------------------------------------------------------------------
    def _call(self, method, request):
        try:
            return method(request, timeout=self.timeout_s)
        except grpc.RpcError as err:
            raise HelmError.from_rpc_error(err) from None

    @staticmethod
    def _ref(mission_id):
        return mission_pb2.MissionRef(mission_id=mission_id)

    # -- calls ----------------------------------------------------------------------------------
    def start(self, map_path=None, generator_seed=None, planner="tare_local", preference="",
              max_moves=0, seed=0, motion="jump", mapping_backend="grid", step_interval_ms=0):
        """Starts a mission on a map file or a generated dungeon; returns its id."""
        if map_path is not None and generator_seed is not None:
            raise ValueError("give map_path or generator_seed, not both")
        world = types_pb2.WorldSource()
        if map_path is not None:
            world.map_path = str(map_path)
        elif generator_seed is not None:
            world.generator_seed = int(generator_seed)
        if isinstance(motion, str):
            try:
                motion_value = _MOTIONS[motion.lower()]
            except KeyError:
                raise ValueError(
                    f"motion: unknown mode '{motion}'; known: {', '.join(MOTION_NAMES)}") from None
        else:
            motion_value = int(motion)
        request = mission_pb2.StartMissionRequest(
            world=world,
            planner=planner or "",
            preference=preference or "",
            limits=mission_pb2.MissionLimits(max_moves=int(max_moves or 0),
                                             step_interval_ms=int(step_interval_ms or 0)),
            seed=int(seed or 0),
            motion=motion_value,
            mapping_backend=mapping_backend or "",
        )
        return self._call(self._stub.StartMission, request).mission_id

    def set_preference(self, mission_id, text):
        """Replaces the preference; returns (understood, applies_from_step)."""
        reply = self.set_preference_reply(mission_id, text)
        return reply.understood, reply.applies_from_step

    def set_preference_reply(self, mission_id, text):
        """Replaces the preference; returns the SetPreferenceReply (understood, applies_from_step,
        and for the compiled planner source "llm" or "rules", structured, fallback and
        fallback_reason)."""
        return self._call(self._stub.SetPreference,
                          mission_pb2.SetPreferenceRequest(mission_id=mission_id, text=text))

    def pause(self, mission_id):
        return self._call(self._stub.Pause, self._ref(mission_id))

    def resume(self, mission_id):
        return self._call(self._stub.Resume, self._ref(mission_id))

    def stop(self, mission_id):
        return self._call(self._stub.Stop, self._ref(mission_id))

    def get(self, mission_id):
        return self._call(self._stub.GetMission, self._ref(mission_id))

    def list(self, page_size=0):
        """All missions' MissionStatus (summaries: no llm exchange), as a list, page by page."""
        out, token = [], ""
        while True:
            reply = self._call(self._stub.ListMissions,
                               mission_pb2.ListMissionsRequest(page_size=page_size,
                                                               page_token=token))
            out.extend(reply.missions)
            token = reply.next_page_token
            if not token:
                return out

    def report(self, mission_id):
        return self._call(self._stub.GetReport, self._ref(mission_id))

    def watch(self, mission_id, timeout_s=86400.0):
        """Iterates the mission's MissionEvents: the history first, then live, until it ends.

        ``timeout_s`` is the deadline of the whole stream (default one day; None means none).
        Errors are raised as HelmError while iterating. Closing the iterator cancels the stream.
        """
        call = self._stub.WatchMission(self._ref(mission_id), timeout=timeout_s)
        return _EventStream(call)


class _EventStream:
    """An iterator over a server stream that converts errors and cancels on close."""

    def __init__(self, call):
        self._call = call

    def __iter__(self):
        return self

    def __next__(self):
        try:
            return next(self._call)
        except grpc.RpcError as err:
            raise HelmError.from_rpc_error(err) from None

    def cancel(self):
        self._call.cancel()

    close = cancel

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.cancel()
        return False
