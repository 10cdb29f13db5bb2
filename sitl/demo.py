"""``python -m sitl demo --out DIR`` (what ``make demo`` runs): fly the ``cycle`` scenario (the product's soaring controller on the default flight).

Runs it headless like ``sitl run cycle``, then says where the tlog, the report and the
figures are. Exit 0 when the flight ran and was judged (whatever the verdict), 1 when the
run itself broke, so a fresh machine shows whether the whole chain works.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

SCENARIO = "cycle"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    parser.add_argument("--duration", type=float, default=None,
                        help="override the scenario's duration (simulated seconds)")


def run(args: argparse.Namespace) -> int:
    from sitl.run.cli import fly_and_report
    from sitl.run.report import verdict_line
    from sitl.run.scenario import load_scenario

    scenario = load_scenario(SCENARIO)
    if args.duration is not None:
        scenario = scenario.with_duration(args.duration)
    print(f"demo: scenario {scenario.name!r} ({scenario.description})", flush=True)
    report = fly_and_report(scenario, Path(args.out))
    print(verdict_line(report))
    files = report["files"]
    print(f"tlog:    {files['tlog'] or '(none)'}")
    print(f"report:  {files['report']}")
    for path in files["figures"]:
        print(f"figure:  {path}")
    print(f"logs:    {Path(args.out) / 'bridge.log'}, {Path(args.out) / 'companion.log'}")
    if report["error"]:
        print(f"demo: the run broke: {report['error']}", file=sys.stderr)
        return 1
    return 0
