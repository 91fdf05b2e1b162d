#!/usr/bin/python3
"""Checks the standard gRPC health service of HELM servers (no extra packages needed).

usage: healthcheck.py [--wait SECONDS] HOST:PORT [HOST:PORT ...]
Exit 0 when every address answers SERVING (within --wait seconds, default 0 = one try), else 1.
"""
import argparse
import sys
import time

import grpc

SERVING = b"\x08\x01"  # HealthCheckResponse{status: SERVING}


def serving(address: str, timeout: float) -> bool:
    with grpc.insecure_channel(address) as channel:
        check = channel.unary_unary(
            "/grpc.health.v1.Health/Check",
            request_serializer=lambda b: b,
            response_deserializer=lambda b: b,
        )
        try:
            return check(b"", timeout=timeout) == SERVING  # empty request = whole server
        except grpc.RpcError:
            return False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wait", type=float, default=0.0, help="keep trying for this many seconds")
    parser.add_argument("addresses", nargs="+", metavar="HOST:PORT")
    args = parser.parse_args()
    deadline = time.monotonic() + args.wait
    pending = list(args.addresses)
    while True:
        pending = [a for a in pending if not serving(a, timeout=1.0)]
        if not pending:
            return 0
        if time.monotonic() >= deadline:
            print("not serving: " + ", ".join(pending), file=sys.stderr)
            return 1
        time.sleep(0.2)


if __name__ == "__main__":
    sys.exit(main())
