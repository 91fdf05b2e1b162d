#!/usr/bin/python3
"""helm_mission: start, watch and control HELM-Explore missions over gRPC.

Examples:
  ID=$(helm_mission.py start --generate 3 --planner nearest)
  helm_mission.py watch "$ID"
  helm_mission.py status "$ID" --json
  helm_mission.py report "$ID" --out out/report.png
"""

import argparse
import math
import os
import re
import shutil
import sys
import textwrap
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from google.protobuf import json_format  # noqa: E402

from helm_client import (  # noqa: E402
    DEFAULT_ADDRESS,
    EXIT_MISSION_NOT_SUCCEEDED,
    EXIT_OK,
    EXIT_RPC_ERROR,
    EXIT_USAGE,
    MOTION_NAMES,
    HelmError,
    MissionClient,
    MissionEvent,
    MissionState,
    is_terminal,
    state_name,
)

PROG = "helm_mission"
ADDRESS_ENV = "HELM_MISSION_ADDRESS"

EXIT_CODES_HELP = """exit codes:
  0  ok
  1  watch: the mission failed or was stopped (report: the file could not be written)
  2  bad usage
  3  the call failed (printed as "error: CODE: message")
  4  cannot connect to the mission service (UNAVAILABLE)"""


# -- shared by the scripts ------------------------------------------------------------------------
def default_address():
    return os.environ.get(ADDRESS_ENV) or DEFAULT_ADDRESS


# The longest deadline the scripts take (11.6 days). gRPC Python takes one past the year 2262
# (int64 nanoseconds; now + about 7e9 s) for one that has passed: DEADLINE_EXCEEDED at once.
MAX_TIMEOUT_S = 1_000_000

INT32_MAX = 2**31 - 1
UINT64_MAX = 2**64 - 1
_DECIMAL = re.compile(r"[+-]?[0-9]+")


def timeout_seconds(text, allow_zero=False):
    """A deadline in seconds: a finite number in (0, MAX_TIMEOUT_S] ([0, ...] with allow_zero)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: '{text}'") from None
    low = ">= 0" if allow_zero else "> 0"
    above_low = value >= 0 if allow_zero else value > 0
    if not (math.isfinite(value) and above_low and value <= MAX_TIMEOUT_S):
        raise argparse.ArgumentTypeError(f"must be {low} and at most {MAX_TIMEOUT_S}: '{text}'")
    return value


def int_in_range(low, high, what=""):
    """An argparse type: plain decimal digits with an optional sign (leading zeros allowed), in
    low..high; `what` names the limit's origin (e.g. the proto field's type)."""
    def parse(text):
        if not _DECIMAL.fullmatch(text):
            raise argparse.ArgumentTypeError(f"not a decimal integer: '{text}'")
        value = int(text, 10)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"must be in {low}..{high}{f' ({what})' if what else ''}: '{text}'")
        return value
    return parse


non_negative_int32 = int_in_range(0, INT32_MAX, "int32")
non_negative_uint64 = int_in_range(0, UINT64_MAX, "uint64")


def utf8_text(text):
    """Text sent in a proto string field: it must be valid UTF-8 (a byte such as 0xff in an
    argument reaches Python as a lone surrogate)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise argparse.ArgumentTypeError(
            f"not valid UTF-8: {ascii(text.encode('utf-8', 'surrogateescape'))[1:]}") from None
    return text


def address_arg(text):
    """HOST:PORT: non-empty, valid UTF-8."""
    text = utf8_text(text)
    if not text:
        raise argparse.ArgumentTypeError("must not be empty")
    return text


def add_connection_args(parser, suppress_defaults=False):
    """--address and --timeout. With suppress_defaults (for subcommands) an absent option leaves
    the value given before the subcommand alone."""
    addr_default = argparse.SUPPRESS if suppress_defaults else default_address()
    timeout_default = argparse.SUPPRESS if suppress_defaults else 10.0
    parser.add_argument(
        "--address", metavar="HOST:PORT", type=address_arg, default=addr_default,
        help=f"the mission service (default: ${ADDRESS_ENV} or {DEFAULT_ADDRESS})")
    parser.add_argument(
        "--timeout", metavar="SECONDS", type=timeout_seconds, default=timeout_default,
        help=f"deadline of each call, > 0 and at most {MAX_TIMEOUT_S} (default: 10)")


