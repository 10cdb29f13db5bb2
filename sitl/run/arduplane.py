"""ArduPlane SITL as the vehicle of a headless run: where it is, how it starts, how it takes off.

The binary and its parameter file are not part of the project: they come from the
scenario (``vehicle.binary``, ``vehicle.defaults``) or from the environment
(``ARDUPLANE_BINARY``, ``ARDUPLANE_DEFAULTS``). ``sitl run`` starts the binary in a fresh
working directory of the run's output folder, takes the built-in ``plane`` model into the
air from a ground-station link on SERIAL0 (ARMING_CHECK 0, TAKEOFF mode, arm, climb), and
then lets the companion fly it on SERIAL1. The ground-station link stays open and records
its own tlog (``gcs.tlog``), which also covers the seconds after the companion has gone
(ArduPlane's 3 s GUIDED attitude timeout). ArduPlane is stopped with SIGKILL, by its
process id, as its README advises.

With ``vehicle.model: json`` ArduPlane flies the project's JSBSim albatross instead, through
ArduPilot's JSON backend and the bridge's ``--json`` mode (``sitl.run.arduplane_json``: no
take-off, a tow and a release).

The pure parts (resolving the configuration, choosing the instance, the command line)
are functions; ``bring_up`` and ``GcsRecorder`` are the thin shell over pymavlink.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from companion.schema import ConfigError, Field

BINARY_ENV = "ARDUPLANE_BINARY"
DEFAULTS_ENV = "ARDUPLANE_DEFAULTS"
#: The project's own overrides, loaded after the model's defaults file.
OVERRIDES_PARM = Path(__file__).resolve().parent.parent / "arduplane" / "companion.parm"
#: ArduPlane's parameters for the JSBSim albatross on the JSON backend (model json).
ALBATROSS_PARM = Path(__file__).resolve().parent.parent / "arduplane" / "albatross.parm"
GCS_TLOG = "gcs.tlog"
AIRBORNE = "arduplane: airborne"

VEHICLE_SCHEMA = {
    "kind": Field(str, default="bridge", choices=("bridge", "arduplane"),
                  doc="bridge: our own ArduPlane-like bridge; arduplane: ArduPilot's SITL binary"),
    "model": Field(str, default="plane", choices=("plane", "json"),
                   doc="ArduPlane SITL physics: its built-in plane, or json: the project's JSBSim albatross in "
                       "the shear through ArduPilot's JSON backend (sitl/bridge/json_loop.py)"),
    "binary": Field(str, default=None, doc=f"path to the arduplane binary (else ${BINARY_ENV})"),
    "defaults": Field(str, default=None,
                      doc=f"the model's parameter file, e.g. plane.parm (else ${DEFAULTS_ENV}, else "
                          "plane.parm next to the binary)"),
    "speedup": Field(float, default=1.0, minimum=0.1, maximum=1000.0,
                     doc="ArduPlane's --speedup (json: a ceiling; the lockstep pair runs as fast as it computes)"),
    "tow_s": Field(float, default=60.0, minimum=1.0,
                   doc="json: longest tow before the release (sitl run releases once the EKF uses GPS)"),
    "takeoff_alt_m": Field(float, default=40.0, minimum=5.0,
                           doc="height the take-off climbs through before the companion gets the plane"),
    "after_s": Field(float, default=5.0, minimum=0.0,
                     doc="simulated seconds the ground station keeps recording after the companion stops"),
    "bring_up_timeout_s": Field(float, default=90.0, minimum=1.0,
                                doc="wall time allowed for boot, GPS/EKF, arming and the climb"),
    "release_mode": Field(str, default="GUIDED", check=lambda v: _plane_mode(v),
                          doc="json: the mode ArduPlane flies from the release until the companion takes GUIDED "
                              "(GUIDED: at once, as before; LOITER, FBWA, CIRCLE, RTL: ArduPlane's own flight, "
                              "the companion's link.guided_below_m says when it takes over)"),
    "sensors": Field(str, default="ideal", choices=("ideal", "realistic"),
                     doc="json: ideal (SITL's defaults, no IMU noise), or realistic: sitl/arduplane/sensors.parm "
                         "(biases, baro, airspeed and GPS noise of a small autopilot) and white noise on the "
                         "JSON answers' IMU (REALISTIC_IMU_NOISE)"),
    "watchdog": {
        "enabled": Field(bool, default=False,
                         doc="json: install sitl/arduplane/scripts/companion_watchdog.lua (SCR_ENABLE 1): when the "
                             "companion's setpoints stop in GUIDED, ArduPlane switches to watchdog.mode"),
        "timeout_s": Field(float, default=0.3, minimum=0.05, maximum=3.0,
                           doc="the gap in SET_ATTITUDE_TARGET that trips it (CWD_TIMEOUT)"),
        "mode": Field(str, default="FBWA", check=lambda v: _plane_mode(v),
                      doc="the mode it switches to (CWD_MODE; FBWA: wings level)"),
        "resume": Field(int, default=5, minimum=1, maximum=1000,
                        doc="setpoints in a row after which it hands back to GUIDED (CWD_RESUME)"),
    },
    "params": Field(dict, default=None,
                    doc="json: ArduPlane parameters (NAME: number) set over the ground-station link on the tow, "
                        "each confirmed by its PARAM_VALUE, before the release"),
}


def _plane_mode(value: str) -> str | None:
    from pymavlink import mavutil

    modes = mavutil.mode_mapping_byname(mavutil.mavlink.MAV_TYPE_FIXED_WING)
    return None if value.upper() in modes else f"unknown ArduPlane mode {value!r}; modes: {', '.join(modes)}"


def plane_mode_number(name: str) -> int:
    from pymavlink import mavutil

    return mavutil.mode_mapping_byname(mavutil.mavlink.MAV_TYPE_FIXED_WING)[name.upper()]


#: ArduPlane SITL's sensors as a small autopilot's (``vehicle.sensors: realistic``) ...
SENSORS_PARM = Path(__file__).resolve().parent.parent / "arduplane" / "sensors.parm"
#: ... and the IMU's white noise, which the JSON answers carry (ArduPilot's SIM_ACC*_RND and
#: SIM_GYR*_RND need a throttle; docs/arduplane.md, "ArduPlane's own sensors")
REALISTIC_IMU_NOISE = {"accel_mps2": 0.5, "gyro_dps": 0.5}

#: The project's Lua watchdog on the autopilot (docs/arduplane.md, "A watchdog on the autopilot").
WATCHDOG_LUA = Path(__file__).resolve().parent.parent / "arduplane" / "scripts" / "companion_watchdog.lua"


def watchdog_params(watchdog: dict[str, Any]) -> dict[str, float]:
    """The CWD_ parameters of ``vehicle.watchdog`` (set on the tow, once the script has made them)."""
    return {"CWD_ENABLE": 1.0, "CWD_TIMEOUT": float(watchdog["timeout_s"]),
            "CWD_MODE": float(plane_mode_number(watchdog["mode"])), "CWD_RESUME": float(watchdog["resume"])}


def install_watchdog(workdir: Path) -> Path:
    """Put the script where SITL loads it (``scripts/`` under its working directory) and a parameter
    file that enables scripting; the file's path, for ``--defaults``."""
    import shutil

    scripts = workdir / "scripts"
    scripts.mkdir(parents=True, exist_ok=True)
    shutil.copy(WATCHDOG_LUA, scripts / WATCHDOG_LUA.name)
    parm = workdir / "scripting.parm"
    parm.write_text("# written by sitl run: Lua scripting for the companion watchdog\nSCR_ENABLE 1\n")
    return parm


