"""``python -m sitl plot FLIGHT.tlog --out DIR``: the paper-style figures from any tlog.

Only standard MAVLink messages are read, so a log recorded against ArduPlane works too.
"""

from __future__ import annotations

import argparse
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("tlog", help="a MAVLink telemetry log (.tlog)")
    parser.add_argument("--out", required=True, help="folder for the PNG figures")
    parser.add_argument("--title", default=None, help="figure title (default: the tlog's name)")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from sitl.run.figures import make_figures
    from sitl.run.tlog_reader import TlogError, read_tlog

    try:
        log = read_tlog(args.tlog)
        paths = make_figures(log, args.out, args.title if args.title is not None else Path(args.tlog).stem)
    except TlogError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0
