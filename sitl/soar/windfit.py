"""The companion's wind fit (``companion.wind_profile``) against the true profile, per turbulence level.

``python -m sitl soar wind-fit SCENARIO`` flies the scenario offline (``sitl.run.offline``:
the bridge's plant, air and sensors, the companion's soaring controller) at each turbulence
level of ``LEVELS`` (the scenario's own ``turbulence`` section with its intensity replaced,
or removed for ``none``), on each plant, with perfect sensors and with the bridge's
``realistic`` preset (the scenario's ``sensors`` section; the controller then flies the
preset's ``-real-sensors`` variant where one is shipped, made for an estimated WIND). Beside
the controller, one ``WindProfileEstimator`` per wind source (the WIND message and the wind
triangle, ``companion.wind_triangle.measured_wind``) is fed every frame's sample as the
controller saw it and refitted every ``refit_s``; the last fit of the flight is compared
with the true mean profile over the heights it covers, in the companion's height frame (the
true profile shifted by the barometer's offset, which the companion cannot know and the
planner does not need: it flies in the same measured heights). For comparison the true
profile's form is also fitted to the same window four ways (``compare_fits``): by least
squares to the raw samples of the wind's magnitude (the WIND message's speed: a first fit
as one would write it) and of the speed along the mean wind, and to the estimator's bins
without and with its segment levels. ``table_text`` prints both as markdown,
``fit_figure`` draws fitted against true W(z) and dW/dz (docs/results/wind-fit.md).

The study knows the truth (the scenario's profile); the estimator never sees it.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from companion.wind_profile import LogisticProfile, LogProfile, WindFit, WindFitSettings, WindProfileEstimator
from companion.wind_triangle import measured_wind
from sitl.run.wind_fits import truth_errors

#: (label, the scenario's turbulence intensity: None for no turbulence, W20 in m/s, or a MIL name)
LEVELS = (("none", None), ("W20-2", 2.0), ("W20-3.7", 3.7), ("light", "light"), ("moderate", "moderate"))
PLANTS = ("jsbsim", "point-mass")
SENSORS = ("perfect", "realistic")
SOURCES = ("message", "triangle")
COMPARED = ("plain", "plain_along", "unsegmented", "binned")


@dataclass
class FitRecord:
    """One wind source of one flight: the final fit and its errors against the truth, the
    fits made every ``refit_s`` (their parameters), and the plain fit for comparison."""

    plant: str
    level: str
    sensors: str
    source: str
    seed: int
    aloft_s: float
    status: str
    fit: dict[str, Any] | None = None  # WindFit.as_dict()
    errors: dict[str, float] | None = None  # W_rms, dW_rms, peak_ratio (fitted / true max dW/dz)
    history: list[dict[str, Any]] = field(default_factory=list)
    #: the true profile's form fitted to the same window four ways (its parameters and errors):
    #: ``plain`` least squares to the raw samples of the wind's magnitude |W|, ``plain_along`` to
    #: the raw speed along the mean wind, ``unsegmented`` to the visit bins without the segment
    #: levels, ``binned`` to the shipped estimator's bins
    plain: dict[str, float] | None = None
    plain_along: dict[str, float] | None = None
    unsegmented: dict[str, float] | None = None
    binned: dict[str, float] | None = None
    curve: dict[str, list[float]] | None = None  # z, fitted W, bins z, bins speed (for the figure)
    z_bias_m: float = 0.0


class FitRecorder:
    """The flight's observer: one estimator per source, fed every frame, refitted every ``refit_s``."""

    def __init__(self, settings: WindFitSettings, refit_s: float = 10.0) -> None:
        self.estimators = {source: WindProfileEstimator(settings) for source in SOURCES}
        self.history: dict[str, list[dict[str, Any]]] = {source: [] for source in SOURCES}
        self.refit_s = refit_s
        self._next = refit_s

    def __call__(self, t: float, sample: Any) -> None:
        for source, estimator in self.estimators.items():
            north, east = measured_wind(sample, source)
            estimator.update(t, sample.z, north, east)
        if t >= self._next:
            self._next += self.refit_s
            for source, estimator in self.estimators.items():
                fit = estimator.fit(strict=False)
                self.history[source].append({"t": t, "status": estimator.status,
                                             **({"form": fit.form, **fit.parameters} if fit else {})})


