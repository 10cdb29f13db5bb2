"""``python -m sitl sweep``: random search of ESC parameters around a paper case's preset."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from sitl.paper import CASE_NUMBERS, CONTROLLERS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--case", type=int, choices=CASE_NUMBERS, required=True, help="paper case (1-5)")
    parser.add_argument("--controller", choices=CONTROLLERS, required=True, help="ESC1 or ESC2 preset to vary")
    parser.add_argument("--out", type=Path, required=True, help="output folder: sweep.csv and best.yaml")
    parser.add_argument("--runs", type=int, default=400, help="candidates, the preset itself first (default 400)")
    parser.add_argument("--duration", type=float, default=None, help="seconds each flies (default: long_run_s, 60)")
    parser.add_argument("--spread", type=float, default=2.0,
                        help="positive parameters scaled by a log-uniform factor in [1/spread, spread] (default 2)")
    parser.add_argument("--phase-shift", type=float, default=math.pi,
                        help="phases shifted uniformly within +-this, rad (default pi)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")


def run(args: argparse.Namespace) -> int:
    from sitl.paper.cases import load_case
    from sitl.paper.sweep import preset_yaml, sweep, table_csv

    if args.runs < 1 or not args.spread >= 1.0 or (args.duration is not None and not args.duration > 0):
        print("error: --runs must be >= 1, --spread >= 1 and --duration > 0", file=sys.stderr)
        return 2
    start = time.perf_counter()
    result = sweep(args.case, args.controller, args.runs, args.duration, args.spread, args.phase_shift, args.seed)
    wall = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "sweep.csv").write_text(table_csv(result))
    best = int(result.order[0])
    command = (f"python -m sitl sweep --case {args.case} --controller {args.controller} --runs {args.runs} "
               f"--spread {args.spread:g} --phase-shift {args.phase_shift:g} --seed {args.seed}")
    objective = load_case(args.case).controller_config(args.controller)["objective"]
    (args.out / "best.yaml").write_text(preset_yaml(result, best, args.case, objective, command))
    print(f"case{args.case}-{args.controller}: {args.runs} candidates in {wall:.1f} s; preset aloft "
          f"{result.aloft_s[0]:.1f} s; best (#{best}) aloft {result.aloft_s[best]:.1f} s, "
          f"drift {result.drift_rel[best]:+.1%} -> {args.out}")
    return 0