def run_command(prog, func, args):
    """Runs func(client, args) and turns errors into the scripts' exit codes."""
    try:
        with MissionClient(args.address, timeout_s=args.timeout) as client:
            return func(client, args)
    except HelmError as e:
        message = e.message
        if e.unavailable:
            message = f"{message} (is the mission service running at {args.address}?)"
        print(f"{prog}: error: {e.code_name}: {message}", file=sys.stderr)
        return e.exit_code
    except ValueError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader went away (e.g. `| head`); say nothing more.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except OSError:
            pass
        return EXIT_OK
    except KeyboardInterrupt:
        print(file=sys.stderr)
        return 130


# -- formatting -----------------------------------------------------------------------------------
def fmt_point(p):
    return f"({p.x:.1f}, {p.y:.1f})"


def fmt_steps(step, max_moves):
    return f"{step}/{max_moves}" if max_moves > 0 else f"{step}"


def decision_line(ev, max_moves):
    d = ev.decision
    line = (f"step {fmt_steps(ev.step, max_moves)}  pose {fmt_point(ev.pose)}  "
            f"target {fmt_point(d.target)}  explored {100 * ev.explored_ratio:.1f}%  "
            f"distance {ev.travel_distance_m:.1f} m  decision {d.decision_ms:.2f} ms")
    if d.reasoning:
        line += f"  {d.reasoning}"
    return line


def event_line(ev):
    kind = ev.kind
    if kind == MissionEvent.KIND_STARTED:
        head = "started"
    elif kind == MissionEvent.KIND_PREFERENCE_CHANGED:
        head = "preference changed"
    elif kind == MissionEvent.KIND_FINISHED:
        head = f"finished: {state_name(ev.state)}"
    else:
        head = f"state: {state_name(ev.state)}"
    line = f"[step {ev.step}] {head}"
    if ev.message:
        line += f" - {ev.message}"
    pref = ev.preference
    if pref.understood and (kind == MissionEvent.KIND_PREFERENCE_CHANGED or pref.source):
        line += f" (understood: {pref.understood}"
        if pref.source:
            line += f"; by {pref.source}"
            if pref.fallback:
                line += f", fallback: {pref.fallback_reason}"
        line += ")"
    return line


def progress_bar(explored, step, max_moves, distance, width):
    figures = (f" {100 * explored:5.1f}% explored  step {fmt_steps(step, max_moves)}  "
               f"{distance:.1f} m")
    bar_width = max(10, min(40, width - len(figures) - 3))
    filled = int(round(bar_width * max(0.0, min(1.0, explored))))
    line = "[" + "#" * filled + "-" * (bar_width - filled) + "]" + figures
    return line[: max(1, width - 1)]


def status_summary(s):
    state = state_name(s.state)
    rows = [
        ("mission", s.mission_id),
        ("state", state + (f" - {s.message}" if s.message else "")),
        ("world", s.world or "-"),
        ("planner", s.planner or "-"),
        ("preference", s.preference if s.preference else "(none)"),
        ("step", fmt_steps(s.step, s.max_moves)),
        ("pose", f"{fmt_point(s.pose)} m"),
        ("travel distance", f"{s.travel_distance_m:.2f} m"),
    ]
    if s.mission_time_s > 0:
        rows.append(("mission time", f"{s.mission_time_s:.1f} s"))
    rows.append(("explored", f"{100 * s.explored_ratio:.2f} % "
                             f"({s.remaining_free_cells} free cells unseen)"))
    if s.step > 0:
        d = s.last_decision
        text = f"target {fmt_point(d.target)}, {d.decision_ms:.2f} ms"
        if d.reasoning:
            text += f": {d.reasoning}"
        rows.append(("last decision", text))
    return "\n".join(f"{k:<16} {v}" for k, v in rows)


def to_json(message):
    return json_format.MessageToJson(message, preserving_proto_field_name=True,
                                     including_default_value_fields=True, indent=2)


# -- commands -------------------------------------------------------------------------------------
def cmd_start(client, args):
    map_path = None
    if args.map is not None:
        # A local file is passed as an absolute path (the service may run elsewhere in the tree);
        # anything else is passed as given, for the service to resolve.
        p = Path(args.map).expanduser()
        map_path = str(p.resolve()) if p.exists() else args.map
    mission_id = client.start(map_path=map_path, generator_seed=args.generate,
                              planner=args.planner, preference=args.preference,
                              max_moves=args.max_moves, seed=args.seed, motion=args.motion,
                              mapping_backend=args.backend,
                              step_interval_ms=args.step_interval_ms)
    print(mission_id)
    return EXIT_OK