def plain_fit(form: str, z: np.ndarray, speed: np.ndarray) -> Any:
    """The paper's profile of ``form`` by least squares to raw samples, as a first fit would be
    made: the logistic's W0, zm, delta (scipy, from the paper's values), or the log's V_ref and
    z0 at z_ref 10 m (linear in ln z). None when it does not converge."""
    if form == "log":
        lz = np.log(np.maximum(z, 0.1))
        c, a = np.polyfit(lz, speed, 1)
        if not c > 0:
            return None
        return LogProfile(V_ref=float(a + c * math.log(10.0)), z0=float(math.exp(-a / c)))
    from scipy.optimize import curve_fit

    def f(x, W0, zm, delta):
        return W0 / (1.0 + np.exp(-np.clip((x - zm) / delta, -50, 50)))

    try:
        p, _ = curve_fit(f, z, speed, p0=(7.8, 5.0, 1.0), bounds=([0.0, -20.0, 0.02], [50.0, 60.0, 50.0]),
                         maxfev=5000)
    except (RuntimeError, ValueError):
        return None
    return LogisticProfile(W0=float(p[0]), zm=float(p[1]), delta=float(p[2]))


def profile_parameters(profile: Any) -> dict[str, float]:
    if isinstance(profile, LogProfile):
        return {"V_ref": profile.V_ref, "z0": profile.z0}
    return {"W0": profile.W0, "zm": profile.zm, "delta": profile.delta}


def truth_form(truth: Any) -> str:
    """The estimator's name for the form of the scenario's profile."""
    return "log" if type(truth).__name__ == "LogarithmicWind" else "logistic"


def compare_fits(estimator: WindProfileEstimator, truth: Any, bias: float) -> dict[str, dict[str, float] | None]:
    """The true profile's form fitted to the estimator's window four ways (``FitRecord``)."""
    form = truth_form(truth)
    samples = estimator.samples
    out: dict[str, dict[str, float] | None] = {"plain": None, "plain_along": None, "unsegmented": None,
                                                "binned": None}
    if len(samples) < 100:
        return out
    lo, hi = (float(v) for v in np.percentile(samples[:, 1], [2, 98]))
    for key, speed in (("plain", np.hypot(samples[:, 2], samples[:, 3])), ("plain_along", estimator.along())):
        plain = plain_fit(form, samples[:, 1], speed)
        if plain is not None:
            out[key] = {**profile_parameters(plain), **truth_errors(plain, truth, lo, hi, bias)}
    other = WindProfileEstimator(dataclasses.replace(estimator.settings, segment_s=0.0))
    for row in samples:
        other.update(*row)
    for key, est in (("unsegmented", other), ("binned", estimator)):
        fit = est.fit(form, strict=False)
        if fit is not None:
            out[key] = {**fit.parameters, **truth_errors(fit, truth, fit.z_low, fit.z_high, bias)}
    return out


def flight_scenario(base: dict[str, Any], name: str, source: str, plant: str, intensity: Any, sensors: str,
                    seed: int, preset: str | None, duration_s: float | None):
    """The scenario flown for one cell: the base with its plant, turbulence, sensors and preset set."""
    from companion.controllers import preset_names
    from sitl.campaign.spec import build_scenario

    data = copy.deepcopy(base)
    data["plant"] = plant
    turbulence = dict(data.get("turbulence") or {})
    data.pop("turbulence", None)
    if intensity is not None:
        data["turbulence"] = {**turbulence, "intensity": intensity, "seed": seed}
    section = dict(data.get("sensors") or {})
    data.pop("sensors", None)
    companion = dict(data.get("companion") or {})
    if preset is not None:
        companion["preset"] = preset
    if sensors == "realistic":
        data["sensors"] = {**section, "preset": "realistic", "seed": seed}
        real = f"{companion.get('preset')}-real-sensors"
        if real in preset_names():
            companion["preset"] = real
    data["companion"] = companion
    if duration_s is not None:
        data["duration_s"] = duration_s
    return build_scenario(data, {}, {}, f"{name}@{plant},{intensity},{sensors},seed={seed}", source)[0]


