"""``python -m sitl soar``: a scenario flown offline with its per-cycle table, its turns' energy map, or the least sustained wind.

``soar fly SCENARIO`` flies it in one process (``sitl.run.offline``: the bridge's plant,
the companion's controller and envelope, no MAVLink) and prints one row per cycle.
``soar least-wind SCENARIO`` bisects the wind strength (logistic W0 or logarithmic V_ref)
for the least at which the scenario sustains its whole duration (no ditch, z >= 1 m,
n <= 5, energy slope >= -0.005 m/s over the scenario's energy_slope_window_s, 200 s by
default: ``sitl.run.offline.SUSTAINED``), and compares it with the optimal-control
baseline's least wind for that profile (docs/optimal.md, travel pattern, CL fixed). Each
flight of the bisection is a campaign task (``sitl.campaign.task.run_task``, offline), the
function every campaign row comes from. ``soar turns SCENARIO --seeds N`` flies it offline
with turbulence seeds 1..N (one flight in smooth air) and pools the loop's full turns by
their bottom height (``sitl.soar.turns``): how much energy a turn gains or loses against
how low it went, and the energy slope of each window of the scenario's energy_slope_window_s
(200 s) flown, every half window: its spread over long flights; for the flights never
ditched, the slope over their last window and over 1.5, 2 and 2.5 times it; then how the
turns regulate their energy level from one turn to the next, the spread of those slopes
that would be left if the loop restored its level every turn, and each turn's energy
budget: the work of the mean shear, of the gusts, and the rest (``sitl.soar.budget``).
``soar wind-fit SCENARIO`` flies it at each turbulence level, on each plant, with perfect and
realistic sensors, feeds the companion's wind-profile estimator (``companion.wind_profile``)
from the WIND message and from the wind triangle, and compares its fits with the true
profile (``sitl.soar.windfit``; docs/results/wind-fit.md). Exit 2 on a bad scenario.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os

#: The optimal baseline's least winds (``python -m sitl optimal --min-wind PROFILE --pattern travel``).
OPTIMAL_LEAST_WIND = {"logistic": ("W0", 2.78), "log": ("V_ref", 7.56)}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    fly = sub.add_parser("fly", help="fly a scenario offline and print its cycles")
    fly.add_argument("scenario", help="a scenario YAML file or a shipped name")
    fly.add_argument("--duration", type=float, default=None, help="override duration_s")
    turns = sub.add_parser("turns", help="fly a one-way loop offline and map each turn's energy change by its bottom")
    turns.add_argument("scenario", help="a scenario YAML file or a shipped name (a law that turns one way: loiter)")
    turns.add_argument("--seeds", type=int, default=1,
                       help="fly turbulence seeds 1..N (the scenario needs a turbulence section for N > 1)")
    turns.add_argument("--duration", type=float, default=None, help="override duration_s")
    turns.add_argument("--figure", default=None, help="also draw the map and the first flight's turns to this PNG")
    turns.add_argument("--workers", type=int, default=None,
                       help="fly the seeds in this many processes (default: one per core, at most one per seed)")
    wind = sub.add_parser("wind-fit", help="fly a scenario offline at each turbulence level and compare the "
                                           "companion's wind fit with the true profile")
    wind.add_argument("scenario", help="a scenario YAML file or a shipped name (its own wind, turbulence and sensors)")
    wind.add_argument("--levels", default="none,W20-2,W20-3.7,light,moderate",
                      help="turbulence levels, comma-separated: none, W20-2, W20-3.7, light, moderate")
    wind.add_argument("--plants", default="jsbsim,point-mass", help="plants, comma-separated")
    wind.add_argument("--sensors", default="perfect,realistic",
                      help="sensor sets, comma-separated: perfect, realistic (the bridge's preset)")
    wind.add_argument("--seeds", type=int, default=1, help="turbulence and sensor seeds 1..N per cell")
    wind.add_argument("--duration", type=float, default=None, help="override duration_s")
    wind.add_argument("--preset", default=None, help="the companion preset flown (default: the scenario's)")
    wind.add_argument("--window", type=float, default=180.0, help="the estimator's forgetting window, s")
    wind.add_argument("--refit", type=float, default=10.0, help="refit every this many s (the spread over the flight)")
    wind.add_argument("--figure", default=None, help="draw fitted against true profiles to this PNG")
    wind.add_argument("--json", default=None, help="write the rows and every flight's record to this JSON file")
    wind.add_argument("--workers", type=int, default=None, help="processes (default: one per core)")
    least = sub.add_parser("least-wind", help="bisect the least wind at which a scenario sustains")
    least.add_argument("scenario", help="a scenario YAML file or a shipped name (its wind strength is varied)")
    least.add_argument("--low", type=float, default=None, help="lowest strength tried (default: the optimal least wind)")
    least.add_argument("--high", type=float, default=None, help="highest (default: the scenario's own)")
    least.add_argument("--tolerance", type=float, default=0.1, help="stop when the bracket is this narrow, m/s")
    least.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scenario key (dotted, the value as YAML), e.g. initial.z=10 or "
                            "plant=point-mass; repeatable")


def with_overrides(data: dict, settings: list[str]) -> dict:
    """A scenario's data with ``KEY=VALUE`` overrides (dotted keys, YAML values); exit 2 on a bad one."""
    import copy

    import yaml

    from companion.schema import ConfigError
    from sitl.campaign.spec import set_path

    out = copy.deepcopy(data)
    for setting in settings:
        key, sep, text = setting.partition("=")
        if not sep or not key:
            raise ConfigError("--set", f"{setting!r} is not KEY=VALUE")
        set_path(out, key.strip(), yaml.safe_load(text))
    return out