def final_status(client, mission_id, finished):
    """The mission's status once its stream has ended: GetMission's answer, or, when the stream
    delivered the final event and the call fails (the mission service shutting down stops its
    missions, sends their final events and goes away), that event's figures."""
    try:
        return client.get(mission_id)
    except HelmError:
        if finished is None:
            raise
        return finished


def cmd_watch(client, args):
    status = client.get(args.mission_id)  # NOT_FOUND before any output; gives max_moves
    max_moves = status.max_moves
    tty = sys.stdout.isatty() and not args.plain
    out = sys.stdout
    bar_shown = False

    def clear_bar():
        nonlocal bar_shown
        if bar_shown:
            out.write("\r\x1b[K")
            bar_shown = False

    def show_bar(explored, step, distance):
        nonlocal bar_shown
        width = shutil.get_terminal_size((80, 24)).columns
        out.write("\r" + progress_bar(explored, step, max_moves, distance, width) + "\x1b[K")
        out.flush()
        bar_shown = True

    def emit(line):
        clear_bar()
        out.write(line + "\n")
        out.flush()

    stream = client.watch(args.mission_id, timeout_s=args.stream_timeout or None)
    finished = None  # the stream's KIND_FINISHED event
    try:
        for ev in stream:
            if ev.kind == MissionEvent.KIND_STEP:
                if args.every <= 1 or ev.step % args.every == 0:
                    emit(decision_line(ev, max_moves))
            else:
                emit(event_line(ev))
            if ev.kind == MissionEvent.KIND_FINISHED:
                finished = ev
                break  # the last event: the stream has nothing more to say
            if tty:
                show_bar(ev.explored_ratio, ev.step, ev.travel_distance_m)
    finally:
        clear_bar()
        stream.cancel()
    final = final_status(client, args.mission_id, finished)
    state = state_name(final.state)
    line = (f"final state: {state} after {final.step} steps, {final.travel_distance_m:.2f} m, "
            f"{100 * final.explored_ratio:.2f} % explored")
    if final.message:
        line += f" ({final.message})"
    print(line, flush=True)
    if final.state == MissionState.MISSION_STATE_SUCCEEDED:
        return EXIT_OK
    if not is_terminal(final.state):
        print(f"{PROG}: the event stream ended while the mission is {state}", file=sys.stderr)
    return EXIT_MISSION_NOT_SUCCEEDED


def cmd_status(client, args):
    status = client.get(args.mission_id)
    print(to_json(status) if args.json else status_summary(status))
    return EXIT_OK


def _control(verb):
    def run(client, args):
        status = getattr(client, verb)(args.mission_id)
        done = {"pause": "pause requested", "resume": "resumed", "stop": "stop requested"}[verb]
        print(f"{status.mission_id}: {done} at step {status.step} "
              f"(was {state_name(status.state)})")
        return EXIT_OK
    return run


def cmd_report(client, args):
    report = client.report(args.mission_id)
    if not report.png:
        why = f" ({report.status.message})" if report.status.message else ""
        print(f"{PROG}: error: the report of '{args.mission_id}' has no picture{why}",
              file=sys.stderr)
        return EXIT_RPC_ERROR
    out = Path(args.out)
    try:
        if out.parent and not out.parent.exists():
            out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(report.png)
    except OSError as e:
        print(f"{PROG}: error: cannot write {out}: {e.strerror or e}", file=sys.stderr)
        return EXIT_MISSION_NOT_SUCCEEDED
    s = report.status
    if report.coverage_done_distance_m > 0:
        coverage = f"{report.coverage_done_distance_m:.2f} m (step {report.coverage_done_step})"
    else:
        coverage = "not reached"
    print(out)
    rows = [
        ("mission", f"{s.mission_id} ({state_name(s.state)})"),
        ("picture", f"{len(report.png)} bytes, {len(report.trajectory)} trajectory points"),
        ("travel distance", f"{s.travel_distance_m:.2f} m"),
        ("steps", f"{s.step}"),
        ("coverage done", coverage),
        ("decision ms", f"p50 {report.decision_ms_p50:.3f}  p99 {report.decision_ms_p99:.3f}"),
    ]
    if report.llm_steps:
        backend = report.llm_steps[0].exchange.backend
        rows.append(("language model", f"{len(report.llm_steps)} questions ({backend}), "
                                        f"{report.llm_calls} calls, {report.llm_fallbacks} fallbacks"))
    print("\n".join(f"{k:<16} {v}" for k, v in rows))
    return EXIT_OK


