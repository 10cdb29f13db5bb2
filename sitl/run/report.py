"""Flight metrics from a tlog, the verdict of each pass criterion, and report.json's content.

Metrics use the offline reproduction's names (e0, e_end, e_min, e_max, drift_rel, z_range,
V_range, phi_range, n_max, ditch_time, duration_s) so the two can be compared; the link
figures come from the companion's JSON summary (``log.summary``: envelope interventions,
frames, drops) and the bridge's summary line (missed frames).
Beyond them: the slope of the specific energy over the end of the flight, the soaring
cycles found in the tlog (``companion.cycles``, the detector the companion adapts on) and
the values the companion reported adapting (its NAMED_VALUE_FLOAT messages).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from companion.cycles import CycleDetector, CycleParams
from sitl.run.metrics import flight_metrics as paper_metrics
from sitl.run.tlog_reader import (FlightLog, cycle_samples, energies, load_factor, named_values,
                                  position_enu)

REPORT_VERSION = 1

#: default of ``criteria.energy_slope_window_s``: seconds at the end of the flight fitted
ENERGY_SLOPE_WINDOW_S = 200.0
#: default height hysteresis of the cycle detector (m), the companion's own default
CYCLE_HYSTERESIS_M = CycleParams.hysteresis_m
#: keys of ``criteria`` that set how a criterion is measured; they judge nothing themselves
CRITERIA_SETTINGS = ("energy_slope_window_s",)


def _f(value: Any) -> float | None:
    """A JSON-safe float: None for missing or non-finite values."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _range(a: np.ndarray) -> list[float | None]:
    a = a[np.isfinite(a)]
    return [_f(a.min()), _f(a.max())] if a.size else [None, None]


def energy_slope(t: np.ndarray, e: np.ndarray, window_s: float,
                 t_end: float | None = None) -> tuple[float | None, float | None]:
    """Least-squares slope (m/s) of e against t over the last ``window_s`` seconds.

    Only samples up to ``t_end`` count (the ditch time: what was flown). When the flight is
    shorter than the window the whole of it is fitted. Returns (slope, seconds fitted), or
    (None, None) with fewer than two distinct times.
    """
    t, e = np.asarray(t, dtype=float), np.asarray(e, dtype=float)
    keep = np.isfinite(t) & np.isfinite(e)
    if t_end is not None:
        keep &= t <= t_end + 1e-9
    t, e = t[keep], e[keep]
    if t.size < 2:
        return None, None
    inside = t >= t[-1] - window_s - 1e-9
    t, e = t[inside], e[inside]
    if t.size < 2 or t[-1] <= t[0]:
        return None, None
    tc = t - t.mean()
    return _f(np.dot(tc, e - e.mean()) / np.dot(tc, tc)), _f(t[-1] - t[0])


