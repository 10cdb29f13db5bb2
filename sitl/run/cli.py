"""``python -m sitl run SCENARIO --out DIR``: fly a scenario headless and judge it.

Writes ``flight.tlog``, ``report.json``, the figures and both processes' logs into DIR,
prints one verdict line, and exits 0 (pass), 1 (fail or a run that broke), 2 (bad scenario).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", nargs="?", help="a scenario YAML file or a shipped name (see --list)")
    parser.add_argument("--out", help="output folder (default: out/run/<scenario name>)")
    parser.add_argument("--duration", type=float, default=None,
                        help="override the scenario's duration_s (simulated seconds)")
    parser.add_argument("--via-mavproxy", action="store_true",
                        help="route companion <-> bridge through MAVProxy, as in the field")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--list", action="store_true", help="list the shipped scenarios and exit")


def _listed(name: str) -> str:
    """A shipped scenario's line in ``--list``: name, expected verdict, description."""
    from sitl.run.scenario import load_scenario

    s = load_scenario(name)
    return f"{name:34s} {s.expect or '-':5s} {s.description}"


def run(args: argparse.Namespace) -> int:
    from sitl.run.scenario import SHIPPED, load_scenario

    done = SHIPPED.list_or_require(args.scenario, args.list, _listed)
    if done is not None:
        return done
    scenario = load_scenario(args.scenario)  # a ConfigError here exits 2 (sitl.__main__)
    if args.duration is not None:
        scenario = scenario.with_duration(args.duration)
    out = Path(args.out) if args.out else Path("out") / "run" / scenario.name
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        from companion.schema import ConfigError

        raise ConfigError("--out", f"cannot create {out}: {err.strerror}") from None
    report = fly_and_report(scenario, out, via_mavproxy=args.via_mavproxy, figures=not args.no_figures)
    from sitl.run.report import verdict_line

    print(verdict_line(report), flush=True)
    return 0 if report["verdict"] == "pass" else 1


NORMAL_ENDS = ("duration", "ditched")  # the bridge's summary ``end=``: the flight ran its course


def fly_and_report(scenario, out: Path, via_mavproxy: bool = False, figures: bool = True,
                   show_progress: bool | None = None, wall_limit_s: float | None = None,
                   companion: list[str] | None = None) -> dict:
    """Fly, then write report.json (and the figures); return the report.

    ``wall_limit_s``: a run that takes longer is stopped and reported as broken (campaigns).
    """
    import json
    import signal

    from sitl.run.orchestrate import SUMMARY_NAME, TLOG_NAME, fly
    from sitl.run.report import (build_report, first_of, guided_timeouts_at, parse_summary, read_companion_summary,
                                 restart_metrics)
    from sitl.run.tlog_reader import TlogError, read_tlog

    if show_progress is None:
        show_progress = sys.stderr.isatty()
    progress = _Progress() if show_progress else None

    def terminate(signum, frame):  # SIGTERM to us: stop the children like Ctrl-C does
        raise KeyboardInterrupt

    import threading

    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, terminate) if in_main else None
    try:
        outcome = fly(scenario, out, via_mavproxy=via_mavproxy, progress=progress, wall_limit_s=wall_limit_s,
                      companion=companion)
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)
        if progress is not None:
            progress.done()
    error = outcome.error
    tlog = out / TLOG_NAME
    log = None
    try:
        log = read_tlog(tlog)
    except TlogError as err:
        error = error or f"the flight left no usable tlog: {err}"
    bridge = parse_summary(outcome.outputs.get("bridge", ""), "bridge summary")
    companion = read_companion_summary(out / SUMMARY_NAME)
    relay = parse_summary(outcome.outputs.get("relay", ""), "relay summary")
    arduplane = scenario.vehicle.get("kind") == "arduplane"
    if arduplane:
        if error is None and companion is None:
            error = f"the companion wrote no summary ({SUMMARY_NAME})"
    elif error is None and bridge is None:
        error = "the bridge printed no 'bridge summary:' line"
    elif error is None and bridge.get("end") not in NORMAL_ENDS:
        error = f"the bridge ended the flight early (end={bridge.get('end')})"
    config = scenario.as_dict()
    report = build_report(config, log, bridge, companion, outcome.wall_s, error)
    report["disturbances"] = disturbances(scenario, out)
    report["link"]["phases"] = outcome.phases
    report["link"]["relay"] = relay
    report["link"]["guided_timeouts"] = first_of(bridge, "guided_timeouts")
    report["link"]["guided_timeouts_at_s"] = guided_timeouts_at(outcome.outputs.get("bridge", ""))
    report["link"]["vehicle_reboots"] = first_of(bridge, "reboots")
    report["events"] = outcome.events
    if scenario.companion_restart is not None and log is not None:
        if any(e["event"] == "companion started" for e in outcome.events):
            report["companion_restart"] = dict(restart_metrics(log, scenario.companion_restart["kill_at_s"]),
                                               restarted=True)
        else:
            report["companion_restart"] = {"restarted": False, "note": "the flight ended (see metrics."
                                           "ditch_time) before the new companion was started"}
    report["commands"] = outcome.commands
    report["returncodes"] = outcome.returncodes
    report["files"] = {"tlog": str(tlog) if tlog.exists() else None, "figures": []}
    if arduplane:
        gcs = out / "gcs.tlog"
        report["files"]["gcs_tlog"] = str(gcs) if gcs.exists() else None
        report["link"]["bring_up"] = outcome.outputs.get("bring_up", "")
        if gcs.exists():  # the mode changes, from ArduPlane's HEARTBEATs on the ground-station link
            from sitl.run.arduplane_check import mode_changes, read_messages

            report["link"]["modes"] = mode_changes(read_messages(gcs, ("HEARTBEAT", "ATTITUDE")))
        truth_csv = out / "truth.csv"
        if truth_csv.exists() and companion and companion.get("control_from_s") is not None:
            report["truth"] = _truth_report(truth_csv, scenario, companion)
    if figures and log is not None:
        from sitl.run.figures import make_figures

        try:
            report["files"]["figures"] = [str(p) for p in make_figures(log, out, scenario.name)]
        except TlogError as err:
            report["files"]["figures_error"] = str(err)
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    report["files"]["report"] = str(out / "report.json")
    return report


