"""Real ArduPlane flying the JSBSim albatross through ArduPilot's JSON backend: start, bring-up, measures.

The pair is two processes in lockstep: ``python -m sitl bridge --json`` (the physics,
``sitl.bridge.json_loop``) and ``arduplane --model JSON:127.0.0.1`` with the project's
``sitl/arduplane/albatross.parm`` then ``companion.parm``. ArduPlane's home is at sea
level at the bridge config's ``home`` (``--home LAT,LON,0,HDG``), so its altitude is the
glider's height above the sea.

Bring-up (``bring_up_json``): the glider boots on its tow (straight and level, FBWA holds
the wings level), the ground station arms it (ARMING_CHECK 0) and waits until the EKF
uses GPS, then releases the glider (SIGUSR1 to the bridge) and switches to GUIDED. No
take-off: it starts in the air.

The measures are pure functions over series: the 10-90 % rise time of a step, the time
offset between ArduPlane's clock and the physics' and the attitude error at that
offset, the WIND estimate against the true wind.
"""

from __future__ import annotations

import csv
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from sitl.run import arduplane as ap

ALBATROSS_PARM = ap.ALBATROSS_PARM
RELEASED = "arduplane: released"
GUIDED = 15
FBWA = 5


def argv_json(setup: ap.ArduPlaneSetup, instance: int, home_lat: float, home_lon: float,
              heading_deg: float = 0.0) -> list[str]:
    """ArduPlane against an external physics on 127.0.0.1, home at sea level."""
    return [str(setup.binary), "--model", "JSON:127.0.0.1", "--speedup", f"{setup.speedup:g}",
            "--home", f"{home_lat:.7f},{home_lon:.7f},0,{heading_deg % 360:.0f}",
            "--defaults", ",".join(str(p) for p in setup.defaults), "-I", str(instance)]


def bridge_argv(config_path: Path, instance: int, wind: str = "logistic", record: Path | None = None,
                python: str = sys.executable) -> list[str]:
    out = [python, "-m", "sitl", "bridge", "--json", "--plant", "jsbsim", "--wind", wind, "--config",
           str(config_path), "--instance", str(instance)]
    return out + (["--record", str(record)] if record is not None else [])


def heading_deg(psi: float) -> float:
    """The paper's psi (from East, counter-clockwise, rad) as a compass heading (deg)."""
    return math.degrees(math.pi / 2 - psi) % 360.0


