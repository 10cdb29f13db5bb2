"""The companion's wind fits against the world's profile: errors per fit, and a figure of both.

The model-based soaring controller (``companion.cycle_soaring``) records every fit of the wind
profile it plans in (a ``fit`` record: its form, its planner values, the heights it covers).
The run report and the offline report compare each with the scenario's mean profile over the
heights the fit covers (``truth_errors``: rms of W and of dW/dz, and the ratio of the steepest
gradients), and ``wind_fit_figure`` draws them over the true profile.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from companion.cycle_plan import symbolic_profile

__all__ = ["fit_rows", "truth_errors", "wind_fit_figure"]


def truth_errors(profile: Any, truth: Any, z_low: float, z_high: float, bias: float) -> dict[str, float]:
    """rms of W and of dW/dz, and the ratio of the steepest gradients, over [z_low, z_high] (measured
    heights; the truth at the measured height less the barometer's offset ``bias``)."""
    z = np.linspace(z_low, z_high, 400)
    W, G = np.asarray(profile.speed(z), float), np.asarray(profile.gradient(z), float)
    Wt, Gt = np.asarray(truth.speed(z - bias), float), np.asarray(truth.gradient(z - bias), float)
    return {"W_rms": float(np.sqrt(np.mean((W - Wt) ** 2))), "dW_rms": float(np.sqrt(np.mean((G - Gt) ** 2))),
            "peak_ratio": float(G.max() / Gt.max()) if Gt.max() > 0 else math.nan}


def fit_rows(records: list[dict[str, Any]], truth: Any, bias: float = 0.0) -> list[dict[str, Any]]:
    """One row per ``fit`` record (as ``Record.as_dict`` gives it): when, the form and its
    parameters, the heights it covers, and its errors against ``truth`` there."""
    rows = []
    for r in records:
        if r.get("kind") != "fit" or not r.get("detail", {}).get("values"):
            continue
        d, v = r["detail"], r["values"]
        profile = symbolic_profile(d["form"], d["values"])
        z_low, z_high = v["fit.z_lo"], v["fit.z_hi"]
        rows.append({"t": r["t"], "form": d["form"], "parameters": d.get("parameters", {}), "z_low": z_low,
                     "z_high": z_high, "rms_mps": v.get("fit.rms"),
                     **truth_errors(profile, truth, z_low, z_high, bias)})
    return rows


def wind_fit_figure(records: list[dict[str, Any]], truth: Any, path: str | Path, title: str = "") -> Path | None:
    """W(z) and dW/dz of every fit (colour: time) over the true profile; None without a fit."""
    fits = [r for r in records if r.get("kind") == "fit" and r.get("detail", {}).get("values")]
    if not fits:
        return None
    from sitl.figures import _pyplot, finish

    plt = _pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4.5), sharey=True)
    z = np.linspace(0.3, max(25.0, max(r["values"]["fit.z_hi"] for r in fits)), 300)
    cmap = plt.get_cmap("viridis")
    t_end = max(r["t"] for r in fits) or 1.0
    for r in fits:
        profile = symbolic_profile(r["detail"]["form"], r["detail"]["values"])
        zz = z[(z >= r["values"]["fit.z_lo"]) & (z <= r["values"]["fit.z_hi"])]
        colour = cmap(r["t"] / t_end)
        left.plot(np.asarray(profile.speed(zz), float) * np.ones_like(zz), zz, color=colour, lw=1.2)
        right.plot(np.asarray(profile.gradient(zz), float) * np.ones_like(zz), zz, color=colour, lw=1.2)
    left.plot(np.asarray(truth.speed(z), float), z, color="0.6", lw=4, zorder=0, label="the world's mean profile")
    right.plot(np.asarray(truth.gradient(z), float), z, color="0.6", lw=4, zorder=0)
    left.set_xlabel("W (m/s)")
    right.set_xlabel("dW/dz (1/s)")
    left.set_ylabel("z (m)")
    left.legend(fontsize=8, loc="upper left")
    left.set_title(f"{len(fits)} fits, {fits[0]['t']:.0f}..{fits[-1]['t']:.0f} s (dark: early)", fontsize=9)
    return finish(fig, (left, right), path, title)
