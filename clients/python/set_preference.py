#!/usr/bin/python3
"""set_preference: replace a running mission's preference and say what was understood.

Examples:
  set_preference.py m-0001 "explore the left half first"
  set_preference.py m-0001 "now the bottom-right corner" --after-step 15   # waits for step 15
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from helm_client import EXIT_OK, EXIT_RPC_ERROR, is_terminal  # noqa: E402
from helm_mission import (EXIT_CODES_HELP, add_connection_args, non_negative_int32,  # noqa: E402
                          run_command, utf8_text)

PROG = "set_preference"


def build_parser():
    parser = argparse.ArgumentParser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Replace a mission's preference (it applies from the next decision) and "
                    "print what the mission understood and, for the compiled planner, who "
                    "compiled it (llm or rules).",
        epilog=EXIT_CODES_HELP.replace("  1  watch: the mission failed or was stopped "
                                       "(report: the file could not be written)\n", ""))
    parser.add_argument("mission_id", metavar="MISSION_ID", type=utf8_text)
    parser.add_argument("text", metavar="TEXT", type=utf8_text,
                        help='the new preference; "" clears it')
    parser.add_argument("--after-step", type=non_negative_int32, default=0, metavar="N",
                        help="wait (following the mission's events) until it has made N "
                             "decisions, then change it — the paper's switch at step 15 is "
                             "--after-step 15; exit 3 if the mission ends first")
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


def wait_for_step(client, mission_id, step):
    """Follows the mission's events until it has made `step` decisions. Returns None, or the
    message to print (exit 3) when it ended before."""
    status = client.get(mission_id)
    if status.step >= step:
        return None
    if is_terminal(status.state):
        return f"mission '{mission_id}' has ended at step {status.step}, before step {step}"
    last = None
    with client.watch(mission_id) as events:
        for event in events:
            if event.step >= step:
                return None
            last = event
    # From the last event: the service may be gone once the stream ended (it shut down).
    ended_at = last.step if last is not None else status.step
    why = f" ({last.message})" if last is not None and last.message else ""
    return f"mission '{mission_id}' ended at step {ended_at}, before step {step}{why}"


def run(client, args):
    if args.after_step > 0:
        why = wait_for_step(client, args.mission_id, args.after_step)
        if why:
            print(f"{PROG}: error: {why}", file=sys.stderr)
            return EXIT_RPC_ERROR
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