def flight_metrics(log: FlightLog, ditch_time: float | None = None,
                   duration_s: float | None = None,
                   energy_slope_window_s: float = ENERGY_SLOPE_WINDOW_S) -> dict[str, Any]:
    """The offline reproduction's metrics (``sitl.run.metrics``) of the flight in the tlog.

    Heights and airspeeds come from standard messages only; the ditch time is the given
    one (the bridge's, exact) or the first height at or below home; ``duration_s`` the
    flight asked for (default: the span of the log), ``flown_s`` the span of the log.
    ``energy_slope_mps`` is the least-squares slope of e(t) over the last
    ``energy_slope_window_s`` seconds flown (up to the ditch time); the key of that name
    in the result is the span actually fitted (shorter when the flight was). The energies,
    ranges and load factor are those flown up to the ditch too: an autopilot goes on
    logging after the glider met the sea (ArduPlane's height estimate then swings tens of
    metres above and below it).
    """
    e = energies(log)
    t = e["t"]
    pos = position_enu(log)
    att = log.get("ATTITUDE")
    tn, n, n_source = load_factor(log)
    if ditch_time is None:
        below = np.nonzero(e["z"] <= 0.0)[0]
        ditch_time = float(t[below[0]]) if below.size else None
    flown = float(t[-1] - t[0])
    states = np.full((6, len(t)), np.nan)
    states[0], states[1], states[2], states[3] = pos["east"], pos["north"], e["z"], e["V"]
    phi = np.interp(t, att.t, att["roll"])
    finite = np.isfinite(n)
    n_on_t = np.interp(t, tn[finite], n[finite]) if finite.sum() >= 2 else np.full(len(t), np.nan)
    flown_part = t <= ditch_time + 1e-9 if ditch_time is not None else np.ones(len(t), dtype=bool)
    if flown_part.sum() < 2:  # a ditch within the log's first sample: nothing to cut it to
        flown_part[:] = True
    m = paper_metrics(t[flown_part], states[:, flown_part], phi[flown_part], ditch_time,
                      duration_s if duration_s is not None else flown, load_factor=n_on_t[flown_part])
    m = {k: ([_f(x) for x in v] if isinstance(v, list) else _f(v) if isinstance(v, float) else v)
         for k, v in m.items()}
    m.update(flown_s=_f(flown), n_source=n_source, flight_wall_s=_f(att.wall[-1] - att.wall[0]))
    slope, span = energy_slope(t, e["TE"], energy_slope_window_s, ditch_time)
    m.update(energy_slope_mps=slope, energy_slope_window_s=span)
    return m


# --- soaring cycles and adaptation ------------------------------------------------------

def flight_cycles(log: FlightLog, hysteresis_m: float = CYCLE_HYSTERESIS_M) -> list[dict[str, Any]]:
    """The closed soaring cycles of the flight (``CycleSummary.as_dict()`` each, JSON-safe).

    The detector is ``companion.cycles.CycleDetector`` with its default longest cycle, fed
    the ATTITUDE times with height, airspeed, roll and load factor interpolated onto them
    (``tlog_reader.cycle_samples``), as the companion sees one sample per telemetry frame.
    The cycle still open when the log ends is not listed.
    """
    s = cycle_samples(log)
    detector = CycleDetector(hysteresis_m)
    out = []
    for t, z, V, roll, n in zip(s["t"], s["z"], s["V"], s["bank"], s["load_factor"]):
        if not (math.isfinite(t) and math.isfinite(z) and math.isfinite(V)):
            continue
        closed = detector.update(float(t), float(z), float(V), float(roll), float(n))
        if closed is not None:
            out.append({k: _f(v) if isinstance(v, float) else v for k, v in closed.as_dict().items()})
    return out


def cycles_summary(cycles: list[dict[str, Any]], hysteresis_m: float = CYCLE_HYSTERESIS_M
                   ) -> dict[str, Any]:
    """Count, mean period (s), mean/min/max delta_e (m), lowest z_min (m), highest
    load_factor_max (g) and bank_max (rad, and in ``bank_max_deg`` degrees); None when
    there is no cycle (or, for a value, none measured)."""

    def values(key: str) -> list[float]:
        return [c[key] for c in cycles if c.get(key) is not None]

    def stat(fn, key: str) -> float | None:
        v = values(key)
        return _f(fn(v)) if v else None

    bank = stat(max, "bank_max")
    return {"count": len(cycles), "hysteresis_m": _f(hysteresis_m),
            "period_mean": stat(np.mean, "period"), "delta_e_mean": stat(np.mean, "delta_e"),
            "delta_e_min": stat(min, "delta_e"), "delta_e_max": stat(max, "delta_e"),
            "z_min": stat(min, "z_min"), "load_factor_max": stat(max, "load_factor_max"),
            "bank_max": bank, "bank_max_deg": _f(math.degrees(bank)) if bank is not None else None}


_TABLE_HEAD = (f"{'#':>3} {'t_end s':>8} {'period s':>8} {'delta e m':>9} {'z min..max m':>14} "
               f"{'V min..max m/s':>14} {'max bank deg':>12} {'max n':>6}")


