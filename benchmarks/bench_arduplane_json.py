"""Real ArduPlane flying the JSON (JSBSim) albatross in the shear: bank step, attitude, WIND, speed.

One flight per roll time constant (RLL2SRV_TCONST, set over the ground-station link
after the release; albatross.parm's value last): the pair boots (``sitl.run.arduplane_json.Pair``),
arms on the tow, releases 60 m up at 16 m/s heading North into the 7.8 m/s shear wind,
goes to GUIDED, holds wings level 3 s and commands (roll-only SET_ATTITUDE_TARGET, 25 Hz)
a 30 deg bank step for 4 s. The last flight starts 150 m up and then flies S-turns (+-30
deg every 5 s) for 75 s, and 15 s after its release the shear halves (a wind_schedule
event: W0 7.8 -> 3.9 m/s over 1 s). Reported:

- the 10-90 % rise time and the overshoot of the 30 deg step, on the physics' own roll
  (the bridge's ``--record``) and on ArduPlane's ATTITUDE; the bar is 1 s;
- how ArduPlane's ATTITUDE matches the physics (clock offset, mean |roll error|, |pitch error|),
  how its pitch follows TECS's demand (NAV_CONTROLLER_OUTPUT.nav_pitch), and the sideslip;
- ArduPlane's WIND message against the true wind at the glider: the error before the
  change, how long the estimate takes to cover 63 % and 90 % of it, the error over the
  last 15 s and the lag that minimises it;
- a third flight, released 14 m up, glides down through the shear layer into the sea:
  ArduPlane's WIND when the true wind at the glider has gone;
- the real-time factor of the lockstep pair (bar 2x): the bridge's whole run (tow
  included) and the GUIDED part alone (vehicle time over wall time).

Skips (one line) without an ArduPlane binary ($ARDUPLANE_BINARY or ../shared/ardupilot/).
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TCONSTS = (0.6, 0.3)  # the last is albatross.parm's
STEP_DEG = 30.0


def _binary() -> str | None:
    from sitl.run.arduplane import BINARY_ENV

    configured = os.environ.get(BINARY_ENV)
    if configured:
        return configured
    shared = ROOT.parent / "shared" / "ardupilot" / "arduplane"
    return str(shared) if shared.is_file() else None


S_TURNS_S = 75.0
WIND_CHANGE = {"at_s": 15.0, "over_s": 1.0, "W0": 3.9}  # plant time (from the release): the shear halves


def flight(workdir: Path, binary: str, tconst: float, s_turns_s: float = 0.0, params: dict | None = None,
           wind_change: dict | None = None, z: float = 60.0) -> dict:
    """One flight (see the module's docstring); ``params``: more ArduPlane parameters set after the release;
    ``wind_change``: a wind_schedule event (its at_s counts from the release)."""
    from companion.link import mavlink
    from sitl.run.arduplane_check import read_messages
    from sitl.run.arduplane_json import (Pair, clock_offset, interp, read_truth, rise_time,
                                         wind_error)

    cfg = {"initial": {"x": 0.0, "y": 0.0, "z": z, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}}
    if wind_change is not None:
        cfg["wind_schedule"] = {"from_deg": 0.0, "events": [wind_change]}
    pair = Pair(workdir, cfg, binary=binary)
    out: dict = {"tconst": tconst}
    try:
        t0 = time.monotonic()
        out["bring_up_wall_s"] = pair.start(timeout_s=60.0)
        hb = pair.recorder.get("HEARTBEAT")
        for name, value in dict(params or {}, RLL2SRV_TCONST=tconst).items():
            pair.conn.mav.param_set_send(hb.get_srcSystem(), hb.get_srcComponent(), name.encode(), value,
                                         mavlink.MAV_PARAM_TYPE_REAL32)
        v0 = pair.recorder.vehicle_ms / 1000.0
        w0 = time.monotonic()
        pair.wait_vehicle_s(3.0, lambda: pair.send_roll(0.0))
        t_step = pair.recorder.vehicle_ms / 1000.0
        pair.wait_vehicle_s(4.0, lambda: pair.send_roll(math.radians(STEP_DEG)))
        t_turns = pair.recorder.vehicle_ms / 1000.0
        k = 0
        while pair.recorder.vehicle_ms / 1000.0 < t_turns + s_turns_s:
            sign = -1.0 if k % 2 == 0 else 1.0
            pair.wait_vehicle_s(5.0, lambda: pair.send_roll(math.radians(sign * STEP_DEG)))
            k += 1
        v1 = pair.recorder.vehicle_ms / 1000.0
        out["guided_rate"] = (v1 - v0) / (time.monotonic() - w0)
        out["total_wall_s"] = time.monotonic() - t0
    finally:
        summary = pair.stop()
    out["summary"] = summary
    out["pair_rate"] = float(summary.split("rate=")[1].split("x_")[0]) if "rate=" in summary else math.nan
    msgs = read_messages(workdir / "gcs.tlog", ("ATTITUDE", "WIND", "NAV_CONTROLLER_OUTPUT"))
    att = [m for m in msgs if m.get_type() == "ATTITUDE" and m.time_boot_ms / 1e3 > v0]
    vt = [m.time_boot_ms / 1e3 for m in att]
    truth = read_truth(workdir / "truth.csv")
    offset, roll_err = clock_offset(vt, [m.roll for m in att], truth["t"], truth["roll"], search_s=2.0)
    pitch_err = sum(abs(interp(truth["t"], truth["pitch"], t + offset) - m.pitch) for t, m in zip(vt, att)) / len(att)
    out.update(offset_s=offset, roll_err_deg=math.degrees(roll_err), pitch_err_deg=math.degrees(pitch_err))
    target = math.radians(STEP_DEG)
    tt = [t - offset for t in truth["t"]]
    out["rise_truth_s"] = rise_time(tt, truth["roll"], t_step, 0.0, target)
    out["rise_arduplane_s"] = rise_time(vt, [m.roll for m in att], t_step, 0.0, target)
    window = [r for t, r in zip(tt, truth["roll"]) if t_step <= t <= t_step + 4.0]
    out["overshoot_deg"] = math.degrees(max(window) - target)
    out["settled_err_deg"] = math.degrees(abs(sum(window[-50:]) / len(window[-50:]) - target))
    # pitch against TECS's demand while GUIDED
    pitch, errs = None, []
    for m in msgs:
        if m.get_type() == "ATTITUDE":
            pitch = math.degrees(m.pitch)
        elif m.get_type() == "NAV_CONTROLLER_OUTPUT" and pitch is not None:
            errs.append(abs(pitch - m.nav_pitch))
    out["pitch_track_deg"] = sum(errs[-200:]) / len(errs[-200:]) if errs else math.nan
    turning = [abs(b) for t, b in zip(tt, truth["beta"]) if t >= t_step]
    out["beta_mean_deg"], out["beta_max_deg"] = math.degrees(sum(turning) / len(turning)), math.degrees(max(turning))
    free = [z for z, towing in zip(truth["z_m"], truth["towing"]) if not towing]
    out["z_range"] = (min(free), max(free))
    if s_turns_s:
        wind = [m for m in msgs if m.get_type() == "WIND" and m.get_srcComponent() == 1]
        # WIND.direction: where the wind comes FROM (deg); the truth: where it blows TO
        wt, wn, we = [], [], []
        tlast = None
        for m in msgs:
            if m.get_type() == "ATTITUDE":
                tlast = m.time_boot_ms / 1e3
            elif m in wind and tlast is not None and tlast >= v1 - 15.0:
                d = math.radians(m.direction)
                wt.append(tlast)
                wn.append(-m.speed * math.cos(d))
                we.append(-m.speed * math.sin(d))
        # convergence: from the GUIDED start, when the estimate comes within 0.5 m/s for good
        series, tlast = [], None
        for m in msgs:
            if m.get_type() == "ATTITUDE":
                tlast = m.time_boot_ms / 1e3
            elif m in wind and tlast is not None and tlast >= v0:
                d = math.radians(m.direction)
                true_n = interp(truth["t"], truth["wind_north"], tlast + offset)
                true_e = interp(truth["t"], truth["wind_east"], tlast + offset)
                series.append((tlast, math.hypot(-m.speed * math.cos(d) - true_n, -m.speed * math.sin(d) - true_e)))
        out["wind_err_at_guided"] = series[0][1] if series else math.nan
        if wind_change is not None:
            # the estimate's response to the change: the time from the true wind's mid-change to
            # the estimate covering 63 % (and 90 %) of it
            released = truth["t"][truth["towing"].index(0.0)]
            t_change = released + wind_change["at_s"] + wind_change["over_s"] / 2 - offset  # vehicle time
            old_w, new_w = 7.8, wind_change["W0"]
            speeds = []
            tlast = None
            for m in msgs:
                if m.get_type() == "ATTITUDE":
                    tlast = m.time_boot_ms / 1e3
                elif m in wind and tlast is not None and tlast >= t_change:
                    speeds.append((tlast, m.speed))
            for frac, key in ((0.63, "wind_t63_s"), (0.9, "wind_t90_s")):
                hit = next((t for t, v in speeds if (old_w - v) >= frac * (old_w - new_w)), None)
                out[key] = None if hit is None else hit - t_change
            before = [e for t, e in series if t_change - 6.0 <= t < t_change - 1.0]
            out["wind_err_before_change"] = sum(before) / len(before) if before else math.nan
            out["wind_err_after_change"] = sum(e for t, e in series if t >= t_change + 8.0) / max(
                1, sum(1 for t, e in series if t >= t_change + 8.0))
        bad = [t for t, e in series if e > 0.5]
        out["wind_converged_s"] = (bad[-1] - v0) if bad else 0.0
        lags = [k * 0.5 for k in range(0, 21)]
        errors = [wind_error(wt, wn, we, truth, offset, lag) for lag in lags]
        best = min(range(len(lags)), key=lambda i: errors[i])
        out.update(wind_err_mps=errors[0], wind_best_lag_s=lags[best], wind_err_at_lag_mps=errors[best],
                   wind_last=(wn[-1], we[-1]) if wn else None,
                   wind_true=(truth["wind_north"][-1], truth["wind_east"][-1]))
    return out


def layer_crossing(workdir: Path, binary: str, z: float = 14.0) -> dict:
    """Released 14 m up heading into the wind, GUIDED wings level: TECS glides down through the
    shear layer (zm 5 m) into the sea. ArduPlane's WIND speed against the true wind at the glider."""
    from sitl.run.arduplane_check import read_messages
    from sitl.run.arduplane_json import Pair, interp, read_truth

    cfg = {"initial": {"x": 0.0, "y": 0.0, "z": z, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}}
    pair = Pair(workdir, cfg, binary=binary)
    try:
        pair.start(timeout_s=60.0)
        pair.wait_vehicle_s(20.0, lambda: pair.send_roll(0.0))
    finally:
        summary = pair.stop()
    truth = read_truth(workdir / "truth.csv")
    ditched = summary.split("ditched_at_s=")[1].split()[0] if "ditched_at_s=" in summary else "none"
    W0 = -truth["wind_north"][0]
    t90 = next(t for t, w in zip(truth["t"], truth["wind_north"]) if -w < 0.9 * W0)
    t10 = next((t for t, w in zip(truth["t"], truth["wind_north"]) if -w < 0.1 * W0), None)
    tl, est = None, []
    for m in read_messages(workdir / "gcs.tlog", ("ATTITUDE", "WIND")):
        if m.get_type() == "ATTITUDE":
            tl = m.time_boot_ms / 1e3
        elif m.get_type() == "WIND" and tl is not None:
            est.append((tl, m.speed))
    at = t10 if t10 is not None else truth["t"][-1]
    estimate = min(est, key=lambda e: abs(e[0] - at))[1]
    return {"cross_s": None if t10 is None else t10 - t90, "z90": interp(truth["t"], truth["z_m"], t90),
            "z10": None if t10 is None else interp(truth["t"], truth["z_m"], t10), "W0": W0,
            "estimate_at_t10": estimate, "ditched_at_s": ditched,
            "V_before": interp(truth["t"], truth["V"], t90), "V_min": min(truth["V"][truth["t"].index(
                next(t for t in truth["t"] if t >= t90)):])}


def _s(value: float | None) -> str:
    return "never (in the flight)" if value is None else f"{value:.1f} s"


def main() -> list[str]:
    binary = _binary()
    if binary is None:
        return ["skipped: no ArduPlane SITL binary ($ARDUPLANE_BINARY or ../shared/ardupilot/arduplane)"]
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, tconst in enumerate(TCONSTS):
            last = i == len(TCONSTS) - 1
            r = flight(Path(tmp) / f"f{i}", binary, tconst, s_turns_s=S_TURNS_S if last else 0.0,
                       wind_change=WIND_CHANGE if last else None, z=150.0 if last else 60.0)
            lines.append(f"RLL2SRV_TCONST {tconst:g}: {STEP_DEG:g} deg bank step rise (10-90 %) "
                         f"{r['rise_truth_s']:.2f} s physics / {r['rise_arduplane_s']:.2f} s ArduPlane ATTITUDE "
                         f"(bar 1 s), overshoot {r['overshoot_deg']:+.1f} deg, settled error {r['settled_err_deg']:.1f} deg")
            lines.append(f"  ATTITUDE vs physics: clock offset {r['offset_s'] * 1e3:+.0f} ms, mean |roll error| "
                         f"{r['roll_err_deg']:.2f} deg, |pitch error| {r['pitch_err_deg']:.2f} deg; pitch vs TECS "
                         f"nav_pitch {r['pitch_track_deg']:.1f} deg; height {r['z_range'][0]:.1f}..{r['z_range'][1]:.1f} m; "
                         f"sideslip from the step on: mean |beta| {r['beta_mean_deg']:.1f} deg, max {r['beta_max_deg']:.1f} deg")
            lines.append(f"  real time: pair {r['pair_rate']:.1f}x (whole run, tow included; bar 2x), GUIDED part "
                         f"{r['guided_rate']:.1f}x; bring-up {r['bring_up_wall_s']:.1f} s, whole flight "
                         f"{r['total_wall_s']:.1f} s wall")
            if last:
                lines.append(f"  WIND (ArduPlane's estimate, last 15 s of {S_TURNS_S:g} s S-turns) vs the true wind: mean "
                             f"|error| {r['wind_err_mps']:.2f} m/s at lag 0, {r['wind_err_at_lag_mps']:.2f} m/s at "
                             f"its best lag {r['wind_best_lag_s']:.1f} s; last estimate N {r['wind_last'][0]:+.2f} "
                             f"E {r['wind_last'][1]:+.2f} m/s, true N {r['wind_true'][0]:+.2f} "
                             f"E {r['wind_true'][1]:+.2f} m/s")
                lines.append(f"  WIND after the shear halves (W0 7.8 -> {WIND_CHANGE['W0']:g} m/s over "
                             f"{WIND_CHANGE['over_s']:g} s, {WIND_CHANGE['at_s']:g} s after the release): 63 % of the "
                             f"change in {_s(r['wind_t63_s'])}, 90 % in {_s(r['wind_t90_s'])}; mean |error| "
                             f"{r['wind_err_before_change']:.2f} m/s before, {r['wind_err_after_change']:.2f} m/s from "
                             f"8 s after")
                lines.append(f"  WIND at the GUIDED start (after the 20 s tow into the wind): |error| "
                             f"{r['wind_err_at_guided']:.2f} m/s; last time above 0.5 m/s: "
                             f"{r['wind_converged_s']:.1f} s after the GUIDED start")
        r = layer_crossing(Path(tmp) / "layer", binary)
        lines.append(f"crossing the shear layer (released 14 m up into the wind, GUIDED wings level): the true wind "
                     f"fell from 90 % to 10 % of {r['W0']:.1f} m/s in {_s(r['cross_s'])} (z {r['z90']:.1f} -> "
                     f"{r['z10']:.1f} m); ArduPlane's WIND then still said {r['estimate_at_t10']:.2f} m/s; airspeed "
                     f"{r['V_before']:.1f} -> {r['V_min']:.1f} m/s through the layer; the sea at t = "
                     f"{r['ditched_at_s']} s")
    return lines


if __name__ == "__main__":
    for line in main():
        print(line)
