"""The one task function of every flight campaign: one flight, offline or over MAVLink, as a row.

``run_task`` builds the task's scenario (``spec.build_scenario``), flies it and turns its
report into one table row: the task's inputs, then ``METRIC_COLUMNS``. Offline it is
``sitl.run.offline.fly_scenario`` judged by ``flight_report``; over MAVLink it is
``sitl.run.cli.fly_and_report``, a bridge and companion pair on free ports of its own, as
``sitl run`` flies. ``run_batch`` flies several offline point-mass tasks as one vectorised
batch (``sitl.run.batch``; what it cannot batch it flies one by one) and gives their rows,
the rows ``run_task`` gives to about 1e-9; ``batch_jobs`` groups a campaign's tasks for it. Whatever goes wrong inside (a bad combination of keys, a plant that
raises, the task's own ``timeout_s``) becomes the row's ``error``; the function returns a
row, it does not raise. It runs on Dask workers, which need only the installed package.
"""

from __future__ import annotations

import json
import os
import socket
import tempfile
import time
from pathlib import Path
from typing import Any

# Imported here, not in the task: a worker pays for them once, when the first task arrives,
# and a task's timeout counts its flight only.
import companion.config  # noqa: F401
import companion.controllers  # noqa: F401
import sitl.bridge.plants  # noqa: F401
import sitl.run.metrics  # noqa: F401
import sitl.plants.point_mass_vehicle  # noqa: F401
import sitl.run.orchestrate  # noqa: F401
import sitl.run.report  # noqa: F401
import sitl.run.scenario  # noqa: F401
import sitl.run.offline  # noqa: F401
from sitl.campaign.spec import FlightTask, build_scenario

#: Scenario keys a batch's flights may differ in (the batch's arrays); any other difference
#: makes another batch. A batch checks its flights again (``sitl.run.batch.batch_key``).
BATCH_VARYING = ("initial.", "wind_params.")

#: The report's columns of a row, with their type (float, int, bool, str), after the inputs.
METRIC_COLUMNS: dict[str, str] = {
    "verdict": "str",             # pass / fail against the scenario's criteria
    "sustained": "bool",          # sitl.run.offline.SUSTAINED; null when the task errored
    "aloft_s": "float",
    "ditch_time": "float",
    "flown_s": "float",
    "energy_slope_mps": "float",  # least-squares slope of e over the end of the flight
    "drift_rel": "float",
    "e0": "float",
    "e_end": "float",
    "z_min": "float",
    "z_max": "float",
    "V_min": "float",
    "V_max": "float",
    "n_max": "float",
    "neutral_s": "float",
    "cycles": "int",              # the per-cycle summary (report's cycles_summary)
    "period_mean": "float",
    "delta_e_mean": "float",
    "delta_e_min": "float",
    "delta_e_max": "float",
    "cycle_z_min": "float",
    "bank_max_deg": "float",
    "missed_frames": "int",
    "failed_criteria": "str",
    "error": "str",
    "CL_bias": "float",           # through ArduPlane (JSON pair): the physics' CL - the target, mean
    "CL_mean_abs": "float",
    "beta_mean_abs_deg": "float",
    "truth_z_min": "float",       # the physics' least height over the companion's flight (m)
    "modes": "str",               # ArduPlane's mode changes (gcs.tlog)
    "wall_s": "float",
    "worker": "str",
}


def run_task(task: FlightTask) -> list[dict[str, Any]]:
    """Fly one task; return its one row (a list, as every campaign task function does)."""
    start = time.perf_counter()
    row: dict[str, Any] = {"task": task.index, "key": task.key, **task.inputs}
    row.update({name: None for name in METRIC_COLUMNS if name not in row})
    try:
        scenario, flown = build_scenario(task.base, task.overrides, task.offsets, task.name, task.source)
        row.update(flown)
        remaining = task.timeout_s - (time.perf_counter() - start)
        report = _fly_offline(scenario, remaining) if task.mode == "offline" else \
            _fly_mavlink(scenario, remaining, task.flight_dir)
        row.update(report_row(report))
    except Exception as err:  # noqa: BLE001 - any failure of a flight is a failed row, not a failed campaign
        row.update(verdict="fail", sustained=None, error=f"{type(err).__name__}: {err}")
    row["wall_s"] = time.perf_counter() - start
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return [row]