def cycle_table_text(cycles: list[dict[str, Any]]) -> str:
    """A fixed-width table of the cycles, one row each, for printing (no trailing newline)."""

    def num(value: Any, fmt: str) -> str:
        return format(value, fmt) if value is not None else "-"

    def span(lo: Any, hi: Any) -> str:
        return f"{num(lo, '.1f')}..{num(hi, '.1f')}"

    rows = [_TABLE_HEAD]
    for c in cycles:
        bank = math.degrees(c["bank_max"]) if c.get("bank_max") is not None else None
        rows.append(f"{c['index']:>3} {num(c.get('t_end'), '8.2f')} {num(c.get('period'), '8.2f')} "
                    f"{num(c.get('delta_e'), '+9.3f')} {span(c.get('z_min'), c.get('z_max')):>14} "
                    f"{span(c.get('V_min'), c.get('V_max')):>14} {num(bank, '12.1f')} "
                    f"{num(c.get('load_factor_max'), '6.2f')}")
    if not cycles:
        rows.append("(no closed cycle)")
    return "\n".join(rows)


def adaptation(log: FlightLog) -> dict[str, dict[str, list[float | None]]]:
    """The companion's named values (``tlog_reader.named_values``) as JSON-safe lists:
    {name: {"t": [...], "value": [...]}}, NaN as None; empty when the tlog has none."""
    return {name: {"t": [_f(x) for x in t], "value": [_f(x) for x in v]}
            for name, (t, v) in sorted(named_values(log).items())}


_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def parse_summary(text: str, prefix: str) -> dict[str, Any] | None:
    """The last ``<prefix>: ...`` line of a process's output as a dict.

    Accepts a JSON object after the prefix or ``key=value`` tokens (numbers, true/false,
    none/null converted; other values kept as strings).
    """
    found = None
    for line in text.splitlines():
        idx = line.find(prefix + ":")
        if idx >= 0:
            found = line[idx + len(prefix) + 1:].strip()
    if found is None:
        return None
    if found.startswith("{"):
        try:
            return json.loads(found)
        except json.JSONDecodeError:
            pass
    out: dict[str, Any] = {}
    for token in found.replace(",", " ").split():
        if "=" not in token:
            continue
        key, raw = token.split("=", 1)
        out[key] = _scalar(raw)
    return out


def _scalar(raw: str) -> Any:
    guard = re.match(r"^(\d+)/([-+0-9.eE]+)s$", raw)  # "count/seconds" of an envelope guard
    if guard:
        return {"count": int(guard.group(1)), "seconds": float(guard.group(2))}
    low = raw.lower()
    if low in ("true", "yes"):
        return True
    if low in ("false", "no"):
        return False
    if low in ("none", "null", "nan", "-"):
        return None
    unit = re.match(r"^([-+0-9.eE]+)(s|ms|x|%)?$", raw)
    if unit and _NUMBER.match(unit.group(1)):
        number = float(unit.group(1))
        return int(number) if number.is_integer() and "." not in unit.group(1) else number
    return raw


def read_companion_summary(path: str | Path) -> dict[str, Any] | None:
    """The companion's JSON summary (``companion.app.write_summary``), None when it wrote none."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def guided_timeouts_at(bridge_output: str) -> list[float]:
    """The plant times (s) of the bridge's ``GUIDED timeout at t=...s`` log lines."""
    return [float(x) for x in re.findall(r"GUIDED timeout at t=([-+0-9.]+)s", bridge_output)]


def first_of(summary: dict[str, Any] | None, *keys: str) -> Any:
    if not summary:
        return None
    for key in keys:
        if key in summary:
            return summary[key]
    return None


def bridge_ditch_time(bridge: dict[str, Any] | None) -> float | None:
    """The bridge's exact ditch time: ``ditched=yes@12.345s`` (``no`` when it did not ditch)."""
    value = first_of(bridge, "ditched")
    if isinstance(value, str) and value.startswith("yes@"):
        return _f(value[4:].rstrip("s"))
    return None