def bring_up_json(conn: Any, recorder: ap.GcsRecorder, release: Callable[[], None], timeout_s: float,
                  log: Callable[[str], None], home: tuple[float, float], should_stop: Callable[[], bool] = lambda: False,
                  mode: int = GUIDED, params: dict[str, float] | None = None) -> float:
    """Arm on the tow, wait for the EKF's GPS, put home at sea level, set ``params`` (each until its
    PARAM_VALUE says so), release, switch to ``mode``; the wall time it took.

    ArduPlane sets its home where the first GPS fix finds the vehicle: here 30 m up on the tow.
    ``home`` (lat, lon deg) at altitude 0 makes its relative altitude the height above the sea.
    """
    from companion.link import mavlink

    started = time.monotonic()
    deadline = started + timeout_s
    while recorder.get("HEARTBEAT") is None:
        ap._check(deadline, should_stop, "no HEARTBEAT on the ground-station link")
        time.sleep(0.05)
    hb = recorder.get("HEARTBEAT")
    sysid, compid = hb.get_srcSystem(), hb.get_srcComponent()
    conn.mav.request_data_stream_send(sysid, compid, mavlink.MAV_DATA_STREAM_ALL, 10, 1)
    next_try = 0.0
    while True:
        ap._check(deadline, should_stop, "ArduPlane did not arm on the tow; last text: "
                  + " | ".join(recorder.statustext[-3:]))
        hb = recorder.get("HEARTBEAT")
        if hb is not None and hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED:
            break
        if time.monotonic() >= next_try:
            next_try = time.monotonic() + 0.5
            conn.mav.command_long_send(sysid, compid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                                       1, 0, 0, 0, 0, 0, 0)
        time.sleep(0.05)
    log(f"arduplane: armed on the tow after {time.monotonic() - started:.1f} s")
    while not any("is using GPS" in text for text in recorder.statustext):
        ap._check(deadline, should_stop, "ArduPlane's EKF did not start using GPS; last text: "
                  + " | ".join(recorder.statustext[-3:]))
        time.sleep(0.05)
    next_try = 0.0
    while True:
        ap._check(deadline, should_stop, "ArduPlane did not take its home at sea level")
        pos = recorder.get("GLOBAL_POSITION_INT")
        if pos is not None and pos.lat != 0 and abs(pos.alt - pos.relative_alt) < 500:  # mm
            break
        if time.monotonic() >= next_try:
            next_try = time.monotonic() + 0.5
            conn.mav.command_long_send(sysid, compid, mavlink.MAV_CMD_DO_SET_HOME, 0, 0, 0, 0, 0,
                                       home[0], home[1], 0.0)
        time.sleep(0.05)
    log(f"arduplane: home at sea level, relative altitude {pos.relative_alt / 1000.0:.1f} m")
    if params:
        set_params(conn, recorder, sysid, compid, params, deadline, should_stop)
        log("arduplane: set " + ", ".join(f"{k} {v:g}" for k, v in params.items()))
    release()
    log(f"{RELEASED} at vehicle t = {recorder.vehicle_ms / 1000.0:.1f} s, {time.monotonic() - started:.1f} s "
        f"after start")
    next_try = 0.0
    while True:
        ap._check(deadline, should_stop, f"ArduPlane did not take mode {mode}")
        hb = recorder.get("HEARTBEAT")
        if hb is not None and hb.custom_mode == mode:
            break
        if time.monotonic() >= next_try:
            next_try = time.monotonic() + 0.5
            conn.mav.command_long_send(sysid, compid, mavlink.MAV_CMD_DO_SET_MODE, 0,
                                       mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, mode, 0, 0, 0, 0, 0)
        time.sleep(0.05)
    wall = time.monotonic() - started
    log(f"{ap.AIRBORNE} (JSON albatross) in mode {mode} after {wall:.1f} s (vehicle t = "
        f"{recorder.vehicle_ms / 1000.0:.1f} s)")
    return wall


def set_params(conn: Any, recorder: ap.GcsRecorder, sysid: int, compid: int, params: dict[str, float],
               deadline: float, should_stop: Callable[[], bool] = lambda: False) -> None:
    """PARAM_SET each, re-sent every 0.5 s until ArduPlane's PARAM_VALUE echoes the value."""
    from companion.link import mavlink

    pending = dict(params)
    next_try = 0.0
    while pending:
        ap._check(deadline, should_stop, f"ArduPlane did not confirm the parameters {', '.join(pending)}")
        if time.monotonic() >= next_try:
            next_try = time.monotonic() + 0.5
            for name, value in pending.items():
                conn.mav.param_set_send(sysid, compid, name.encode(), value, mavlink.MAV_PARAM_TYPE_REAL32)
        time.sleep(0.05)
        for name in list(pending):
            got = recorder.params.get(name)
            if got is not None and abs(got - pending[name]) <= 1e-4 * max(1.0, abs(pending[name])):
                del pending[name]