def check_params(params: Any, source: str | None = None) -> dict[str, float]:
    """``vehicle.params`` as NAME -> float (ArduPilot's names: upper case, at most 16 characters)."""
    out: dict[str, float] = {}
    for name, value in (params or {}).items():
        key = f"vehicle.params.{name}"
        if not (isinstance(name, str) and 0 < len(name) <= 16 and name == name.upper()
                and name.replace("_", "").isalnum()):
            raise ConfigError(key, "not an ArduPilot parameter name (upper case, at most 16 characters)", source)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(key, f"expected a number, got {value!r}", source)
        out[name] = float(value)
    return out


class NotConfigured(ConfigError):
    """No ArduPlane binary is configured (a test skips on this)."""


@dataclass(frozen=True)
class ArduPlaneSetup:
    binary: Path
    defaults: tuple[Path, ...]
    model: str
    speedup: float


def resolve_setup(vehicle: dict[str, Any], environ: dict[str, str] | None = None) -> ArduPlaneSetup:
    """Binary and parameter files from the scenario's keys, else the environment; checked to exist."""
    env = os.environ if environ is None else environ
    raw = vehicle.get("binary") or env.get(BINARY_ENV)
    if not raw:
        raise NotConfigured("vehicle.binary", f"no ArduPlane binary: give vehicle.binary or set ${BINARY_ENV}")
    binary = Path(raw).expanduser()
    if not (binary.is_file() and os.access(binary, os.X_OK)):
        raise NotConfigured("vehicle.binary", f"{binary} is not an executable file")
    if vehicle["model"] == "json":  # the project's own albatross file, not $ARDUPLANE_DEFAULTS (plane.parm)
        raw_defaults = vehicle.get("defaults") or str(ALBATROSS_PARM)
    else:
        raw_defaults = vehicle.get("defaults") or env.get(DEFAULTS_ENV)
    defaults = Path(raw_defaults).expanduser() if raw_defaults else binary.with_name(f"{vehicle['model']}.parm")
    if not defaults.is_file():
        raise NotConfigured("vehicle.defaults", f"no parameter file {defaults} (give vehicle.defaults or "
                                                f"${DEFAULTS_ENV})")
    return ArduPlaneSetup(binary.resolve(), (defaults.resolve(), OVERRIDES_PARM), vehicle["model"],
                          float(vehicle["speedup"]))


