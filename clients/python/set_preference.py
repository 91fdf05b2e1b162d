#!/usr/bin/python3
"""set_preference: replace a running mission's preference and say what was understood.

Example:
  set_preference.py m-0001 "explore the left half first"
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from helm_client import EXIT_OK  # noqa: E402
from helm_mission import EXIT_CODES_HELP, add_connection_args, run_command  # noqa: E402

PROG = "set_preference"


def build_parser():
    parser = argparse.ArgumentParser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Replace a mission's preference (it applies from the next decision) and "
                    "print what the mission understood.",
        epilog=EXIT_CODES_HELP.replace("  1  watch: the mission failed or was stopped "
                                       "(report: the file could not be written)\n", ""))
    parser.add_argument("mission_id", metavar="MISSION_ID")
    parser.add_argument("text", metavar="TEXT", help='the new preference; "" clears it')
    add_connection_args(parser)
    return parser


def run(client, args):
    understood, applies_from_step = client.set_preference(args.mission_id, args.text)
    print(f"understood: {understood}")
    print(f"applies from step: {applies_from_step}")
    return EXIT_OK


def main(argv=None):
    args = build_parser().parse_args(argv)
    return run_command(PROG, run, args)


if __name__ == "__main__":
    sys.exit(main())
