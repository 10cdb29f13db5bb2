"""Soaring through real ArduPlane (issue 11, items 4-5): the soaring controller flies ArduPlane SITL,
ArduPlane flies the JSON (JSBSim) albatross in the logistic shear of ``default`` (W0 7.8, layer at 5 m).

Four flights of ``duration`` (300 s) by ``python -m sitl run``:

1. ``arduplane-json-soar``: preset soar-real-sensors with the pitch setpoint (``setpoint.pitch``: the
   companion holds the CL schedule by commanding pitch, roll and pitch bits of SET_ATTITUDE_TARGET);
2. the same with the option off (roll only: TECS flies pitch for AIRSPEED_CRUISE 16 m/s);
3. our own bridge (its own bank and CL loops, the CL schedule on) from the state in which the
   companion takes the glider over on ArduPlane (about 12 m up, 16 m/s, heading North: the tow
   is 18 m up, and ArduPlane flies the ~5 s from the release to the companion's first setpoint);
4. ``arduplane-json-soar-loiter``: flight 1 with the loiter law (preset soar-loiter-real-sensors, a
   loop always turning left; ArduPlane's roll limit raised to 85 deg for its 82 deg of bank).

Reported: time aloft (from the companion's start to the physics' ditch), the least-squares energy
slope over that time (report.json), the mean energy change per soaring cycle; for the ArduPlane
flights the flown CL (the bridge's truth record) against the CL schedule (CL 1.5 up to 18.75 m/s,
then 1.5 - 0.1473 (V - 18.75), at least 0.427) from 2 s after the companion's first setpoint to
the ditch, and (flight 1) ArduPlane's pitch against the pitch setpoint and what the companion's
zero-sideslip geometry costs: the alpha it gives from the physics' own pitch, roll and path angle
against the physics' alpha, and the mean sideslip.

Skips (one line) without an ArduPlane binary ($ARDUPLANE_BINARY or ../shared/ardupilot/).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "sitl" / "scenarios" / "arduplane-json-soar.yaml"
LOITER = ROOT / "sitl" / "scenarios" / "arduplane-json-soar-loiter.yaml"
DEFAULT = ROOT / "sitl" / "scenarios" / "default.yaml"
TAKEOVER = {"x": 0.0, "y": 0.0, "z": 12.0, "V": 16.0, "gamma": 0.0, "psi": math.pi / 2}


def _binary() -> str | None:
    from benchmarks.bench_arduplane_json import _binary as find

    return find()


def run(scenario: dict, out: Path, duration: float, binary: str | None) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "scenario.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    env = dict(os.environ)
    if binary:
        env["ARDUPLANE_BINARY"] = binary
    subprocess.run([sys.executable, "-m", "sitl", "run", str(path), "--no-figures", "--duration", f"{duration:g}",
                    "--out", str(out / "run")], cwd=ROOT, env=env, capture_output=True, timeout=60 + 10 * duration)
    return json.loads((out / "run" / "report.json").read_text())


def analyse(report: dict, run_dir: Path) -> dict:
    from companion.pitch import PitchSetpoint
    from sitl.run.arduplane_check import read_messages
    from sitl.run.arduplane_json import cl_tracking, pitch_tracking, read_truth, zero_sideslip_alpha_error

    m = report["metrics"]
    msgs = read_messages(run_dir / "flight.tlog", ("SET_ATTITUDE_TARGET", "ATTITUDE"))
    t_start = next(x.time_boot_ms / 1000.0 for x in msgs if x.get_type() == "SET_ATTITUDE_TARGET")
    t_end = t_start + m["aloft_s"]
    # the cycles closed before the ditch (after it ArduPlane's EKF drifts over a frozen physics)
    de = [float(line.split("de=")[1].split("m")[0]) for line in (run_dir / "companion.log").read_text().splitlines()
          if line.startswith("cycle ") and "de=" in line and float(line.split("t=")[1].split("s")[0]) <= t_end]
    out = {"aloft_s": m["aloft_s"], "slope": m["energy_slope_mps"], "cycles": len(de),
           "de_cycle": sum(de) / len(de) if de else math.nan}
    truth_csv = run_dir / "truth.csv"
    if truth_csv.exists():
        truth = read_truth(truth_csv)
        schedule = PitchSetpoint(1.5, 5.5, math.radians(-4.687), -1.0, 1.0, (0.1473, 18.7475, 0.4268))
        out["CL"] = cl_tracking(truth, schedule.CL_target, t_start + 2.0, t_end)
        out["pitch_err_deg"] = math.degrees(pitch_tracking(msgs, t_start + 2.0, t_end))
        out["pitch_bias_deg"] = math.degrees(pitch_tracking(msgs, t_start + 2.0, t_end, signed=True))
        alpha_err, beta = zero_sideslip_alpha_error(truth, t_start + 2.0, t_end)
        out["alpha_geometry_deg"], out["beta_deg"] = math.degrees(alpha_err), math.degrees(beta)
    return out


def main(duration: float = 300.0) -> list[str]:
    binary = _binary()
    if binary is None:
        return ["skipped: no ArduPlane binary ($ARDUPLANE_BINARY or ../shared/ardupilot/arduplane)"]
    with_pitch = yaml.safe_load(SCENARIO.read_text())
    without = json.loads(json.dumps(with_pitch))
    without["companion"]["config"]["setpoint"] = {"pitch": {"enabled": False}}
    bridge = yaml.safe_load(DEFAULT.read_text())
    bridge["initial"] = dict(TAKEOVER)
    bridge["companion"] = {"preset": "soar-real-sensors"}
    loiter = yaml.safe_load(LOITER.read_text())
    lines = []
    with tempfile.TemporaryDirectory(prefix="bench_ap_soar_") as tmp:
        for name, scenario in (("ArduPlane, pitch setpoint", with_pitch), ("ArduPlane, roll only (TECS)", without),
                               ("our bridge from the take-over state", bridge),
                               ("ArduPlane, loiter law, pitch setpoint", loiter)):
            out = Path(tmp) / name.split(",")[0].replace(" ", "_") / str(len(lines))  # one folder per flight
            r = analyse(run(scenario, out, duration, binary), out / "run")
            line = (f"{name}: aloft {r['aloft_s']:.1f} of {duration:g} s, energy slope {r['slope']:+.3f} m/s, "
                    f"{r['cycles']} cycles, mean de per cycle {r['de_cycle']:+.2f} m")
            if "CL" in r:
                c = r["CL"]
                line += (f"; CL flown - schedule: mean {c['bias']:+.2f}, mean |.| {c['mean_abs']:.2f}, within 0.2: "
                         f"{100 * c['within_0.2']:.0f} %, CL mean {c['CL_mean']:.2f}")
                if scenario is with_pitch or scenario is loiter:
                    line += (f"; pitch - setpoint: mean {r['pitch_bias_deg']:+.1f}, mean |.| {r['pitch_err_deg']:.1f} deg; "
                             f"alpha without sideslip from the true attitude - true alpha: mean "
                             f"{r['alpha_geometry_deg']:+.1f} deg, mean |beta| {r['beta_deg']:.1f} deg")
            lines.append(line)
    return lines


if __name__ == "__main__":
    print("\n".join(main(float(sys.argv[1]) if len(sys.argv) > 1 else 300.0)))