def _fly_offline(scenario, wall_limit_s: float) -> dict[str, Any]:
    from sitl.run.offline import flight_report, fly_scenario

    return flight_report(scenario, fly_scenario(scenario, wall_limit_s=max(wall_limit_s, 0.0)))


def _fly_mavlink(scenario, wall_limit_s: float, flight_dir: str | None) -> dict[str, Any]:
    from sitl.run.cli import fly_and_report

    if flight_dir is not None:
        Path(flight_dir).mkdir(parents=True, exist_ok=True)
        return fly_and_report(scenario, Path(flight_dir), figures=False, show_progress=False,
                              wall_limit_s=max(wall_limit_s, 0.0))
    with tempfile.TemporaryDirectory(prefix="campaign-flight-") as tmp:
        return fly_and_report(scenario, Path(tmp), figures=False, show_progress=False,
                              wall_limit_s=max(wall_limit_s, 0.0))


def report_row(report: dict[str, Any]) -> dict[str, Any]:
    """The row's metric columns from a report (``report.json`` or ``flight_report``)."""
    from sitl.run.offline import sustained

    m = report.get("metrics") or {}
    c = report.get("cycles_summary") or {}
    z_range = m.get("z_range") or [None, None]
    V_range = m.get("V_range") or [None, None]
    failed = [v["criterion"] for v in report.get("criteria", []) if not v["pass"]]
    error = report.get("error")
    return {
        "verdict": report["verdict"],
        "sustained": None if error else (sustained(m) if m else False),
        "aloft_s": m.get("aloft_s"), "ditch_time": m.get("ditch_time"), "flown_s": m.get("flown_s"),
        "energy_slope_mps": m.get("energy_slope_mps"), "drift_rel": m.get("drift_rel"),
        "e0": m.get("e0"), "e_end": m.get("e_end"),
        "z_min": z_range[0], "z_max": z_range[1], "V_min": V_range[0], "V_max": V_range[1],
        "n_max": m.get("n_max"), "neutral_s": m.get("neutral_s"),
        "cycles": c.get("count"), "period_mean": c.get("period_mean"), "delta_e_mean": c.get("delta_e_mean"),
        "delta_e_min": c.get("delta_e_min"), "delta_e_max": c.get("delta_e_max"), "cycle_z_min": c.get("z_min"),
        "bank_max_deg": c.get("bank_max_deg"),
        "missed_frames": (report.get("link") or {}).get("missed_frames"),
        "failed_criteria": ",".join(failed) or None,
        "error": error,
        # through ArduPlane on the JSON pair: the physics' flown CL against the target, the sideslip,
        # the modes (gcs.tlog's HEARTBEATs)
        "CL_bias": ((report.get("truth") or {}).get("CL") or {}).get("bias"),
        "CL_mean_abs": ((report.get("truth") or {}).get("CL") or {}).get("mean_abs"),
        "beta_mean_abs_deg": (report.get("truth") or {}).get("beta_mean_abs_deg"),
        "truth_z_min": (report.get("truth") or {}).get("z_min_m"),
        "modes": " > ".join(m["mode"] for m in (report.get("link") or {}).get("modes") or []) or None,
    }


