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
                    "print what the mission understood and, for the compiled planner, who "
                    "compiled it (llm or rules).",
        epilog=EXIT_CODES_HELP.replace("  1  watch: the mission failed or was stopped "
                                       "(report: the file could not be written)\n", ""))
    parser.add_argument("mission_id", metavar="MISSION_ID")
    parser.add_argument("text", metavar="TEXT", help='the new preference; "" clears it')
    add_connection_args(parser)
    return parser


def source_line(reply):
    """Who compiled the preference (compiled planner), and why the rules did if they stood in."""
    if not reply.source:
        return None
    who = {"llm": "llm (the language model)", "rules": "rules (the rule-based compiler)"}
    line = f"source: {who.get(reply.source, reply.source)}"
    if reply.fallback:
        line += f"; fallback: {reply.fallback_reason}"
    return line


def run(client, args):
    reply = client.set_preference_reply(args.mission_id, args.text)
    print(f"understood: {reply.understood}")
    line = source_line(reply)
    if line:
        print(line)
    print(f"applies from step: {reply.applies_from_step}")
    return EXIT_OK


def main(argv=None):
    args = build_parser().parse_args(argv)
    return run_command(PROG, run, args)


if __name__ == "__main__":
    sys.exit(main())