def fly_cell(job: tuple) -> list[FitRecord]:
    """One flight (module-level, for a process pool): its record per wind source."""
    from sitl.run.offline import fly_scenario

    base, name, source_path, plant, level, intensity, sensors, seed, preset, duration_s, settings, refit_s = job
    scenario = flight_scenario(base, name, source_path, plant, intensity, sensors, seed, preset, duration_s)
    recorder = FitRecorder(settings, refit_s)
    flight = fly_scenario(scenario, observe=recorder)
    truth = flight.mean_wind.profile
    bias = flight.sensor_spec.altitude_bias_m if flight.sensor_spec is not None else 0.0
    records = []
    for source, estimator in recorder.estimators.items():
        fit: WindFit | None = estimator.fit(strict=False)  # judged below; the status says if it is trusted
        rec = FitRecord(plant, level, sensors, source, seed, flight.aloft_s, estimator.status,
                        history=recorder.history[source], z_bias_m=bias)
        for key, value in compare_fits(estimator, truth, bias).items():
            setattr(rec, key, value)
        if fit is not None:
            rec.fit = fit.as_dict()
            rec.errors = truth_errors(fit, truth, fit.z_low, fit.z_high, bias)
            rec.curve = {"z": np.linspace(fit.z_low, fit.z_high, 160).tolist(), "profile": fit.profile,
                         "bin_z": fit.bins.z.tolist(), "bin_W": fit.bins.speed.tolist()}
        records.append(rec)
    return records


def shape_text(rec: FitRecord) -> str:
    """The fitted parameters in a few characters."""
    if rec.fit is None:
        return "-"
    p = rec.fit["parameters"]
    if rec.fit["form"] == "logistic":
        return f"W0 {p['W0']:.2f}, zm {p['zm']:.2f}, delta {p['delta']:.2f}"
    if rec.fit["form"] == "log":
        return f"V_ref {p['V_ref']:.2f}, z0 {p['z0']:.3f}"
    return f"rise {p['rise']:.2f} from {rec.fit['z_low']:.1f} m"


def _median(values) -> float:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.median(values)) if values else math.nan