@dataclass
class Pair:
    """ArduPlane + the JSON bridge as two child processes, and the ground-station link (a test's or bench's)."""

    workdir: Path
    bridge_config: dict[str, Any]
    speedup: float = 100.0
    binary: str | None = None
    wind: str = "logistic"
    instance: int = field(default_factory=ap.free_instance)
    procs: dict[str, subprocess.Popen] = field(default_factory=dict)
    conn: Any = None
    recorder: ap.GcsRecorder | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def truth_csv(self) -> Path:
        return self.workdir / "truth.csv"

    def start(self, timeout_s: float = 60.0, mode: int = GUIDED) -> float:
        import yaml

        self.workdir.mkdir(parents=True, exist_ok=True)
        apdir = self.workdir / "arduplane"
        apdir.mkdir(exist_ok=True)
        for stale in ("eeprom.bin",):
            (apdir / stale).unlink(missing_ok=True)
        cfg_path = self.workdir / "bridge.yaml"
        cfg_path.write_text(yaml.safe_dump(self.bridge_config, sort_keys=False))
        from sitl.bridge.config import load_config

        config = load_config(cfg_path, "jsbsim", self.wind)
        setup = ap.resolve_setup({"kind": "arduplane", "model": "json", "binary": self.binary, "defaults": None,
                                  "speedup": self.speedup})
        port = ap.ports(self.instance)
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        root = Path(__file__).resolve().parents[2]
        self.procs["bridge"] = subprocess.Popen(
            bridge_argv(cfg_path, self.instance, self.wind, self.truth_csv), cwd=root, env=env,
            stdout=open(self.workdir / "bridge.log", "wb"), stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        self.procs["arduplane"] = subprocess.Popen(
            argv_json(setup, self.instance, config["home"]["lat_deg"], config["home"]["lon_deg"],
                      heading_deg(config["initial"]["psi"])), cwd=apdir,
            stdout=open(self.workdir / "arduplane.log", "wb"), stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        self.conn = ap.connect_tcp(port["gcs"], timeout_s)
        self.recorder = ap.GcsRecorder(self.conn, self.workdir / ap.GCS_TLOG)
        self.recorder.start()
        return bring_up_json(self.conn, self.recorder, self.release, timeout_s, self.notes.append,
                             (config["home"]["lat_deg"], config["home"]["lon_deg"]), should_stop=lambda: any(p.poll() is not None for p in self.procs.values()), mode=mode)

    def release(self) -> None:
        self.procs["bridge"].send_signal(signal.SIGUSR1)

    def stop(self) -> str:
        """End both (SIGTERM the bridge, SIGKILL ArduPlane); the bridge's summary line."""
        if self.recorder is not None:
            self.recorder.stop()
            self.recorder = None
        bridge = self.procs.get("bridge")
        if bridge is not None and bridge.poll() is None:
            bridge.send_signal(signal.SIGTERM)
        arduplane = self.procs.get("arduplane")
        if arduplane is not None and arduplane.poll() is None:
            arduplane.kill()
            arduplane.wait()
        if bridge is not None:
            try:
                bridge.wait(10)
            except subprocess.TimeoutExpired:
                bridge.kill()
                bridge.wait()
        if self.recorder is not None:
            self.recorder.stop()
        if self.conn is not None:
            self.conn.close()
        log = (self.workdir / "bridge.log").read_text(errors="replace") if (self.workdir / "bridge.log").exists() \
            else ""
        return next((line for line in log.splitlines() if line.startswith("bridge summary:")), "")

    def send_roll(self, roll_rad: float) -> None:
        """A roll-only SET_ATTITUDE_TARGET (type_mask 0b11000110: ArduPlane takes roll, flies pitch by TECS)."""
        hb = self.recorder.get("HEARTBEAT")
        q = (math.cos(roll_rad / 2), math.sin(roll_rad / 2), 0.0, 0.0)
        self.conn.mav.set_attitude_target_send(self.recorder.vehicle_ms, hb.get_srcSystem(), hb.get_srcComponent(),
                                               0b11000110, q, 0.0, 0.0, 0.0, 0.0)

    def send_roll_pitch(self, roll_rad: float, pitch_rad: float) -> None:
        """A roll-and-pitch SET_ATTITUDE_TARGET, as the companion's ``setpoint.pitch`` sends it
        (``companion.link.ROLL_PITCH_TYPE_MASK``: ArduPlane takes both, TECS no longer flies pitch)."""
        from companion.link import ROLL_PITCH_TYPE_MASK
        from companion.telemetry import roll_pitch_quaternion

        hb = self.recorder.get("HEARTBEAT")
        self.conn.mav.set_attitude_target_send(self.recorder.vehicle_ms, hb.get_srcSystem(), hb.get_srcComponent(),
                                               ROLL_PITCH_TYPE_MASK, roll_pitch_quaternion(roll_rad, pitch_rad),
                                               0.0, 0.0, 0.0, 0.0)

    def wait_vehicle_s(self, seconds: float, every: Callable[[], None] | None = None, period_s: float = 0.04,
                       wall_timeout_s: float = 60.0) -> None:
        """Let ``seconds`` of vehicle time pass, calling ``every`` each ``period_s`` of vehicle time."""
        end = self.recorder.vehicle_ms + seconds * 1000.0
        next_call = self.recorder.vehicle_ms
        deadline = time.monotonic() + wall_timeout_s
        while self.recorder.vehicle_ms < end:
            if time.monotonic() > deadline:
                raise TimeoutError(f"vehicle time did not advance {seconds:g} s within {wall_timeout_s:g} s")
            if every is not None and self.recorder.vehicle_ms >= next_call:
                every()
                next_call = self.recorder.vehicle_ms + period_s * 1000.0
            time.sleep(0.002)


# ---- measures (pure) -------------------------------------------------------------------------------
def read_truth(path: Path) -> dict[str, list[float]]:
    """The bridge's ``--record`` CSV as columns of floats."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0].keys() if rows else ())}


def interp(t: Sequence[float], y: Sequence[float], at: float) -> float:
    """Linear interpolation of a sampled series (held at the ends)."""
    import bisect

    i = bisect.bisect_left(t, at)
    if i <= 0:
        return y[0]
    if i >= len(t):
        return y[-1]
    t0, t1 = t[i - 1], t[i]
    return y[i - 1] + (y[i] - y[i - 1]) * (at - t0) / (t1 - t0) if t1 > t0 else y[i]


def rise_time(t: Sequence[float], y: Sequence[float], t_step: float, y0: float, y1: float,
              low: float = 0.1, high: float = 0.9) -> float | None:
    """10-90 % rise time (s) of a step from y0 to y1 commanded at t_step (None: never reached 90 %)."""
    lo, hi = y0 + low * (y1 - y0), y0 + high * (y1 - y0)
    sign = 1.0 if y1 >= y0 else -1.0
    t_lo = next((ti for ti, yi in zip(t, y) if ti >= t_step and sign * (yi - lo) >= 0), None)
    t_hi = next((ti for ti, yi in zip(t, y) if ti >= t_step and sign * (yi - hi) >= 0), None)
    return None if t_lo is None or t_hi is None else t_hi - t_lo


def clock_offset(vehicle_t: Sequence[float], vehicle_roll: Sequence[float], truth_t: Sequence[float],
                 truth_roll: Sequence[float], search_s: float = 60.0, step_s: float = 0.01) -> tuple[float, float]:
    """The offset o with physics time = vehicle time + o that best matches the rolls, and the
    mean |error| (rad) at it: ArduPlane's clock and the physics' differ by its boot time."""
    best = (0.0, math.inf)
    coarse = [k * 0.1 - search_s for k in range(int(2 * search_s / 0.1) + 1)]
    for grid in (coarse, None):
        if grid is None:
            o0 = best[0]
            grid = [o0 + k * step_s for k in range(-10, 11)]
        for o in grid:
            errs = [abs(interp(truth_t, truth_roll, tv + o) - rv) for tv, rv in zip(vehicle_t, vehicle_roll)
                    if truth_t[0] <= tv + o <= truth_t[-1]]
            if len(errs) > 0.8 * len(vehicle_t) and errs:
                e = sum(errs) / len(errs)
                if e < best[1]:
                    best = (o, e)
    return best


def wind_error(vehicle_t: Sequence[float], wind_n: Sequence[float], wind_e: Sequence[float],
               truth: dict[str, list[float]], offset: float, lag_s: float = 0.0) -> float:
    """Mean |estimated - true| horizontal wind vector (m/s), the estimate compared ``lag_s`` later."""
    errs = []
    for tv, n, e in zip(vehicle_t, wind_n, wind_e):
        at = tv + offset - lag_s
        if truth["t"][0] <= at <= truth["t"][-1]:
            errs.append(math.hypot(n - interp(truth["t"], truth["wind_north"], at),
                                   e - interp(truth["t"], truth["wind_east"], at)))
    return sum(errs) / len(errs) if errs else math.nan


def cl_tracking(truth: dict[str, list[float]], target: Callable[[float], float], t_from: float,
                t_to: float) -> dict[str, float]:
    """The flown CL (the physics' record) against ``target(V)`` over ``t_from <= t <= t_to`` (physics s):
    mean error (flown - target), mean |error|, the share of samples within 0.2, the mean CL flown."""
    errs, cls = [], []
    for t, V, CL, towing in zip(truth["t"], truth["V"], truth["CL"], truth["towing"]):
        if t_from <= t <= t_to and not towing:
            errs.append(CL - target(V))
            cls.append(CL)
    n = len(errs)
    if not n:
        return {"n": 0, "bias": math.nan, "mean_abs": math.nan, "within_0.2": math.nan, "CL_mean": math.nan}
    return {"n": n, "bias": sum(errs) / n, "mean_abs": sum(abs(e) for e in errs) / n,
            "within_0.2": sum(abs(e) <= 0.2 for e in errs) / n, "CL_mean": sum(cls) / n}


def pitch_tracking(messages: Sequence[Any], t_from: float, t_to: float, signed: bool = False) -> float:
    """Mean |ATTITUDE.pitch - the pitch of the latest SET_ATTITUDE_TARGET| (rad; ``signed``: the mean
    error) over the window (vehicle s; the companion's tlog: the setpoints sent, the telemetry read)."""
    sp = None
    errs = []
    for m in messages:
        if m.get_type() == "SET_ATTITUDE_TARGET":
            w, x, y, z = m.q
            sp = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
        elif m.get_type() == "ATTITUDE" and sp is not None and t_from <= m.time_boot_ms / 1000.0 <= t_to:
            errs.append(m.pitch - sp if signed else abs(m.pitch - sp))
    return sum(errs) / len(errs) if errs else math.nan


def alpha_from_attitude(pitch: float, roll: float, gamma: float) -> float:
    """The angle of attack that pitch, roll and the air-relative path angle give without sideslip
    (the inverse of ``companion.pitch.pitch_for_alpha``)."""
    c = math.cos(roll) * math.cos(pitch)
    return math.atan2(math.sin(pitch), c) - math.asin(max(-1.0, min(1.0, math.sin(gamma) / math.hypot(math.sin(pitch), c))))


def zero_sideslip_alpha_error(truth: dict[str, list[float]], t_from: float, t_to: float) -> tuple[float, float]:
    """Over the window: the mean of (alpha from the physics' own pitch, roll and path angle assuming no
    sideslip) - (the physics' alpha), rad, and the mean |sideslip| (rad): what the companion's
    geometry costs even with perfect pitch tracking and perfect measurements."""
    errs, betas = [], []
    for k, t in enumerate(truth["t"]):
        if t_from <= t <= t_to and not truth["towing"][k] and truth["V"][k] > 1.0:
            gamma = math.asin(max(-1.0, min(1.0, -truth["v_down"][k] / truth["V"][k])))
            errs.append(alpha_from_attitude(truth["pitch"][k], truth["roll"][k], gamma) - truth["alpha"][k])
            betas.append(abs(truth["beta"][k]))
    n = len(errs)
    return (sum(errs) / n, sum(betas) / n) if n else (math.nan, math.nan)


def truth_report(truth: dict[str, list[float]], pitch_cfg: dict[str, Any], t_from: float, t_to: float,
                 skip_s: float = 2.0) -> dict[str, Any]:
    """What the physics' record says of a companion's flight through ArduPlane (physics s; ArduPlane's
    clock is the physics'): the flown CL against the pitch setpoint's target (its CL, or the schedule,
    at the true airspeed), from ``skip_s`` after ``t_from`` (the hand-over's slew) to ``t_to``, and
    the sideslip (mean |beta|, its 95th percentile, deg). Empty without the pitch setpoint."""
    from companion.pitch import PitchSetpoint

    ditch = next((t for t, z, towing in zip(truth["t"], truth["z_m"], truth["towing"])
                  if t >= t_from and not towing and z <= 0.0), None)
    if ditch is not None:  # the physics answers its last state after the ditch
        t_to = min(t_to, ditch)
    out: dict[str, Any] = {"from_s": t_from + skip_s, "to_s": t_to, "ditched_at_s": ditch}
    heights = [z for t, z, towing in zip(truth["t"], truth["z_m"], truth["towing"])
               if t_from <= t <= t_to and not towing]
    if heights:  # the glider's true height (the criteria read ArduPlane's estimate, in the tlog)
        out["z_min_m"] = min(heights)
    betas = sorted(abs(b) for t, b, towing in zip(truth["t"], truth["beta"], truth["towing"])
                   if t_from + skip_s <= t <= t_to and not towing)
    if betas:
        out["beta_mean_abs_deg"] = math.degrees(sum(betas) / len(betas))
        out["beta_p95_deg"] = math.degrees(betas[int(0.95 * (len(betas) - 1))])
    pitch = PitchSetpoint.from_config(pitch_cfg)
    if pitch is not None:
        out["CL"] = cl_tracking(truth, pitch.CL_target, t_from + skip_s, t_to)
    return out