def envelope_interventions(companion: dict[str, Any] | None) -> dict[str, Any] | None:
    """Engagements of each envelope guard (the companion summary's ``interventions``)."""
    guards = (companion or {}).get("interventions")
    if not guards:
        return None
    return {"total": sum(g["count"] for g in guards.values()), "by_guard": guards}


def restart_metrics(log: FlightLog, kill_at_s: float, window_s: float = 1.0) -> dict[str, Any]:
    """What a companion restart looked like from the tlog (the flight's times, s; banks in deg).

    The outage is the longest gap between setpoints after ``kill_at_s`` minus one second;
    ``first_jump_deg`` is the first new setpoint against the bank flown then (ATTITUDE);
    ``max_rate_deg_s`` the fastest setpoint change in the ``window_s`` after it (the
    hand-over, ``envelope.handover.duration_s``), ``flight_max_rate_deg_s`` the fastest one
    of the whole flight, for comparison (the controller's own pace);
    ``nav_roll_after_deg`` the bank the vehicle was flying to when the new companion
    first logged NAV_CONTROLLER_OUTPUT (0 after a GUIDED timeout).
    """
    if not log.has("SET_ATTITUDE_TARGET"):
        return {"error": "no setpoints in the tlog"}
    sp = log.series["SET_ATTITUDE_TARGET"]
    t, roll = sp.t, sp["roll"]
    keep = t >= kill_at_s - 1.0
    idx = np.nonzero(keep)[0]
    if idx.size < 2:
        return {"error": "no setpoints around the restart"}
    gaps = np.diff(t[idx])
    i = idx[int(np.argmax(gaps))]
    last, first = float(t[i]), float(t[i + 1])
    att = log.get("ATTITUDE")
    flown = float(np.interp(first, att.t, att["roll"]))
    after = (t >= first) & (t <= first + window_s)
    ta, ra = t[after], roll[after]
    rates = np.abs(np.diff(ra)) / np.maximum(np.diff(ta), 1e-9) if ta.size > 1 else np.array([])
    steady = np.diff(t) < 0.1  # setpoint to setpoint, not across the outage
    flight_rates = np.abs(np.diff(roll))[steady] / np.diff(t)[steady]
    nav = None
    if log.has("NAV_CONTROLLER_OUTPUT"):
        nco = log.series["NAV_CONTROLLER_OUTPUT"]
        later = np.nonzero(nco.t >= first - 1e-9)[0]
        nav = _f(math.degrees(nco["nav_roll"][later[0]])) if later.size else None
    return {"last_setpoint_s": _f(last), "first_setpoint_s": _f(first), "outage_s": _f(first - last),
            "first_jump_deg": _f(math.degrees(abs(float(roll[i + 1]) - flown))),
            "max_rate_deg_s": _f(math.degrees(float(rates.max()))) if rates.size else None,
            "rate_window_s": window_s, "nav_roll_after_deg": nav,
            "flight_max_rate_deg_s": _f(math.degrees(float(flight_rates.max()))) if flight_rates.size else None}


def evaluate(criteria: dict[str, Any], measured: dict[str, Any]) -> list[dict[str, Any]]:
    """One verdict per configured criterion: its limit, the measured value and pass."""
    checks = {
        "not_ditched": ("ditch_time", lambda v, lim: (v is None) if lim else True),
        "max_abs_energy_drift": ("abs_drift_rel", lambda v, lim: v <= lim),
        "min_altitude_m": ("z_min", lambda v, lim: v >= lim),
        "max_load_factor": ("n_max", lambda v, lim: v <= lim),
        "min_time_aloft_s": ("aloft_s", lambda v, lim: v >= lim),
        "max_missed_frames": ("missed_frames", lambda v, lim: v <= lim),
        "min_energy_slope_mps": ("energy_slope_mps", lambda v, lim: v >= lim),
    }
    out = []
    for name, limit in criteria.items():
        if limit is None or name == "not_ditched" and limit is False or name in CRITERIA_SETTINGS:
            continue
        key, ok = checks[name]
        value = measured.get(key)
        if name != "not_ditched" and value is None:
            out.append({"criterion": name, "limit": limit, "value": None, "pass": False,
                        "why": f"{key} was not measured"})
            continue
        out.append({"criterion": name, "limit": limit, "value": value, "pass": bool(ok(value, limit))})
    return out