def with_strength(scenario, value: float) -> dict:
    """The override that sets the profile's strength (W0 or V_ref), its other parameters kept."""
    key = OPTIMAL_LEAST_WIND[scenario.wind_name][0]
    return {"wind_params": dict(scenario.wind_params, **{key: value})}


def probe(scenario, base: dict, value: float, index: int) -> dict:
    """One flight of the bisection, through the campaigns' task function (offline); its row."""
    from sitl.campaign.task import run_task, single_task

    key = OPTIMAL_LEAST_WIND[scenario.wind_name][0]
    task = single_task(base, scenario.source, f"{scenario.name}@{key}={value:g}", with_strength(scenario, value),
                       index=index, inputs={key: value})
    row = run_task(task)[0]
    if row["error"]:
        raise RuntimeError(f"the flight at {key} = {value:g} failed: {row['error']}")
    return row


def run(args: argparse.Namespace) -> int:
    from companion.schema import ConfigError
    from sitl.run.report import cycle_table_text
    from sitl.run.scenario import load_scenario, parse_scenario, scenario_file_data
    from sitl.run.offline import flight_report, fly_scenario, sustained

    scenario = load_scenario(args.scenario)
    if args.action == "wind-fit":
        from sitl.soar.windfit import run as run_wind_fit

        return run_wind_fit(args, scenario)
    if args.action == "turns":
        return run_turns(args, scenario)
    if args.action == "fly":
        if args.duration is not None:
            scenario = scenario.with_duration(args.duration)
        flight = fly_scenario(scenario)
        print(cycle_table_text([c.as_dict() for c in flight.cycles]))
        ok = sustained(flight_report(scenario, flight)["metrics"])
        print(f"{'SUSTAINED' if ok else 'NOT SUSTAINED'} {scenario.name}: aloft {flight.aloft_s:.1f} s of "
              f"{args.duration or scenario.duration_s:g}, {len(flight.cycles)} cycles")
        return 0 if ok else 1
    base = scenario_file_data(args.scenario)
    if args.set:
        base = with_overrides(base, args.set)
        scenario = parse_scenario(base, name=scenario.name, source=scenario.source)
    if scenario.wind_name not in OPTIMAL_LEAST_WIND:
        raise ConfigError("wind", f"least-wind needs a logistic or log profile, not {scenario.wind_name!r}")
    key, optimal = OPTIMAL_LEAST_WIND[scenario.wind_name]
    low = optimal if args.low is None else args.low
    high = scenario.wind_params[key] if args.high is None else args.high
    probes = 0
    if not probe(scenario, base, high, probes)["sustained"]:
        print(f"not sustained at the upper end {key} = {high:g}: no least wind in [{low:g}, {high:g}]")
        return 1
    while high - low > args.tolerance:
        mid = 0.5 * (low + high)
        probes += 1
        ok = probe(scenario, base, mid, probes)["sustained"]
        print(f"{key} = {mid:.3f}: {'sustained' if ok else 'not sustained'}", flush=True)
        low, high = (low, mid) if ok else (mid, high)
    print(f"least sustained {key} for {scenario.name} on {scenario.plant}: {high:.2f} m/s "
          f"(bracket {low:.2f}..{high:.2f}); optimal baseline {optimal:g} m/s; ratio {high / optimal:.2f}")
    return 0


