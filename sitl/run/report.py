"""Flight metrics from a tlog, the verdict of each pass criterion, and report.json's content.

Metrics use the offline reproduction's names (e0, e_end, e_min, e_max, drift_rel, z_range,
V_range, phi_range, n_max, ditch_time, duration_s) so the two can be compared; the link
figures (missed frames, envelope interventions) come from the processes' summary lines.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from sitl.run.tlog_reader import FlightLog, energies, load_factor, position_enu

REPORT_VERSION = 1


def _f(value: Any) -> float | None:
    """A JSON-safe float: None for missing or non-finite values."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _range(a: np.ndarray) -> list[float | None]:
    a = a[np.isfinite(a)]
    return [_f(a.min()), _f(a.max())] if a.size else [None, None]


def flight_metrics(log: FlightLog, ditch_time: float | None = None,
                   duration_s: float | None = None) -> dict[str, Any]:
    """The offline reproduction's metrics (``sitl.paper.metrics``) of the flight in the tlog.

    Heights and airspeeds come from standard messages only; the ditch time is the given
    one (the bridge's, exact) or the first height at or below home; ``duration_s`` the
    flight asked for (default: the span of the log), ``flown_s`` the span of the log.
    """
    from sitl.paper.metrics import flight_metrics as paper_metrics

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
    m = paper_metrics(t, states, phi, ditch_time, duration_s if duration_s is not None else flown,
                      load_factor=n_on_t)
    m = {k: ([_f(x) for x in v] if isinstance(v, list) else _f(v) if isinstance(v, float) else v)
         for k, v in m.items()}
    m.update(flown_s=_f(flown), n_source=n_source, flight_wall_s=_f(att.wall[-1] - att.wall[0]))
    return m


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
    """Engagements of each envelope guard (``guard=count/seconds`` in the companion summary)."""
    if not companion:
        return None
    guards = {k: v for k, v in companion.items() if isinstance(v, dict) and set(v) == {"count", "seconds"}}
    if not guards:
        return None
    return {"total": sum(g["count"] for g in guards.values()), "by_guard": guards}


def evaluate(criteria: dict[str, Any], measured: dict[str, Any]) -> list[dict[str, Any]]:
    """One verdict per configured criterion: its limit, the measured value and pass."""
    checks = {
        "not_ditched": ("ditch_time", lambda v, lim: (v is None) if lim else True),
        "max_abs_energy_drift": ("abs_drift_rel", lambda v, lim: v <= lim),
        "min_altitude_m": ("z_min", lambda v, lim: v >= lim),
        "max_load_factor": ("n_max", lambda v, lim: v <= lim),
        "min_time_aloft_s": ("aloft_s", lambda v, lim: v >= lim),
        "max_missed_frames": ("missed_frames", lambda v, lim: v <= lim),
    }
    out = []
    for name, limit in criteria.items():
        if limit is None or name == "not_ditched" and limit is False:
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
    metrics = flight_metrics(log, bridge_ditch_time(bridge), scenario.get("duration_s")) if log is not None else {}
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
    verdicts = evaluate(scenario["criteria"], measured) if log is not None else []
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