def build_report(scenario: dict[str, Any], log: FlightLog | None, bridge: dict | None,
                 companion: dict | None, wall_s: float, error: str | None) -> dict[str, Any]:
    criteria = scenario["criteria"]
    window = criteria.get("energy_slope_window_s") or ENERGY_SLOPE_WINDOW_S
    metrics = flight_metrics(log, bridge_ditch_time(bridge), scenario.get("duration_s"),
                             window) if log is not None else {}
    sim_time = first_of(bridge, "sim_time")
    if metrics and metrics.get("ditch_time") is None and isinstance(sim_time, (int, float)) \
            and first_of(bridge, "end") == "duration":
        # the bridge flew it all; the tlog may end a frame or two early when a lossy link lost them
        metrics["aloft_s"] = max(metrics["aloft_s"], _f(sim_time))
    cycles = flight_cycles(log) if log is not None else []
    drift = metrics.get("drift_rel")
    link = {
        "missed_frames": first_of(bridge, "missed_lockstep_frames", "missed_frames"),
        "envelope_interventions": envelope_interventions(companion),
        "real_time_factor": _f(metrics["flown_s"] / wall_s) if metrics.get("flown_s") and wall_s > 0
        else None,
        "flight_real_time_factor": _f(metrics["flown_s"] / metrics["flight_wall_s"])
        if metrics.get("flown_s") and metrics.get("flight_wall_s") else None,
        "wall_s": _f(wall_s),
    }
    measured = dict(metrics, **link,
                    abs_drift_rel=abs(drift) if drift is not None else None,
                    z_min=(metrics.get("z_range") or [None])[0])
    verdicts = evaluate(criteria, measured) if log is not None else []
    passed = error is None and log is not None and all(v["pass"] for v in verdicts)
    return {
        "version": REPORT_VERSION,
        "scenario": scenario["name"],
        "verdict": "pass" if passed else "fail",
        "expected": scenario.get("expect"),
        "error": error,
        "metrics": metrics,
        "link": link,
        "criteria": verdicts,
        "cycles": cycles,
        "cycles_summary": cycles_summary(cycles),
        "adaptation": adaptation(log) if log is not None else {},
        "bridge_summary": bridge,
        "companion_summary": companion,
        "config": scenario,
    }


def verdict_line(report: dict[str, Any]) -> str:
    head = f"{report['verdict'].upper()} {report['scenario']}"
    if report["error"]:
        return f"{head}: {report['error']}"
    failed = [c for c in report["criteria"] if not c["pass"]]
    m = report["metrics"]
    facts = (f"drift {100 * m['drift_rel']:+.1f}%" if m.get("drift_rel") is not None else "drift n/a",
             f"z {m['z_range'][0]:.1f}..{m['z_range'][1]:.1f} m" if m.get("z_range") and
             m["z_range"][0] is not None else "z n/a",
             f"aloft {m['aloft_s']:.1f} s" if m.get("aloft_s") is not None else "aloft n/a",
             _rtf(report["link"]))
    modes = report.get("link", {}).get("modes")
    if modes:
        facts += ("modes " + " > ".join(m["mode"] for m in modes),)
    tail = ", ".join(facts)
    if failed:
        tail += "; failed: " + ", ".join(_failure(c) for c in failed)
    return f"{head}: {tail}"


def _rtf(link: dict[str, Any]) -> str:
    flight, whole = link.get("flight_real_time_factor"), link.get("real_time_factor")
    if not flight or not whole:
        return "rtf n/a"
    return f"{flight:.1f}x real time ({whole:.1f}x with start-up)"


def _failure(c: dict[str, Any]) -> str:
    if c["criterion"] == "not_ditched":
        return f"not_ditched (ditched at {c['value']:.2f} s)"
    return f"{c['criterion']} ({_show(c['value'])} vs limit {c['limit']})"


def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)