def turns_of_flight(job: tuple) -> tuple[float, list, list[float], dict[float, float | None] | None]:
    """One flight of ``soar turns`` (a (scenario, window_s) pair, flown offline): its time aloft,
    its turns with their wind budget, its energy slope over each window flown, every half
    window, and, when it was never ditched, over its last window times 1, 1.5, 2 and 2.5
    (``sitl.soar.turns.end_slopes``). Module-level, so that a process pool can run it."""
    from companion.objective import total_energy
    from sitl.soar.budget import mean_wind_along, wind_work
    from sitl.run.offline import fly_scenario
    from sitl.soar.turns import end_slopes, turns, window_slopes

    scenario, window = job
    flight = fly_scenario(scenario)
    t, column = flight.column("t"), flight.column
    work = wind_work(column("v_north"), column("v_east"), column("wind_north"), column("wind_east"),
                     *mean_wind_along(flight.mean_wind, t, column("z")))
    flight_turns = turns(t, column("z"), column("V"), column("psi"), work=work)
    energy = total_energy(column("V"), column("z"))
    slopes = window_slopes(t, energy, window, window / 2.0, t_end=flight.aloft_s, start_s=window / 2.0)
    ends = end_slopes(t, energy, window, window / 2.0) if flight.ditch_time is None else None
    return flight.aloft_s, flight_turns, slopes, ends


def floor_text(innovation_sd: float, period_s: float, window: float, least: float | None) -> str:
    """The slope floor an innovation leaves (``sitl.soar.turns.slope_floor``), and the share of
    windows it leaves at or above the criterion ``least`` when there is one."""
    from sitl.soar.turns import share_at_or_above, slope_floor

    floor = slope_floor(innovation_sd, period_s, window)
    text = f"{floor:.4f} m/s"
    if least is not None:
        text += (f": {100 * share_at_or_above(least, floor):.0f} % of windows at or above {least:g} "
                 "for a loop neutral on average")
    return text