def disturbances(scenario, out: Path) -> dict | None:
    """The air and sensors the bridge flew (its config file in ``out``): seeds, intensities,
    the spec's scales, the wind schedule, the gusts, the sensor errors; enough to replay it."""
    from companion.schema import ConfigError
    from sitl.bridge.config import load_config
    from sitl.bridge.plants import disturbance_record

    try:
        config = load_config(out / "bridge.yaml", scenario.plant, scenario.wind_name)
    except ConfigError as err:
        return {"error": str(err)}
    return disturbance_record(scenario.plant, scenario.wind_name, config)


class _Progress:
    """One self-overwriting status line on the terminal: simulated time and real-time factor."""

    def __init__(self, period_s: float = 0.2) -> None:
        self.period_s = period_s
        self._last = -1e9
        self._shown = False

    def __call__(self, flown_s: float, duration_s: float, wall_s: float) -> None:
        if wall_s - self._last < self.period_s:
            return
        self._last = wall_s
        rtf = flown_s / wall_s if wall_s > 0 else 0.0
        sys.stderr.write(f"\r  t = {flown_s:6.1f} / {duration_s:g} s   {rtf:5.1f}x real time   ")
        sys.stderr.flush()
        self._shown = True

    def done(self) -> None:
        if self._shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _truth_report(truth_csv: Path, scenario, companion: dict) -> dict:
    """The JSON pair's physics record over the companion's flight: flown CL against its target, sideslip."""
    from companion.config import validate_config
    from companion.controllers import load_preset
    from companion.schema import merge
    from sitl.run.arduplane_json import read_truth, truth_report

    cfg = validate_config(merge(load_preset(scenario.companion_preset) if scenario.companion_preset else {},
                                scenario.companion_config))
    t_from = companion["control_from_s"]
    t_to = (companion.get("first_sample_s") or t_from) + (companion.get("flown_s") or 0.0)
    try:
        return truth_report(read_truth(truth_csv), cfg["setpoint"]["pitch"], t_from, t_to)
    except (KeyError, ValueError, IndexError) as err:
        return {"error": f"truth.csv: {err}"}
