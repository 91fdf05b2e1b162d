#!/usr/bin/python3
"""Checks the standard gRPC health service of HELM servers (no extra packages needed).

usage: healthcheck.py [--wait SECONDS] [--service NAME] HOST:PORT [HOST:PORT ...]
Exit 0 when every address answers SERVING (within --wait seconds, default 0 = one try), else 1.
--service asks for one service by its full name (e.g. helm.v1.MissionService) instead of the
whole server; a server that does not hold it answers NOT_FOUND, which counts as not serving.
"""
import argparse
import sys
import time

import grpc

SERVING = b"\x08\x01"  # HealthCheckResponse{status: SERVING}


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
    parser.add_argument("--wait", type=float, default=0.0, help="keep trying for this many seconds")
    parser.add_argument("--service", default="",
                        help="a service's full name, e.g. helm.v1.MissionService (default: the server)")
    parser.add_argument("addresses", nargs="+", metavar="HOST:PORT")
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