def run_batch(tasks: list[FlightTask]) -> list[dict[str, Any]]:
    """Fly offline point-mass tasks as one vectorised batch (``sitl.run.batch.fly_batch``); one
    row per task, in order, as ``run_task`` makes it. A task that cannot be batched, or whose
    scenario does not build, is flown (or fails) on its own; a batch that raises fails its rows."""
    from sitl.run.batch import batch_key, fly_batch
    from sitl.run.offline import flight_report

    start = time.perf_counter()
    rows: list[dict[str, Any] | None] = [None] * len(tasks)
    groups: dict[str, list[tuple[int, Any, dict[str, Any]]]] = {}
    for i, task in enumerate(tasks):
        if task.mode != "offline":
            rows[i] = run_task(task)[0]
            continue
        row: dict[str, Any] = {"task": task.index, "key": task.key, **task.inputs}
        row.update({name: None for name in METRIC_COLUMNS if name not in row})
        try:
            scenario, flown = build_scenario(task.base, task.overrides, task.offsets, task.name, task.source)
            key, _ = batch_key(scenario)
        except Exception:  # noqa: BLE001 - run_task makes the failed row, with its error
            key = None
        if key is None:
            rows[i] = run_task(task)[0]
            continue
        row.update(flown)
        groups.setdefault(key, []).append((i, scenario, row))
    worker = f"{socket.gethostname()}:{os.getpid()}"
    for members in groups.values():
        began = time.perf_counter()
        limit = sum(tasks[i].timeout_s for i, _, _ in members) - (began - start)
        try:
            flights = fly_batch([s for _, s, _ in members], wall_limit_s=max(limit, 0.0))
            reports = [flight_report(s, f) for (_, s, _), f in zip(members, flights)]
            error = None
        except Exception as err:  # noqa: BLE001 - a failed batch is failed rows, not a failed campaign
            reports, error = [None] * len(members), f"{type(err).__name__}: {err}"
        wall = (time.perf_counter() - began) / len(members)
        for (i, _, row), report in zip(members, reports):
            if report is None:
                row.update(verdict="fail", sustained=None, error=error)
            else:
                row.update(report_row(report))
            row["wall_s"], row["worker"] = wall, worker
            rows[i] = row
    return rows  # type: ignore[return-value]


def run_task_or_batch(payload: FlightTask | list[FlightTask]) -> list[dict[str, Any]]:
    """The campaign runner's task function: one task's row, or a batch's rows."""
    return run_batch(payload) if isinstance(payload, list) else run_task(payload)


def batch_jobs(tasks: list[FlightTask], size: int) -> list[tuple[int, FlightTask | list[FlightTask]]]:
    """The campaign's tasks as runner payloads: offline tasks that differ only in their start
    and wind numbers (``BATCH_VARYING``) in lists of up to ``size``, each (its first index, list);
    every other task alone. ``size`` 0 or 1: every task alone."""
    if size <= 1:
        return [(t.index, t) for t in tasks]
    groups: dict[str, list[FlightTask]] = {}
    out: list[tuple[int, FlightTask | list[FlightTask]]] = []
    for t in tasks:
        if t.mode != "offline":
            out.append((t.index, t))
            continue
        shared = {k: v for k, v in t.overrides.items() if not k.startswith(BATCH_VARYING)}
        key = json.dumps({"set": shared, "offsets": sorted(k for k in t.offsets if not k.startswith(BATCH_VARYING)),
                          "source": t.source, "timeout": t.timeout_s}, sort_keys=True, default=str)
        group = groups.setdefault(key, [])
        group.append(t)
        if len(group) == size:
            out.append((group[0].index, group))
            groups[key] = []
    out += [(g[0].index, g) for g in groups.values() if g]
    return sorted(out, key=lambda job: job[0])


def idle_task(payload: dict[str, Any]) -> list[dict[str, Any]]:
    """A task that flies nothing: sleeps ``sleep_s`` and returns its payload as the row.

    What the scheduler-overhead benchmark runs (``sleep_s`` 0), and a task that truly hangs
    (in C, deaf to any cooperative timeout) for the runner's own timeout."""
    time.sleep(float(payload.get("sleep_s", 0.0)))
    return [dict(payload, worker=f"{socket.gethostname()}:{os.getpid()}")]


def single_task(base: dict[str, Any], source: str, name: str, overrides: dict[str, Any] | None = None,
                mode: str = "offline", timeout_s: float = 3600.0, index: int = 0,
                inputs: dict[str, Any] | None = None) -> FlightTask:
    """A task outside any campaign file (the least-wind bisection's probes)."""
    from sitl.campaign.spec import task_key

    overrides = dict(overrides or {})
    return FlightTask(index=index, key=task_key(overrides, {}), name=name, source=source, base=base,
                      overrides=overrides, offsets={}, mode=mode, timeout_s=timeout_s, inputs=dict(inputs or {}))