def ports(instance: int) -> dict[str, int]:
    """ArduPlane's TCP ports for ``-I instance``: SERIAL0 (ground station) and SERIAL1 (companion)."""
    return {"gcs": 5760 + 10 * instance, "companion": 5762 + 10 * instance,
            "serial2": 5763 + 10 * instance, "json": 9002 + 10 * instance}


def _free(port: int, kind: int) -> bool:
    with socket.socket(socket.AF_INET, kind) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_instance(first: int = 0, last: int = 60, start: int | None = None) -> int:
    """An ``-I`` whose ports are free now (other runs may use theirs); starts at a pid-based guess."""
    span = last - first + 1
    start = (os.getpid() % span) if start is None else start
    for k in range(span):
        i = first + (start + k) % span
        p = ports(i)
        if all(_free(p[n], socket.SOCK_STREAM) for n in ("gcs", "companion", "serial2")) and \
                _free(p["json"], socket.SOCK_DGRAM):
            return i
    raise RuntimeError(f"no free ArduPlane instance in -I {first}..{last}")


class InstanceClaim:
    """An ``-I`` this process holds (an flock on a file per instance in the temporary directory) and
    whose ports were free when claimed: parallel runs (a campaign's worker processes) never pick the
    same instance in the moment between one's port check and its ArduPlane binding them."""

    def __init__(self, first: int = 0, last: int = 60) -> None:
        import fcntl
        import tempfile

        span = last - first + 1
        start = (os.getpid() * 7919) % span
        for k in range(span):
            i = first + (start + k) % span
            lock = open(Path(tempfile.gettempdir()) / f"es-soaring-arduplane-I{i}.lock", "w")
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                lock.close()
                continue
            try:
                if free_instance(i, i, 0) == i:
                    self.instance, self._lock = i, lock
                    return
            except RuntimeError:
                pass
            lock.close()
        raise RuntimeError(f"no free ArduPlane instance in -I {first}..{last}")

    def release(self) -> None:
        if self._lock is not None:
            self._lock.close()  # closing the file drops the lock
            self._lock = None


def argv(setup: ArduPlaneSetup, instance: int) -> list[str]:
    return [str(setup.binary), "--model", setup.model, "--speedup", f"{setup.speedup:g}",
            "--defaults", ",".join(str(p) for p in setup.defaults), "-I", str(instance)]


def connect_tcp(port: int, timeout_s: float, should_stop: Callable[[], bool] = lambda: False) -> Any:
    """A pymavlink connection to ArduPlane's TCP port, retried until it listens."""
    from companion.link import mavutil  # MAVLink 2, ardupilotmega

    deadline = time.monotonic() + timeout_s
    while True:
        with socket.socket() as probe:
            probe.settimeout(0.5)
            if probe.connect_ex(("127.0.0.1", port)) == 0:
                break
        if time.monotonic() > deadline or should_stop():
            raise TimeoutError(f"ArduPlane did not listen on tcp {port} within {timeout_s:g} s")
        time.sleep(0.2)
    return mavutil.mavlink_connection(f"tcp:127.0.0.1:{port}", source_system=255, source_component=190,
                                      autoreconnect=False)


