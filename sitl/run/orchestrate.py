"""Run the bridge and the companion as two processes over UDP loopback, watch them, stop them.

The companion listens (``udpin``), the bridge sends to it (``udpout``); with MAVProxy in
the middle the bridge talks to MAVProxy's master port and MAVProxy forwards to the
companion, as in the field; with ``link_faults`` the relay (``python -m sitl relay``) sits
next to the companion: bridge -> [MAVProxy] -> [relay] -> companion. The companion's tlog
is followed while it grows: it gives the progress display and tells a hung companion
(tlog silent) from a hung bridge (vehicle time stuck). With ``companion_restart`` the
companion gets SIGKILL at a vehicle time and a new one is started against the same
vehicle, appending to the same tlog; that death is the plan, not the end of the run.
Every child is stopped with SIGTERM, then SIGKILL, whatever ends the run.
"""

from __future__ import annotations

import ctypes
import dataclasses
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import yaml

from sitl.run.scenario import Scenario
from sitl.run.tlog_tail import TlogTail

POLL_S = 0.02
TLOG_NAME = "flight.tlog"
#: The companion's summary (JSON, ``log.summary``), beside the tlog; the report reads it.
SUMMARY_NAME = "companion-summary.json"
ALIVE_AFTER_S = 0.5
"""A record this long after the vehicle's time last advanced shows the companion writing on
its own clock (its 1 Hz heartbeat), not finishing the burst of the step it was stopped in."""
BRIDGE_SUMMARY = "bridge summary:"


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 free right now (the kernel's pick)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bridge_config(scenario: Scenario) -> dict[str, Any]:
    """The bridge's config file for this scenario (merged over the bridge's defaults)."""
    from companion.schema import merge
    from sitl.bridge.config import STREAM_GROUPS

    i = scenario.initial
    base = {
        # Start in GUIDED: the first setpoint then counts whatever tick the companion's mode
        # request lands on, so a lockstep run is repeatable to the bit.
        "vehicle": {"initial_mode": "GUIDED"},
        "initial": {"x": i.x, "y": i.y, "z": i.z, "V": i.V, "gamma": i.gamma, "psi": i.psi},
        "wind": {scenario.wind_name: dict(scenario.wind_params)},
        # Every stream at the link rate from tick 0, the rates the companion will ask for:
        # otherwise the flight depends on which tick its requests land on.
        "telemetry": {"tick_rate_hz": scenario.link_rate_hz,
                      "stream_rates_hz": {g: round(scenario.link_rate_hz) for g in STREAM_GROUPS}},
        "lockstep": {"timeout_s": scenario.lockstep_timeout_s},
    }
    if scenario.link_faults is not None:
        from sitl.run.link_faults import lockstep_latency_s

        # a delayed link answers frame k with the setpoint of an earlier frame
        base["lockstep"]["latency_s"] = lockstep_latency_s(scenario.link_faults, 1.0 / scenario.link_rate_hz)
    return merge(merge(base, scenario.world), scenario.bridge_overrides)


def companion_config(scenario: Scenario) -> dict[str, Any]:
    """The companion's config file: the preset, the scenario's keys, and the link rate."""
    from companion.schema import merge

    data: dict[str, Any] = {"preset": scenario.companion_preset} if scenario.companion_preset else {}
    data = merge(data, scenario.companion_config)
    return merge(data, {"telemetry": {"rate_hz": scenario.link_rate_hz}})


@dataclass
class Child:
    """One process of the run: its role, command line, log file and Popen."""

    role: str
    argv: list[str]
    log_path: Path
    proc: subprocess.Popen | None = None
    _seen: int = 0
    listens_on: int | None = None  # a UDP port it binds: the next child starts once it is bound
    #: what it gets when the orchestrator dies (ArduPlane SITL ignores SIGTERM: it gets SIGKILL)
    death_signal: int = signal.SIGTERM

    def has_printed(self, text: str) -> bool:
        """Whether the log holds ``text`` yet (reads only what came since the last look)."""
        start = max(0, self._seen - len(text))
        try:
            with open(self.log_path, "rb") as f:
                f.seek(start)
                chunk = f.read()
        except OSError:
            return False
        self._seen = start + len(chunk)
        return text.encode() in chunk

    def output(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def last_lines(self, n: int = 3, limit: int = 400) -> str:
        lines = [ln.strip() for ln in self.output().splitlines() if ln.strip()]
        text = " | ".join(lines[-n:])
        return text if len(text) <= limit else "..." + text[-limit:]


@dataclass
class Outcome:
    """What the run did: the error that ended it early (None on a normal end), and logs."""

    error: str | None
    wall_s: float
    flown_s: float
    phases: dict[str, float | None] = field(default_factory=dict)
    outputs: dict[str, str] = field(default_factory=dict)
    returncodes: dict[str, int | None] = field(default_factory=dict)
    commands: dict[str, list[str]] = field(default_factory=dict)
    events: list[dict[str, Any]] = field(default_factory=list)  # planned faults, as they happened


def plan(scenario: Scenario, out_dir: Path, via_mavproxy: bool = False,
         python: str = sys.executable, companion: list[str] | None = None) -> list[Child]:
    """Write the two config files and return the processes to start, in start order.

    ``companion``: the command that starts the companion (default ``python -m companion``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    bridge_yaml = out_dir / "bridge.yaml"
    companion_yaml = out_dir / "companion.yaml"
    bridge_yaml.write_text(yaml.safe_dump(bridge_config(scenario), sort_keys=False))
    companion_yaml.write_text(yaml.safe_dump(companion_config(scenario), sort_keys=False))
    companion_port = free_udp_port()
    relay_port = free_udp_port() if scenario.link_faults is not None else None
    after_mavproxy = relay_port or companion_port  # where MAVProxy (or else the bridge) sends
    vehicle_port = free_udp_port() if via_mavproxy else after_mavproxy
    children = [companion_child(python, out_dir, companion_port, companion)]
    if relay_port is not None:
        faults_yaml = out_dir / "link_faults.yaml"
        faults_yaml.write_text(yaml.safe_dump(scenario.link_faults, sort_keys=False))
        children.append(Child("relay", [python, "-m", "sitl.run.relay", "--listen", f"127.0.0.1:{relay_port}",
                                        "--to", f"127.0.0.1:{companion_port}", "--faults", str(faults_yaml)],
                              out_dir / "relay.log"))
    if via_mavproxy:
        # No stream requests and no heartbeats of its own: MAVProxy's HEARTBEAT would start the
        # lockstep clock before the companion is through, and its stream requests would change
        # the rates the companion asked for.
        mavproxy = shutil.which("mavproxy.py") or str(Path(python).with_name("mavproxy.py"))
        children.append(Child("mavproxy", [python, mavproxy, f"--master=udpin:127.0.0.1:{vehicle_port}",
                                           f"--out=udpout:127.0.0.1:{after_mavproxy}", "--daemon",
                                           "--non-interactive", "--no-state", "--streamrate=-1",
                                           "--heartbeat-rate=0"],
                              out_dir / "mavproxy.log"))
    children.append(Child("bridge", [python, "-m", "sitl", "bridge", "--plant", scenario.plant,
                                     "--wind", scenario.wind_name, "--connect",
                                     f"udpout:127.0.0.1:{vehicle_port}", "--lockstep",
                                     "--duration", f"{scenario.duration_s:g}", "--config", str(bridge_yaml)],
                          out_dir / "bridge.log"))
    return children


def companion_child(python: str, out_dir: Path, port: int, command: list[str] | None = None) -> Child:
    """The companion process, listening on ``port``, writing ``flight.tlog`` and its JSON summary."""
    return Child("companion", (command or [python, "-m", "companion"]) + ["--connect", f"udpin:127.0.0.1:{port}",
                               "--config", str(out_dir / "companion.yaml"), "--tlog", str(out_dir / TLOG_NAME),
                               "--summary", str(out_dir / SUMMARY_NAME)],
                 out_dir / "companion.log", listens_on=port)


def restarted_companion(first: Child) -> Child:
    """A new companion against the same vehicle: the same command, appending to the same tlog."""
    return Child("companion", first.argv + ["--tlog-append"], first.log_path.with_name("companion-2.log"))


def _die_with_parent(sig: int = signal.SIGTERM) -> None:
    """In the child: receive ``sig`` if the orchestrator dies, so nothing is left behind."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(sig))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def start(child: Child, cwd: Path | None = None) -> None:
    log = open(child.log_path, "wb")
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    try:
        child.proc = subprocess.Popen(child.argv, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                      env=env, preexec_fn=lambda: _die_with_parent(child.death_signal), cwd=cwd)
    finally:
        log.close()


def udp_port_bound(port: int) -> bool:
    """Whether some socket on this machine has bound UDP ``port`` (Linux: /proc/net/udp, udp6)."""
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        try:
            rows = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        if any(int(row.split()[1].rsplit(":", 1)[1], 16) == port for row in rows if len(row.split()) > 1):
            return True
    return False


def wait_until_listening(child: Child, timeout_s: float) -> None:
    """Wait (at most ``timeout_s``) until ``child`` has bound its port or exited.

    A peer started earlier would send into a port nobody reads yet: the bridge's first
    frames, lost in a number that depends on how long the companion took to start."""
    if child.listens_on is None or not Path("/proc/net/udp").exists():
        return
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and child.proc is not None and child.proc.poll() is None:
        if udp_port_bound(child.listens_on):
            return
        time.sleep(POLL_S)


def stop(children: list[Child], grace_s: float, let_finish: bool = False) -> None:
    """SIGTERM every live child (SIGCONT too, in case it was stopped), then SIGKILL stragglers.

    ``let_finish``: first give each ``grace_s`` to exit by itself (a bridge that has ended
    its flight and is writing its summary).
    """
    if let_finish:
        for c in children:
            if c.proc is not None:
                try:
                    c.proc.wait(grace_s)
                except subprocess.TimeoutExpired:
                    pass
    live = [c for c in children if c.proc is not None and c.proc.poll() is None]
    for c in live:
        for sig in (signal.SIGTERM, signal.SIGCONT):
            try:
                c.proc.send_signal(sig)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + grace_s
    for c in live:
        try:
            c.proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            c.proc.kill()
            c.proc.wait()


def describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


def fly(scenario: Scenario, out_dir: Path, via_mavproxy: bool = False,
        progress: Callable[[float, float, float], None] | None = None,
        monitor: Callable[[dict[str, "Child"], TlogTail, float], None] | None = None,
        wall_limit_s: float | None = None, companion: list[str] | None = None) -> Outcome:
    """Start the processes, watch the flight until the bridge ends it, stop everything.

    ``companion``: the command that starts the companion (default ``python -m companion``).
    ``monitor(roles, tail, now)``, if given, is called at every poll of the watchdog
    (every ``POLL_S``) with the live processes and the tlog follower (a soak samples
    memory and the tlog's size with it). ``wall_limit_s``: end the run as an error once it
    has taken this much wall time.
    """
    if scenario.vehicle.get("kind") == "arduplane":
        return fly_arduplane(scenario, out_dir, progress)
    children = plan(scenario, out_dir, via_mavproxy, companion=companion)
    roles = {c.role: c for c in children}
    retired: dict[str, Child] = {}  # processes the plan ended (a killed companion)
    events: list[dict[str, Any]] = []
    tlog = out_dir / TLOG_NAME
    for stale in (tlog, out_dir / SUMMARY_NAME):
        if stale.exists():
            stale.unlink()
    tail = TlogTail(tlog)
    t = scenario.timeouts
    started = time.monotonic()
    error: str | None = None
    marks: dict[str, float] = {}
    try:
        for c in children:
            try:
                start(c)
            except OSError as err:
                raise _StartError(f"cannot start the {c.role} ({c.argv[0]}): {err.strerror or err}") from None
            wait_until_listening(c, t["startup_s"])
        error = _watch(roles, tail, scenario, started, progress, marks, retired, events, monitor, wall_limit_s)
    except _StartError as err:
        error = str(err)
    except KeyboardInterrupt:
        error = "interrupted"
    finally:
        marks["flight_end"] = time.monotonic()
        # On a normal end the bridge has finished the flight: the companion (and MAVProxy) get
        # SIGTERM at once, the bridge time to exit by itself.
        stop([c for c in roles.values() if c.role != "bridge"], t["stop_s"])
        stop([roles["bridge"]], t["stop_s"], let_finish=error is None)
    end = time.monotonic()
    wall = end - started
    first = marks.get("first_telemetry")
    phases = {"startup_s": first - started if first else None,
              "flight_s": marks["flight_end"] - first if first else None,
              "shutdown_s": end - marks["flight_end"]}
    tail.poll(time.monotonic())
    for role in ("bridge", "companion"):
        if role not in roles:  # the flight ended while the killed companion was not yet replaced
            events.append({"event": "flight ended before the companion was restarted",
                           "vehicle_time_s": round(tail.flown_s, 3)})
            continue
        code = roles[role].proc.returncode
        if error is None and code not in (0, -signal.SIGTERM):
            error = f"{role} {describe_exit(code)} at the end; last output: {roles[role].last_lines()}"
    if error is None and scenario.companion_restart is not None and "companion-1" not in retired:
        error = f"the companion was to be killed at t = {scenario.companion_restart['kill_at_s']:g} s " \
                f"but the flight ended first (at t = {tail.flown_s:.2f} s)"
    everyone = {**retired, **roles}
    return Outcome(error=error, wall_s=wall, flown_s=tail.flown_s, phases=phases,
                   outputs={r: c.output() for r, c in everyone.items()},
                   returncodes={r: c.proc.returncode if c.proc else None for r, c in everyone.items()},
                   commands={r: c.argv for r, c in everyone.items()}, events=events)


#: How long the companion may take to receive the bridge's last frame after the bridge is done.
DRAIN_S = 1.0


def _drain(tail: TlogTail, bridge: Child) -> None:
    """Wait (at most DRAIN_S) until the companion has logged the bridge's last frame.

    The bridge sends its last frame and exits; through MAVProxy that frame can still be on
    its way when the bridge's summary is read, and a companion stopped at once would miss
    it, so the same flight would end its record a frame early (its e_end differing) in some
    runs and not others. A flight whose frame never comes (a lost link) waits the bound."""
    from sitl.run.report import parse_summary

    last_s = (parse_summary(bridge.output(), BRIDGE_SUMMARY.rstrip(":")) or {}).get("sim_time")
    if not isinstance(last_s, (int, float)):
        return
    deadline = time.monotonic() + DRAIN_S
    while time.monotonic() < deadline:
        tail.poll(time.monotonic())
        if tail.vehicle_time_s is not None and tail.vehicle_time_s >= last_s - 1e-3:
            return
        time.sleep(POLL_S)


class _StartError(RuntimeError):
    pass


def _watch(roles: dict[str, Child], tail: TlogTail, scenario: Scenario, started: float,
           progress: Callable[[float, float, float], None] | None, marks: dict[str, float],
           retired: dict[str, Child] | None = None, events: list[dict[str, Any]] | None = None,
           monitor: Callable[[dict[str, Child], TlogTail, float], None] | None = None,
           wall_limit_s: float | None = None) -> str | None:
    """Poll until the bridge exits; return the error that ended the run early, or None.

    With ``scenario.companion_restart`` the companion is killed (SIGKILL) once the vehicle
    time reaches ``kill_at_s`` and a new one started ``restart_after_s`` wall seconds later;
    meanwhile only the bridge is watched (the tlog is silent: nobody writes it).
    """
    t = scenario.timeouts
    bridge = roles["bridge"]
    restart = scenario.companion_restart
    retired = {} if retired is None else retired
    events = [] if events is None else events
    killed_at: float | None = None
    while True:
        time.sleep(POLL_S)
        now = time.monotonic()
        tail.poll(now)
        if wall_limit_s is not None and now - started > wall_limit_s:
            return f"timed out: {wall_limit_s:g} s of wall time at t = {tail.flown_s:.2f} s of {scenario.duration_s:g} s"
        if progress is not None:
            progress(tail.flown_s, scenario.duration_s, now - started)
        if monitor is not None:
            monitor(roles, tail, now)
        if bridge.has_printed(BRIDGE_SUMMARY):
            _drain(tail, bridge)
            return None  # the flight is over: stop the companion before it sees the link go quiet
        if restart is not None and "companion-1" not in retired and tail.vehicle_time_s is not None \
                and tail.flown_s >= restart["kill_at_s"]:
            victim = roles.pop("companion")
            victim.proc.send_signal(signal.SIGKILL)
            victim.proc.wait()
            victim.role = "companion-1"
            retired["companion-1"] = victim
            killed_at = now
            events.append({"event": "companion killed (SIGKILL)", "vehicle_time_s": round(tail.flown_s, 3)})
        if killed_at is not None and "companion" not in roles:
            if now - killed_at < restart["restart_after_s"]:
                code = bridge.proc.poll()
                if code is not None and code != 0:
                    return f"bridge {describe_exit(code)} while the companion was down; " \
                           f"last output: {bridge.last_lines() or '(none)'}"
                continue  # nobody writes the tlog now: no stall checks
            new = restarted_companion(retired["companion-1"])
            start(new)
            roles["companion"] = new
            events.append({"event": "companion started", "wall_after_kill_s": round(now - killed_at, 3),
                           "vehicle_time_at_kill_s": events[-1]["vehicle_time_s"]})
            tail.last_record = tail.last_time_advance = now  # its start-up, then the stall clocks again
            continue
        for role, child in roles.items():
            code = child.proc.poll()
            if code is None:
                continue
            if role == "bridge" and code == 0:
                return None
            where = (f"at t = {tail.flown_s:.2f} s of {scenario.duration_s:g} s" if tail.vehicle_time_s is not None
                     else "before any telemetry")
            return f"{role} {describe_exit(code)} {where}; last output: {child.last_lines() or '(none)'}"
        if tail.vehicle_time_s is None:
            if now - started > t["startup_s"]:
                who = "companion wrote no tlog" if tail.records == 0 else "bridge sent no telemetry"
                return f"no telemetry within {t['startup_s']:g} s of start ({who}); " \
                       f"bridge: {bridge.last_lines() or '(no output)'}; " \
                       f"companion: {roles['companion'].last_lines() or '(no output)'}"
            continue
        marks.setdefault("first_telemetry", now)
        stalled = _stalled(tail, now, t["stall_s"])
        if stalled == "companion":
            return f"companion hung: its tlog got nothing for {t['stall_s']:g} s " \
                   f"(at t = {tail.flown_s:.2f} s; process state {_state(roles['companion'])})"
        if stalled == "vehicle":
            return f"bridge hung: simulated time stuck at t = {tail.flown_s:.2f} s for {t['stall_s']:g} s " \
                   f"while the companion is alive (process state {_state(bridge)})"


def _stalled(tail: TlogTail, now: float, stall_s: float) -> str | None:
    """Who stopped the flight: ``"companion"`` (its tlog silent for ``stall_s``), ``"vehicle"``
    (its time stuck for ``stall_s`` while the companion still writes) or None.

    A companion stopped mid-step leaves the rest of that step's records (read a poll after
    the ATTITUDE that advanced the time), so a stuck time alone does not blame the vehicle:
    it takes a record at least ``ALIVE_AFTER_S`` after the time stopped.
    """
    if now - tail.last_record > stall_s:
        return "companion"
    if now - tail.last_time_advance > stall_s and tail.last_record - tail.last_time_advance >= ALIVE_AFTER_S:
        return "vehicle"
    return None


STATES = {"R": "running", "S": "sleeping", "D": "in disk wait", "T": "stopped", "t": "traced",
          "Z": "zombie"}


def _state(child: Child) -> str:
    """The process state from /proc (R running, S sleeping, T stopped, ...)."""
    try:
        letter = Path(f"/proc/{child.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return "unknown"
    return f"{letter}, {STATES.get(letter, 'other')}"


def fly_arduplane(scenario: Scenario, out_dir: Path,
                  progress: Callable[[float, float, float], None] | None = None,
                  python: str = sys.executable) -> Outcome:
    """ArduPlane SITL as the vehicle: start it, take off, let the companion fly, SIGKILL it.

    The companion ends the flight itself (its ``duration_s``); the ground-station link then
    records ``vehicle.after_s`` more seconds (ArduPlane's GUIDED timeout) before the kill.
    """
    from sitl.run import arduplane as ap
    from companion.schema import merge

    v = scenario.vehicle
    setup = ap.resolve_setup(v)  # a ConfigError: the CLI exits 2
    out_dir.mkdir(parents=True, exist_ok=True)
    workdir = out_dir / "arduplane"
    shutil.rmtree(workdir, ignore_errors=True)  # fresh eeprom.bin, logs/, terrain/
    workdir.mkdir()
    tlog = out_dir / TLOG_NAME
    for stale in (tlog, out_dir / SUMMARY_NAME):
        if stale.exists():
            stale.unlink()
    claim = ap.InstanceClaim()  # held to the end: parallel runs never share an instance
    instance = claim.instance
    port = ap.ports(instance)
    companion_yaml = out_dir / "companion.yaml"
    cfg = merge(companion_config(scenario), {"duration_s": scenario.duration_s})
    companion_yaml.write_text(yaml.safe_dump(cfg, sort_keys=False))
    bridge = None
    if v["model"] == "json":  # the JSBSim albatross in the scenario's shear, through ArduPilot's JSON backend
        from sitl.bridge.config import load_config
        from sitl.run import arduplane_json as apj

        bridge_yaml = out_dir / "bridge.yaml"
        json_keys: dict[str, Any] = {"tow_s": v["tow_s"]}
        if v["sensors"] == "realistic":  # ArduPlane's SIM_ sensors, the IMU's noise on the answers
            json_keys["imu_noise"] = dict(ap.REALISTIC_IMU_NOISE)
            setup = dataclasses.replace(setup, defaults=setup.defaults + (ap.SENSORS_PARM,))
        bridge_yaml.write_text(yaml.safe_dump(merge(bridge_config(scenario), {"json": json_keys}), sort_keys=False))
        config = load_config(bridge_yaml, "jsbsim", scenario.wind_name)
        params = dict(v.get("params") or {})
        if v["watchdog"]["enabled"]:  # the Lua watchdog on the autopilot
            setup = dataclasses.replace(setup, defaults=setup.defaults + (ap.install_watchdog(workdir),))
            params = dict(ap.watchdog_params(v["watchdog"]), **params)
        bridge = Child("bridge", apj.bridge_argv(bridge_yaml, instance, scenario.wind_name,
                                                 out_dir / "truth.csv", python), out_dir / "bridge.log")
        vehicle = Child("arduplane", apj.argv_json(setup, instance, config["home"]["lat_deg"],
                                                   config["home"]["lon_deg"], apj.heading_deg(scenario.initial.psi)),
                        out_dir / "arduplane.log", death_signal=signal.SIGKILL)
    else:
        vehicle = Child("arduplane", ap.argv(setup, instance), out_dir / "arduplane.log", death_signal=signal.SIGKILL)
    companion = Child("companion", [python, "-m", "companion", "--connect", f"tcp:127.0.0.1:{port['companion']}",
                                    "--config", str(companion_yaml), "--tlog", str(tlog),
                                    "--summary", str(out_dir / SUMMARY_NAME)],
                      out_dir / "companion.log")
    roles = {"arduplane": vehicle, "companion": companion}
    if bridge is not None:
        roles["bridge"] = bridge
    t = scenario.timeouts
    tail = TlogTail(tlog)
    started = time.monotonic()
    marks: dict[str, float] = {}
    notes: list[str] = []
    retired: dict[str, Child] = {}  # a companion the plan killed (companion_restart)
    events: list[dict[str, Any]] = []
    error: str | None = None
    conn = recorder = None
    try:
        try:
            if bridge is not None:
                start(bridge)
            start(vehicle, cwd=workdir)
        except OSError as err:
            raise _StartError(f"cannot start ArduPlane ({setup.binary}): {err.strerror or err}") from None
        try:
            conn = ap.connect_tcp(port["gcs"], v["bring_up_timeout_s"])
            recorder = ap.GcsRecorder(conn, out_dir / ap.GCS_TLOG)
            recorder.start()
            if bridge is not None:
                apj.bring_up_json(conn, recorder, lambda: bridge.proc.send_signal(signal.SIGUSR1),
                                  v["bring_up_timeout_s"], notes.append,
                                  (config["home"]["lat_deg"], config["home"]["lon_deg"]),
                                  should_stop=lambda: vehicle.proc.poll() is not None or bridge.proc.poll() is not None,
                                  params=params, mode=ap.plane_mode_number(v["release_mode"]))
            else:
                ap.bring_up(conn, recorder, v["takeoff_alt_m"], v["bring_up_timeout_s"], notes.append,
                            should_stop=lambda: vehicle.proc.poll() is not None)
        except (TimeoutError, KeyboardInterrupt) as err:
            if bridge is not None and bridge.proc.poll() is not None:
                raise _StartError(f"the JSON bridge {describe_exit(bridge.proc.returncode)} during bring-up; "
                                  f"last output: {bridge.last_lines()}") from None
            if vehicle.proc.poll() is not None:
                raise _StartError(f"ArduPlane {describe_exit(vehicle.proc.returncode)} during bring-up; "
                                  f"last output: {vehicle.last_lines()}") from None
            if isinstance(err, KeyboardInterrupt):
                raise
            raise _StartError(f"bring-up failed: {err}") from None
        marks["airborne"] = time.monotonic()
        start(companion)
        error = _watch_companion(roles, tail, scenario, started, progress, marks, retired, events)
        if error is None and recorder is not None:
            end_ms = recorder.vehicle_ms + v["after_s"] * 1000.0
            deadline = time.monotonic() + v["after_s"] / max(0.1, setup.speedup) * 3 + 5
            while recorder.vehicle_ms < end_ms and time.monotonic() < deadline and vehicle.proc.poll() is None:
                time.sleep(POLL_S)
    except _StartError as err:
        error = str(err)
    except KeyboardInterrupt:
        error = "interrupted"
    finally:
        marks.setdefault("flight_end", time.monotonic())
        companion = roles.get("companion", companion)
        stop([c for c in (companion, *retired.values()) if c.proc is not None], t["stop_s"])
        if recorder is not None:
            recorder.stop()
            recorder = None
        if bridge is not None:
            stop([bridge], t["stop_s"])  # SIGTERM: it prints its summary (frames, real-time factor)
        if vehicle.proc is not None and vehicle.proc.poll() is None:
            vehicle.proc.kill()  # SIGKILL: it may ignore SIGTERM (shared/ardupilot/README.md)
            vehicle.proc.wait()
        if conn is not None:
            conn.close()
        claim.release()
    end = time.monotonic()
    tail.poll(end)
    first = marks.get("first_telemetry")
    phases = {"startup_s": first - started if first else None,
              "bring_up_s": marks["airborne"] - started if "airborne" in marks else None,
              "flight_s": marks["flight_end"] - first if first else None,
              "shutdown_s": end - marks["flight_end"]}
    code = companion.proc.returncode if companion.proc else None
    if error is None and code not in (0, -signal.SIGTERM):
        error = f"companion {describe_exit(code)} at the end; last output: {companion.last_lines()}"
    if error is None and scenario.companion_restart is not None and "companion-1" not in retired:
        error = f"the companion was to be killed at t = {scenario.companion_restart['kill_at_s']:g} s " \
                f"but the flight ended first (at t = {tail.flown_s:.2f} s)"
    everyone = {**retired, **roles}
    outputs = {r: c.output() for r, c in everyone.items()}
    outputs["bring_up"] = "\n".join(notes)
    return Outcome(error=error, wall_s=end - started, flown_s=tail.flown_s, phases=phases,
                   outputs=outputs, returncodes={r: c.proc.returncode if c.proc else None for r, c in everyone.items()},
                   commands={r: c.argv for r, c in everyone.items()}, events=events)


def _watch_companion(roles: dict[str, Child], tail: TlogTail, scenario: Scenario, started: float,
                     progress: Callable[[float, float, float], None] | None, marks: dict[str, float],
                     retired: dict[str, Child] | None = None, events: list[dict[str, Any]] | None = None) -> str | None:
    """Poll until the companion ends its flight (exit 0); the error that ended the run early, or None.

    With ``scenario.companion_restart`` the companion gets SIGKILL once the tlog's vehicle time has
    run ``kill_at_s`` and a new one starts ``restart_after_s`` wall seconds later against the same
    ArduPlane (the same command, appending to the tlog, for the flight's remaining seconds);
    meanwhile ArduPlane flies alone (its 3 s GUIDED timeout, or the Lua watchdog)."""
    t = scenario.timeouts
    companion, vehicle = roles["companion"], roles["arduplane"]
    restart = scenario.companion_restart
    retired = {} if retired is None else retired
    events = [] if events is None else events
    killed_at: float | None = None
    begun = time.monotonic()
    while True:
        time.sleep(POLL_S)
        now = time.monotonic()
        tail.poll(now)
        if progress is not None:
            progress(tail.flown_s, scenario.duration_s, now - started)
        if restart is not None and killed_at is None and tail.vehicle_time_s is not None \
                and tail.flown_s >= restart["kill_at_s"]:
            companion.proc.send_signal(signal.SIGKILL)
            companion.proc.wait()
            companion.role = "companion-1"
            retired["companion-1"] = roles.pop("companion")
            killed_at = now
            events.append({"event": "companion killed (SIGKILL)", "vehicle_time_s": round(tail.flown_s, 3)})
        if killed_at is not None and "companion" not in roles:
            if vehicle.proc.poll() is not None:
                return f"ArduPlane {describe_exit(vehicle.proc.returncode)} while the companion was down"
            if now - killed_at < restart["restart_after_s"]:
                continue
            first = retired["companion-1"]
            left = max(1.0, scenario.duration_s - tail.flown_s)
            companion = Child("companion", first.argv + ["--tlog-append", "--duration", f"{left:g}"],
                              first.log_path.with_name("companion-2.log"))
            start(companion)
            roles["companion"] = companion
            events.append({"event": "companion started", "wall_after_kill_s": round(now - killed_at, 3),
                           "vehicle_time_at_kill_s": events[-1]["vehicle_time_s"]})
            tail.last_record = tail.last_time_advance = now
            continue
        code = companion.proc.poll()
        if code == 0:
            marks["flight_end"] = now
            return None
        if code is not None:
            return f"companion {describe_exit(code)} at t = {tail.flown_s:.2f} s; last output: " \
                   f"{companion.last_lines() or '(none)'}"
        if vehicle.proc.poll() is not None:
            return f"ArduPlane {describe_exit(vehicle.proc.returncode)} at t = {tail.flown_s:.2f} s; " \
                   f"last output: {vehicle.last_lines() or '(none)'}"
        if tail.vehicle_time_s is None:
            if now - begun > t["startup_s"]:
                return f"no telemetry within {t['startup_s']:g} s of the companion's start; " \
                       f"companion: {companion.last_lines() or '(no output)'}"
            continue
        marks.setdefault("first_telemetry", now)
        stalled = _stalled(tail, now, t["stall_s"])
        if stalled == "companion":
            return f"companion hung: its tlog got nothing for {t['stall_s']:g} s (at t = {tail.flown_s:.2f} s)"
        if stalled == "vehicle":
            return f"ArduPlane hung: its time stuck at t = {tail.flown_s:.2f} s for {t['stall_s']:g} s"