def summary_rows(records: list[FitRecord]) -> list[dict[str, Any]]:
    """One row per (plant, level, sensors, source), over its flights: the mean time aloft, how
    many flights ended with a fit and how many of those the estimator trusts, the forms chosen,
    the medians of the logistic fits' parameters, of every fit's errors and consistency numbers,
    the 10-90 % range of delta over the fits made during the flights, and the comparison fits'
    delta (plain to |W|, plain to the speed along the mean wind, binned without segments)."""
    groups: dict[tuple, list[FitRecord]] = {}
    for r in records:
        groups.setdefault((r.plant, r.level, r.sensors, r.source), []).append(r)
    rows = []
    for (plant, level, sensors, source), recs in groups.items():
        fitted = [r for r in recs if r.fit is not None]
        forms: dict[str, int] = {}
        for r in fitted:
            forms[r.fit["form"]] = forms.get(r.fit["form"], 0) + 1
        logistic = [r for r in fitted if r.fit["form"] == "logistic"]
        history = [h["delta"] for r in recs for h in r.history if h.get("form") == "logistic"]
        rows.append({
            "plant": plant, "level": level, "sensors": sensors, "source": source, "flights": len(recs),
            "aloft_s": float(np.mean([r.aloft_s for r in recs])), "fitted": len(fitted),
            "trusted": sum(r.fit["status"] == "ok" for r in fitted), "forms": forms,
            "shape": shape_text(fitted[0]) if len(fitted) == 1 else None,
            "W0": _median([r.fit["parameters"]["W0"] for r in logistic]),
            "zm": _median([r.fit["parameters"]["zm"] for r in logistic]),
            "delta": _median([r.fit["parameters"]["delta"] for r in logistic]),
            "delta_sd": _median([r.fit["sd"].get("delta") for r in logistic]),
            "delta_p10_p90": ([float(np.percentile(history, 10)), float(np.percentile(history, 90))]
                              if len(history) >= 2 else None),
            "W_rms": _median([r.errors["W_rms"] for r in fitted]),
            "dW_rms": _median([r.errors["dW_rms"] for r in fitted]),
            "peak_ratio": _median([r.errors["peak_ratio"] for r in fitted]),
            "chi2_per_dof": _median([r.fit["chi2_per_dof"] for r in fitted]),
            "hysteresis_mps": _median([r.fit["hysteresis_mps"] for r in fitted]),
            "hysteresis_chi2": _median([r.fit["hysteresis_chi2"] for r in fitted]),
            **{f"{key}_{q}": _median([getattr(r, key).get(q) for r in recs if getattr(r, key)])
               for key in COMPARED for q in ("delta", "z0", "dW_rms")},
            "status": sorted({r.status for r in recs if r.fit is None}
                             | {r.fit["status"].split(":")[0] for r in fitted if r.fit["status"] != "ok"}),
        })
    return rows


def _num(x: Any, fmt: str = ".2f") -> str:
    return "-" if x is None or not math.isfinite(x) else format(x, fmt)


def table_text(rows: list[dict[str, Any]], truth: str) -> str:
    """Two markdown tables of ``summary_rows``: the fit against the truth, and the comparison fits."""
    lines = [f"true profile: {truth}; medians over the flights of each row", "",
             "| plant | turbulence | sensors | wind | flights | aloft s | fitted (trusted) | forms | W0 | zm "
             "| delta (sd; p10-p90 in flight) | W rms m/s | dW/dz rms 1/s | peak dW/dz fit/true | chi2/dof "
             "| climb-dive rms m/s (chi2) |",
             "|" + "---|" * 16]
    for r in rows:
        forms = ", ".join(f"{k} {v}" for k, v in sorted(r["forms"].items())) or "-"
        spread = (f"; {r['delta_p10_p90'][0]:.2f}-{r['delta_p10_p90'][1]:.2f}" if r["delta_p10_p90"] else "")
        delta = (f"{r['delta']:.2f} ({_num(r['delta_sd'])}{spread})" if math.isfinite(r["delta"])
                 else (r["shape"] or "-"))
        lines.append(f"| {r['plant']} | {r['level']} | {r['sensors']} | {r['source']} | {r['flights']} | "
                     f"{r['aloft_s']:.0f} | {r['fitted']} ({r['trusted']}) | {forms} | {_num(r['W0'])} | "
                     f"{_num(r['zm'])} | {delta} | {_num(r['W_rms'])} | {_num(r['dW_rms'], '.3f')} | "
                     f"{_num(r['peak_ratio'])} | {_num(r['chi2_per_dof'], '.1f')} | "
                     f"{_num(r['hysteresis_mps'])} ({_num(r['hysteresis_chi2'], '.0f')}) |")
    shape = "z0" if any(math.isfinite(r["binned_z0"]) for r in rows) else "delta"
    lines += ["", f"the true form's {shape} (m) and the dW/dz rms (1/s), by the way it is fitted to the same window:",
              "", "| plant | turbulence | sensors | wind | plain, to \\|W\\| | plain, along the mean wind "
              "| binned by visits | binned, segment levels out (shipped) |",
              "|" + "---|" * 8]
    for r in rows:
        cells = " | ".join(f"{_num(r[f'{key}_{shape}'], '.3f' if shape == 'z0' else '.2f')} "
                           f"({_num(r[f'{key}_dW_rms'], '.3f')})" for key in COMPARED)
        lines.append(f"| {r['plant']} | {r['level']} | {r['sensors']} | {r['source']} | {cells} |")
    return "\n".join(lines)