def cmd_list(client, args):
    missions = client.list()
    if args.json:
        print("[" + ",\n".join(to_json(m) for m in missions) + "]")
        return EXIT_OK
    if not missions:
        print("(no missions)")
        return EXIT_OK
    header = f"{'ID':<10} {'STATE':<10} {'STEP':>11} {'EXPLORED':>9} {'DISTANCE':>11}  PLANNER     WORLD"
    print(header)
    for m in missions:
        print(f"{m.mission_id:<10} {state_name(m.state):<10} {fmt_steps(m.step, m.max_moves):>11} "
              f"{100 * m.explored_ratio:>8.1f}% {m.travel_distance_m:>9.1f} m  "
              f"{m.planner:<11} {m.world}")
    return EXIT_OK


# -- parser ---------------------------------------------------------------------------------------
def build_parser():
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog=PROG, formatter_class=formatter,
        description="Start, watch and control HELM-Explore missions (helm.v1.MissionService).",
        epilog=EXIT_CODES_HELP)
    add_connection_args(parser)
    common = argparse.ArgumentParser(add_help=False)
    add_connection_args(common, suppress_defaults=True)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add(name, func, help_text, mission_arg=True):
        p = sub.add_parser(name, parents=[common], help=help_text,
                           description=textwrap.fill(help_text, 78),
                           formatter_class=formatter, epilog=EXIT_CODES_HELP)
        if mission_arg:
            p.add_argument("mission_id", metavar="MISSION_ID", type=utf8_text)
        p.set_defaults(func=func)
        return p

    p = add("start", cmd_start, "start a mission; prints its id (nothing else)", mission_arg=False)
    world = p.add_mutually_exclusive_group(required=True)
    world.add_argument("--map", metavar="PATH", type=utf8_text,
                       help="a DARE-format map (500x500 grayscale PNG); a file that exists here "
                            "is sent as an absolute path, anything else as given, for the "
                            "service to read relative to its maps_dir")
    world.add_argument("--generate", metavar="SEED", type=non_negative_uint64,
                       help="a procedural dungeon with this seed")
    p.add_argument("--planner", default="tare_local", type=utf8_text,
                   help="nearest, greedy, tare_local, optimal, compiled (the preference, "
                        "compiled into regions, steers greedy), or llm (a language model picks "
                        "the next node; the gateway's offline reasoner by default) "
                        "(default: tare_local)")
    p.add_argument("--preference", default="", type=utf8_text,
                   help="the person's words; only compiled and llm read them (default: none)")
    p.add_argument("--max-moves", type=non_negative_int32, default=0,
                   help="decision cap; 0 = the service's default (512)")
    p.add_argument("--seed", type=non_negative_uint64, default=0,
                   help="planner seed; 0 = the service's default (1)")
    p.add_argument("--motion", choices=MOTION_NAMES, default="jump",
                   help="jump: one graph edge per decision (default); continuous: drive the path")
    p.add_argument("--backend", default="grid", type=utf8_text,
                   help="mapping backend: grid (default) or octomap")
    p.add_argument("--step-interval-ms", type=non_negative_int32, default=0,
                   help="minimum milliseconds per decision, to watch at a human pace (default 0)")

    p = add("watch", cmd_watch,
            "follow a mission to its end: a progress bar (on a terminal) and one line per "
            "decision; exit 0 if it succeeded, 1 if it failed or was stopped")
    p.add_argument("--plain", action="store_true", help="no progress bar even on a terminal")
    p.add_argument("--every", metavar="N", type=non_negative_int32, default=1,
                   help="print every Nth decision (default: 1 = all)")
    p.add_argument("--stream-timeout", metavar="SECONDS", default=86400.0,
                   type=lambda text: timeout_seconds(text, allow_zero=True),
                   help=f"deadline of the whole event stream, at most {MAX_TIMEOUT_S}; 0 = "
                        "none (default: 86400 = one day)")

    p = add("status", cmd_status, "show a mission's status")
    p.add_argument("--json", action="store_true", help="print the MissionStatus as JSON")

    add("pause", _control("pause"), "pause a running mission after its current step")
    add("resume", _control("resume"), "resume a paused or degraded mission")
    add("stop", _control("stop"), "stop a mission for good")

    p = add("report", cmd_report,
            "save the mission's trajectory picture and print its figures")
    p.add_argument("--out", metavar="FILE.png", required=True, help="where to write the PNG")

    p = add("list", cmd_list, "list the missions", mission_arg=False)
    p.add_argument("--json", action="store_true", help="print a JSON array of MissionStatus")
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_command(PROG, args.func, args)


if __name__ == "__main__":
    sys.exit(main())