def run_turns(args: argparse.Namespace, scenario) -> int:
    """``soar turns``: the pooled energy map of the flights' turns, each flight's line, the
    spread of the energy slope over the flights' windows, the turns' energy regulation and
    their energy budget. The seeds fly in ``--workers`` processes; the lines come in seed order."""
    from concurrent.futures import ProcessPoolExecutor

    import numpy as np

    from companion.schema import ConfigError
    from sitl.campaign.spec import build_scenario
    from sitl.run.scenario import scenario_file_data
    from sitl.soar.turns import alternation, energy_map, energy_regulation, map_text, turns_figure

    if args.seeds < 1:
        raise ConfigError("--seeds", f"must be at least 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise ConfigError("--workers", f"must be at least 1, got {args.workers}")
    if args.seeds > 1 and not scenario.world.get("turbulence"):
        raise ConfigError("turbulence", "--seeds > 1 varies the turbulence seed; this scenario has no turbulence")
    base = scenario_file_data(args.scenario)
    if args.duration is not None:
        scenario = scenario.with_duration(args.duration)
        base["duration_s"] = scenario.duration_s
    slopes, flights, ends = [], [], []
    window = float(scenario.criteria.get("energy_slope_window_s", 200.0))
    least = scenario.criteria.get("min_energy_slope_mps")
    flown = [(scenario if args.seeds == 1 else build_scenario(
        base, {"turbulence.seed": seed}, {}, f"{scenario.name}@seed={seed}", scenario.source)[0], window)
        for seed in range(1, args.seeds + 1)]
    workers = min(args.seeds, args.workers or os.cpu_count() or 1)
    with contextlib.ExitStack() as stack:
        results = map(turns_of_flight, flown) if workers == 1 else \
            stack.enter_context(ProcessPoolExecutor(workers)).map(turns_of_flight, flown)
        for seed, (aloft_s, flight_turns, flight_slopes, flight_ends) in enumerate(results, start=1):
            flights.append(flight_turns)
            slopes += flight_slopes
            if flight_ends is not None:
                ends.append(flight_ends)
            print(f"seed {seed}: aloft {aloft_s:.1f} s, {len(flight_turns)} turns, "
                  f"turn-to-turn correlation of de {alternation(flight_turns):+.2f}", flush=True)
    pooled = [tr for flight_turns in flights for tr in flight_turns]
    if not pooled:
        print(f"no full turns in {scenario.name}: its law does not loop one way (an S-cycle?)")
        return 1
    print(map_text(energy_map(pooled)))
    if args.figure:
        print(f"figure: {turns_figure(pooled, flights[0], args.figure, f'{scenario.name}, {args.seeds} flight(s)')}")
    if slopes:
        line = (f"energy slope over {len(slopes)} windows of {window:g} s flown (every {window / 2:g} s from "
                f"{window / 2:g} s): mean {np.mean(slopes):+.4f} m/s, sd {np.std(slopes):.4f}")
        if least is not None:
            line += f", {100 * np.mean(np.array(slopes) >= least):.0f} % at or above the criterion {least:g}"
        print(line)
    if ends and least is not None:
        print(f"flights never ditched in {scenario.duration_s:g} s: {len(ends)} of {args.seeds}; their energy slope "
              "over their last " + ", ".join(f"{w:g} s: {sum(e[w] >= least for e in ends)} at or above {least:g} "
                                            f"(sd {np.std([e[w] for e in ends]):.4f})" for w in ends[0]))
    regulation = energy_regulation(flights)
    if regulation is not None:
        print(f"turn-to-turn energy, a turn's mean m ({regulation.changes} changes, turns of "
              f"{regulation.period_s:.1f} s): m_next - m = {regulation.restoring:+.2f} (m - mean) + innovation of sd "
              f"{regulation.innovation_sd:.2f} m (-1: restored every turn)")
        print("a loop that restored its energy every turn would still see window slopes of sd "
              + floor_text(regulation.innovation_sd, regulation.period_s, window, least))
        if math.isfinite(regulation.gust_share):
            print(f"with the gusts' work in the fit: a turn's change of gust work has sd {regulation.gust_sd:.2f} m, "
                  f"{regulation.gust_share:.2f} of it still shows in the next level, and the loop's own innovation "
                  f"(harvest and drag) has sd {regulation.harvest_innovation_sd:.2f} m; a loop that also made up "
                  "for every gust within its turn would see window slopes of sd "
                  + floor_text(regulation.harvest_innovation_sd, regulation.period_s, window, least))
    budget = [(tr.shear_work, tr.gust_work, tr.rest_work) for tr in pooled]
    shear, gust, rest = np.array(budget).T
    print(f"energy budget per turn (m; mean, sd): mean shear's work {shear.mean():+.2f}, {shear.std():.2f}; "
          f"gusts' work {gust.mean():+.2f}, {gust.std():.2f}; the rest (drag, vertical air) {rest.mean():+.2f}, "
          f"{rest.std():.2f}")
    return 0