def fit_figure(records: list[FitRecord], truth: Any, path: str, title: str) -> str:
    """Fitted against true profiles, one column per level and two rows per plant (W(z), dW/dz):
    the final fit per source and sensor set of the first seed whose flight gave the perfect
    WIND message a fit (dashed: not trusted by the estimator),
    the bins of the perfect WIND message, and the plain fit to |W| there. Heights are true
    heights (a fit is drawn shifted by the barometer's offset it was made in)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plants = [p for p in PLANTS if any(r.plant == p for r in records)]
    levels = [lv for lv, _ in LEVELS if any(r.level == lv for r in records)]
    fig, axes = plt.subplots(2 * len(plants), len(levels), figsize=(3.1 * len(levels), 3.3 * 2 * len(plants)),
                             sharey=True, squeeze=False)
    colors = {("perfect", "message"): "tab:blue", ("perfect", "triangle"): "tab:green",
              ("realistic", "message"): "tab:red", ("realistic", "triangle"): "tab:orange"}
    z = np.linspace(0.0, 22.0, 400)
    for i, plant in enumerate(plants):
        for j, level in enumerate(levels):
            ax_w, ax_g = axes[2 * i][j], axes[2 * i + 1][j]
            ax_w.plot(truth.speed(z), z, color="black", lw=2.2, label="true")
            zg = z[z >= 1.0]  # the log profile's gradient grows without bound towards the sea
            ax_g.plot(truth.gradient(zg), zg, color="black", lw=2.2)
            cell = [r for r in records if r.plant == plant and r.level == level]
            if not cell:
                continue
            fitted = [r.seed for r in cell if r.curve is not None and (r.sensors, r.source) == ("perfect", "message")]
            seed = min(fitted) if fitted else min(r.seed for r in cell)  # the first seed with a fit
            for r in cell:
                if r.seed != seed or r.curve is None:
                    continue
                color = colors[(r.sensors, r.source)]
                ls = "-" if r.fit["status"] == "ok" else "--"
                zc = np.array(r.curve["z"])
                profile = r.curve["profile"]
                ax_w.plot(profile.speed(zc), zc - r.z_bias_m, color=color, ls=ls, lw=1.3,
                          label=f"{r.source}, {r.sensors}")
                ax_g.plot(profile.gradient(zc), zc - r.z_bias_m, color=color, ls=ls, lw=1.3)
                if (r.sensors, r.source) == ("perfect", "message"):
                    ax_w.plot(r.curve["bin_W"], np.array(r.curve["bin_z"]) - r.z_bias_m, ".", color=color,
                              ms=3, alpha=0.5)
                    if r.plain is not None:
                        plain = (LogisticProfile(r.plain["W0"], r.plain["zm"], r.plain["delta"]) if "delta" in r.plain
                                 else LogProfile(r.plain["V_ref"], r.plain["z0"]))
                        ax_w.plot(plain.speed(z), z, color="gray", ls=":", lw=1.4, label="plain fit to |W|")
                        ax_g.plot(plain.gradient(zg), zg, color="gray", ls=":", lw=1.4)
            ax_w.set_title(f"{plant}, {level}", fontsize=9)
            for ax in (ax_w, ax_g):
                ax.grid(alpha=0.3)
            ax_w.set_xlim(-1.0, 1.35 * float(np.max(truth.speed(z))))
            ax_g.set_xlim(-0.2, 1.6 * float(np.max(truth.gradient(np.linspace(1.0, 22.0, 400)))))
            ax_w.set_xlabel("W along the mean wind (m/s)", fontsize=8)
            ax_g.set_xlabel("dW/dz (1/s)", fontsize=8)
            if j == 0:
                ax_w.set_ylabel("height (m)")
                ax_g.set_ylabel("height (m)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    fig.legend(seen.values(), seen.keys(), loc="lower center", ncol=3, fontsize=9)
    fig.suptitle(title, fontsize=10, wrap=True)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def describe_truth(profile: Any) -> str:
    if isinstance(profile, LogProfile) or type(profile).__name__ == "LogarithmicWind":
        return f"log V_ref {profile.V_ref:g} at z_ref {profile.z_ref:g} m, z0 {profile.z0:g} m"
    if hasattr(profile, "delta"):
        return f"logistic W0 {profile.W0:g}, zm {profile.zm:g} m, delta {profile.delta:.3f} m"
    return repr(profile)


def run(args: Any, scenario: Any) -> int:
    """``soar wind-fit``: fly the cells, print the table (and JSON), draw the figure."""
    import json
    import os
    from concurrent.futures import ProcessPoolExecutor

    from companion.schema import ConfigError
    from sitl.run.scenario import scenario_file_data

    levels = dict(LEVELS)
    chosen = {"levels": args.levels.split(","), "plants": args.plants.split(","), "sensors": args.sensors.split(",")}
    for key, allowed in (("levels", list(levels)), ("plants", PLANTS), ("sensors", SENSORS)):
        bad = [v for v in chosen[key] if v not in allowed]
        if bad:
            raise ConfigError(f"--{key}", f"unknown {bad[0]!r}; choose from {', '.join(allowed)}")
    if args.seeds < 1:
        raise ConfigError("--seeds", f"must be at least 1, got {args.seeds}")
    settings = WindFitSettings(window_s=args.window)
    base = scenario_file_data(args.scenario)
    # a cell without turbulence and with perfect sensors is deterministic: one flight
    jobs = [(base, scenario.name, scenario.source, plant, level, levels[level], sensors, seed, args.preset,
             args.duration, settings, args.refit)
            for plant in chosen["plants"] for level in chosen["levels"] for sensors in chosen["sensors"]
            for seed in range(1, (1 if levels[level] is None and sensors == "perfect" else args.seeds) + 1)]
    workers = max(1, min(len(jobs), args.workers or os.cpu_count() or 1))
    records: list[FitRecord] = []
    with ProcessPoolExecutor(workers) if workers > 1 else _Serial() as pool:
        for job, recs in zip(jobs, pool.map(fly_cell, jobs)):
            records += recs
            line = ", ".join(f"{r.source} {shape_text(r) if r.fit else r.status}"
                             + ("" if r.fit is None or r.fit["status"] == "ok" else " (not trusted)") for r in recs)
            print(f"{job[3]} {job[4]} {job[6]} seed {job[7]}: aloft {recs[0].aloft_s:.0f} s; {line}", flush=True)
    truth = _truth(scenario)
    print(table_text(summary_rows(records), describe_truth(truth)))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"scenario": scenario.name, "truth": describe_truth(truth), "window_s": args.window,
                       "rows": summary_rows(records), "records": [record_json(r) for r in records]}, fh, indent=1,
                      default=float)
        print(f"json: {args.json}")
    if args.figure:
        print("figure: " + fit_figure(records, truth, args.figure,
                                      f"{scenario.name}: the companion's wind fit (last {args.window:g} s) "
                                      f"against {describe_truth(truth)}"))
    return 0


def record_json(r: FitRecord) -> dict[str, Any]:
    """A record for JSON: the fitted profile's curve as its parameters (already in ``fit``)."""
    out = dict(r.__dict__)
    if r.curve is not None:
        out["curve"] = {k: v for k, v in r.curve.items() if k != "profile"}
    return out


def _truth(scenario: Any) -> Any:
    from sitl.wind import make_wind

    return make_wind(scenario.wind_name, **scenario.wind_params)


class _Serial:
    """A pool of one: map in this process."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map(self, fn, jobs):
        return map(fn, jobs)
