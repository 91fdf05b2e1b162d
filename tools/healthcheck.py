#!/usr/bin/python3
"""Checks the standard gRPC health service of HELM servers (no extra packages needed).

usage: healthcheck.py [--wait SECONDS] [--service NAME] HOST:PORT [HOST:PORT ...]
Exit 0 when every address answers SERVING (within --wait seconds: 0..86400, default 0 = one
try), 1 when one does not, 2 for bad usage.
--service asks for one service by its full name (e.g. helm.v1.MissionService) instead of the
whole server; a server that does not hold it answers NOT_FOUND, which counts as not serving.
"""
import argparse
import math
import sys
import time

import grpc

SERVING = b"\x08\x01"  # HealthCheckResponse{status: SERVING}
MAX_WAIT_S = 86400


def wait_seconds(text: str) -> float:
    """--wait: a finite number of seconds in 0..MAX_WAIT_S."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: '{text}'") from None
    if not (math.isfinite(value) and 0 <= value <= MAX_WAIT_S):
        raise argparse.ArgumentTypeError(f"must be in 0..{MAX_WAIT_S} seconds: '{text}'")
    return value


def utf8_text(text: str) -> str:
    """Valid UTF-8 (a byte such as 0xff in an argument reaches Python as a lone surrogate)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        shown = ascii(text.encode("utf-8", "surrogateescape"))[1:]
        raise argparse.ArgumentTypeError(f"not valid UTF-8: {shown}") from None
    return text


def address_arg(text: str) -> str:
    """HOST:PORT: valid UTF-8, not empty."""
    if not utf8_text(text):
        raise argparse.ArgumentTypeError("must not be empty")
    return text


def check_request(service: str) -> bytes:
    """HealthCheckRequest{service}: field 1, length-delimited; empty = the whole server."""
    name = service.encode()
    if not name:
        return b""
    if len(name) > 127:
        raise ValueError("service name longer than 127 bytes")
    return b"\x0a" + bytes([len(name)]) + name


def serving(address: str, timeout: float, service: str = "") -> bool:
    with grpc.insecure_channel(address) as channel:
        check = channel.unary_unary(
            "/grpc.health.v1.Health/Check",
            request_serializer=lambda b: b,
            response_deserializer=lambda b: b,
        )
        try:
            return check(check_request(service), timeout=timeout) == SERVING
        except grpc.RpcError:
            return False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wait", type=wait_seconds, default=0.0, metavar="SECONDS",
                        help=f"keep trying for this many seconds, 0..{MAX_WAIT_S} (default: 0)")
    parser.add_argument("--service", default="", type=utf8_text, metavar="NAME",
                        help="a service's full name, e.g. helm.v1.MissionService (default: the server)")
    parser.add_argument("addresses", nargs="+", metavar="HOST:PORT", type=address_arg)
    args = parser.parse_args()
    if len(args.service.encode()) > 127:
        parser.error("--service: a name longer than 127 bytes")
    deadline = time.monotonic() + args.wait
    pending = list(args.addresses)
    while True:
        pending = [a for a in pending if not serving(a, timeout=1.0, service=args.service)]
        if not pending:
            return 0
        if time.monotonic() >= deadline:
            print("not serving: " + ", ".join(pending), file=sys.stderr)
            return 1
        time.sleep(0.2)


if __name__ == "__main__":
    sys.exit(main())
