"""Figures of a campaign's table: a heat map over two axes, or one metric over one axis with its spread.

``grid`` and ``spread`` are the pure parts (rows -> the numbers drawn); ``heatmap_figure``
and ``spread_figure`` draw them with matplotlib (Agg). The metric ``sustained`` is the share
of flights that sustained (rows with an error left out, their count shown); any other
metric is the mean over the rows of a cell (the seeds, and every axis not drawn).
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

LABELS = {"sustained": "share sustained", "aloft_s": "time aloft (s)", "energy_slope_mps": "energy slope (m/s)",
          "drift_rel": "energy drift", "z_min": "lowest height (m)", "delta_e_mean": "mean delta e per cycle (m)"}


def _values(rows: list[dict[str, Any]], metric: str) -> list[float]:
    out = []
    for r in rows:
        v = r.get(metric)
        if v is None or r.get("error") and metric == "sustained":
            continue
        v = float(v)
        if math.isfinite(v):
            out.append(v)
    return out


def _order(rows: list[dict[str, Any]], column: str, given: list[Any] | None) -> list[Any]:
    seen = list(dict.fromkeys(r.get(column) for r in rows))
    if given is not None:
        # An axis mixing names and numbers (turbulence: none, 1.0, light) is a text column in
        # the table, so the axis's 1.0 is matched to the table's "1.0" by its text.
        by_text = {str(v): v for v in seen}
        ordered = list(dict.fromkeys(by_text[str(v)] for v in given if str(v) in by_text))
        return ordered + [v for v in seen if v not in ordered]
    try:
        return sorted(seen)
    except TypeError:
        return seen


def grid(rows: list[dict[str, Any]], x: str, y: str, metric: str, x_order: list[Any] | None = None,
         y_order: list[Any] | None = None) -> tuple[list[Any], list[Any], np.ndarray, np.ndarray, np.ndarray]:
    """(x values, y values, metric (ny, nx; NaN when empty), rows counted, rows with an error)."""
    xs, ys = _order(rows, x, x_order), _order(rows, y, y_order)
    value = np.full((len(ys), len(xs)), np.nan)
    count = np.zeros((len(ys), len(xs)), dtype=int)
    errors = np.zeros((len(ys), len(xs)), dtype=int)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            cell = [r for r in rows if r.get(x) == xv and r.get(y) == yv]
            vals = _values(cell, metric)
            count[i, j] = len(vals)
            errors[i, j] = sum(1 for r in cell if r.get("error"))
            if vals:
                value[i, j] = float(np.mean(vals))
    return xs, ys, value, count, errors


def spread(rows: list[dict[str, Any]], x: str, metric: str, x_order: list[Any] | None = None
           ) -> list[dict[str, Any]]:
    """Per x value: the metric's mean, standard deviation, min, max and every value (the seeds)."""
    out = []
    for xv in _order(rows, x, x_order):
        vals = _values([r for r in rows if r.get(x) == xv], metric)
        a = np.array(vals)
        out.append({"x": xv, "values": vals, "n": len(vals),
                    "mean": float(a.mean()) if a.size else math.nan, "std": float(a.std()) if a.size else math.nan,
                    "min": float(a.min()) if a.size else math.nan, "max": float(a.max()) if a.size else math.nan})
    return out


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _tick(v: Any, width: int | None = None) -> str:
    """An axis value as a tick label; ``width``: wrapped onto lines of that many characters."""
    text = f"{v:g}" if isinstance(v, float) else str(v)
    return "\n".join(textwrap.wrap(text, width)) if width and len(text) > width else text


def heatmap_figure(rows: list[dict[str, Any]], x: str, y: str, metric: str, path: Path, title: str = "",
                   x_order: list[Any] | None = None, y_order: list[Any] | None = None) -> Path:
    plt = _pyplot()
    xs, ys, value, count, errors = grid(rows, x, y, metric, x_order, y_order)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.3 * len(xs) + 2.5), max(3.0, 0.9 * len(ys) + 1.8)))
    share = metric == "sustained"
    image = ax.imshow(value, cmap="RdYlGn" if share else "viridis", vmin=0.0 if share else None,
                      vmax=1.0 if share else None, aspect="auto", origin="lower")
    for i in range(len(ys)):
        for j in range(len(xs)):
            if share:
                n_ok = int(round(value[i, j] * count[i, j])) if count[i, j] else 0
                text = f"{n_ok}/{count[i, j]}"
            else:
                text = f"{value[i, j]:.3g}\nn={count[i, j]}" if count[i, j] else "-"
            if errors[i, j]:
                text += f"\n{errors[i, j]} err"
            dark = not share and np.isfinite(value[i, j]) and image.norm(value[i, j]) < 0.5  # viridis: dark below
            ax.text(j, i, text, ha="center", va="center", fontsize=9, color="white" if dark else "black")
    ax.set_xticks(range(len(xs)), [_tick(v, 16) for v in xs], rotation=30 if len(xs) > 4 else 0, ha="right"
                  if len(xs) > 4 else "center")
    ax.set_yticks(range(len(ys)), [_tick(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fig.colorbar(image, ax=ax, label=LABELS.get(metric, metric))
    ax.set_title(title or f"{LABELS.get(metric, metric)} by {x} and {y}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")  # the colour bar's label stays whole
    plt.close(fig)
    return path


def spread_figure(rows: list[dict[str, Any]], x: str, metric: str, path: Path, title: str = "",
                  x_order: list[Any] | None = None) -> Path:
    plt = _pyplot()
    s = spread(rows, x, metric, x_order)
    numeric = all(isinstance(p["x"], (int, float)) and not isinstance(p["x"], bool) for p in s)
    pos = [float(p["x"]) for p in s] if numeric else list(range(len(s)))
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    mean = np.array([p["mean"] for p in s])
    ax.fill_between(pos, [p["min"] for p in s], [p["max"] for p in s], alpha=0.2, label="min..max")
    ax.errorbar(pos, mean, yerr=[p["std"] for p in s], fmt="o-", capsize=4, label="mean +- std")
    for xp, p in zip(pos, s):
        ax.plot([xp] * len(p["values"]), p["values"], "k.", alpha=0.5, markersize=4)
    if not numeric:
        ax.set_xticks(pos, [_tick(p["x"]) for p in s])
    ax.set_xlabel(x)
    ax.set_ylabel(LABELS.get(metric, metric))
    ax.set_title(title or f"{LABELS.get(metric, metric)} against {x} (dots: each flight)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
