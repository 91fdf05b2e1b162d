"""Python client of the HELM-Explore mission service (helm.v1.MissionService)."""

from helm_client.client import (  # noqa: F401
    DEFAULT_ADDRESS,
    EXIT_MISSION_NOT_SUCCEEDED,
    EXIT_OK,
    EXIT_RPC_ERROR,
    EXIT_UNAVAILABLE,
    EXIT_USAGE,
    MOTION_NAMES,
    TERMINAL_STATES,
    HelmError,
    MissionClient,
    MissionEvent,
    MissionState,
    event_kind_name,
    is_terminal,
    mission_pb2,
    state_name,
    types_pb2,
)

__all__ = [
    "DEFAULT_ADDRESS", "EXIT_MISSION_NOT_SUCCEEDED", "EXIT_OK", "EXIT_RPC_ERROR",
    "EXIT_UNAVAILABLE", "EXIT_USAGE", "MOTION_NAMES", "TERMINAL_STATES", "HelmError",
    "MissionClient", "MissionEvent", "MissionState", "event_kind_name", "is_terminal",
    "mission_pb2", "state_name", "types_pb2",
]