class GcsRecorder(threading.Thread):
    """Reads the ground-station link all the time: writes gcs.tlog, keeps the latest of each message."""

    def __init__(self, conn: Any, tlog: Path) -> None:
        super().__init__(daemon=True)
        self.conn = conn
        self.tlog = open(tlog, "wb")
        self.latest: dict[str, Any] = {}
        self.vehicle_ms = 0
        self.statustext: list[str] = []
        self.params: dict[str, float] = {}  # PARAM_VALUEs seen
        self._halt = threading.Event()
        self.lock = threading.Lock()

    def run(self) -> None:
        while not self._halt.is_set():
            try:
                msg = self.conn.recv_match(blocking=True, timeout=0.1)
            except Exception:  # the link closed under us (ArduPlane killed)
                break
            if msg is None or msg.get_type() == "BAD_DATA":
                continue
            stamp = int(time.time() * 1e6)
            with self.lock:
                self.tlog.write(stamp.to_bytes(8, "big") + msg.get_msgbuf())
                self.latest[msg.get_type()] = msg
                if hasattr(msg, "time_boot_ms"):
                    self.vehicle_ms = max(self.vehicle_ms, msg.time_boot_ms)
                if msg.get_type() == "STATUSTEXT":
                    self.statustext.append(msg.text)
                elif msg.get_type() == "PARAM_VALUE":
                    self.params[msg.param_id] = msg.param_value

    def get(self, kind: str) -> Any:
        with self.lock:
            return self.latest.get(kind)

    def stop(self) -> None:
        self._halt.set()
        self.join(2.0)
        self.tlog.close()


def bring_up(conn: Any, recorder: GcsRecorder, takeoff_alt_m: float, timeout_s: float,
             log: Callable[[str], None], should_stop: Callable[[], bool] = lambda: False) -> float:
    """Streams on the GCS link, TAKEOFF mode, arm (retried until the EKF accepts), climb; returns the wall time."""
    from companion.link import mavlink, mavutil

    started = time.monotonic()
    deadline = started + timeout_s
    while recorder.get("HEARTBEAT") is None:
        _check(deadline, should_stop, "no HEARTBEAT on the ground-station link")
        time.sleep(0.1)
    hb = recorder.get("HEARTBEAT")
    sysid, compid = hb.get_srcSystem(), hb.get_srcComponent()
    for stream, rate in ((mavlink.MAV_DATA_STREAM_ALL, 10),):
        conn.mav.request_data_stream_send(sysid, compid, stream, rate, 1)
    takeoff = mavutil.mode_mapping_byname(mavlink.MAV_TYPE_FIXED_WING)["TAKEOFF"]
    next_try = 0.0
    while True:
        _check(deadline, should_stop, "ArduPlane did not arm (GPS/EKF not ready?); last text: "
               + " | ".join(recorder.statustext[-3:]))
        hb = recorder.get("HEARTBEAT")
        if hb is not None and hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED and hb.custom_mode == takeoff:
            break
        if time.monotonic() >= next_try:
            next_try = time.monotonic() + 1.0
            conn.mav.command_long_send(sysid, compid, mavlink.MAV_CMD_DO_SET_MODE, 0,
                                       mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, takeoff, 0, 0, 0, 0, 0)
            conn.mav.command_long_send(sysid, compid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                                       1, 0, 0, 0, 0, 0, 0)
        time.sleep(0.1)
    log(f"arduplane: armed in TAKEOFF after {time.monotonic() - started:.1f} s")
    while True:
        _check(deadline, should_stop, f"ArduPlane did not climb to {takeoff_alt_m:g} m")
        pos = recorder.get("GLOBAL_POSITION_INT")
        if pos is not None and pos.relative_alt / 1000.0 >= takeoff_alt_m:
            break
        time.sleep(0.1)
    wall = time.monotonic() - started
    log(f"{AIRBORNE} at {pos.relative_alt / 1000.0:.1f} m after {wall:.1f} s "
        f"(vehicle t = {recorder.vehicle_ms / 1000.0:.1f} s)")
    return wall


def _check(deadline: float, should_stop: Callable[[], bool], what: str) -> None:
    if should_stop():
        raise KeyboardInterrupt
    if time.monotonic() > deadline:
        raise TimeoutError(what)
