"""The bridge's JSON physics mode: real ArduPlane flies the JSBSim albatross in the shear.

ArduPilot's SITL started with ``--model JSON:127.0.0.1`` (libraries/SITL/SIM_JSON.cpp)
sends one servo packet per physics frame to UDP 9002 (+10 per ``-I``); this process
answers each with one JSON state line (``sitl.bridge.json_physics``), and ArduPlane
advances one frame per answer: lockstep, so the pair runs as fast as both compute.

Per frame: the PWM of the aileron, elevator and rudder channels (config ``json.surfaces``:
ArduPlane's SERVO1, 2, 4; the throttle, SERVO3, is ignored: there is no motor) become
the model's surface commands (``fcs/*-cmd-rad``, JSBSim's 20 ms servo lag and rate limit
act on them), the project's wind (``sitl.bridge.plants.make_wind_from_config`` and the
config's air, exactly as the bridge flies it) is set at the glider's height, and JSBSim
advances one physics step, ``1 / json.rate_hz`` (400 Hz; null: the frame rate of
ArduPilot's first packet). ArduPilot takes its clock and its frame rate from the answers'
timestamps, so that step is the pair's; the packets' ``frame_rate`` is only ArduPilot's
request (its SIM_RATE_HZ). The bridge's own bank and CL loops are off. A repeated frame (same ``frame_count``: ArduPilot re-sends after 1 s without an
answer) gets the same answer again, without a step.

Start in flight: the glider is built at the config's ``initial`` state, with the lift
coefficient that carries its weight at that airspeed (so it starts trimmed, not pitching
up at the bridge's CL 1.5). Until the release it is *towed*: carried on its initial line
at constant height and ground velocity, wings level, with the accelerometer reading
gravity, so ArduPlane's GPS, EKF and arming settle on a consistent steady state. The
release comes after ``json.tow_s`` seconds of physics time or on SIGUSR1 (what ``sitl
run`` sends once ArduPlane is armed and in its mode); the free flight then starts where
the tow ended (positions offset by the tow's ground track; gusts placed in x, y are not
shifted with it).

The answer: position NED from home (home at sea level, the config's ``home``: ArduPlane
needs ``--home LAT,LON,0,HDG``), ground velocity NED, roll/pitch/yaw, body rates (gyro),
the specific force at the CG (accelerometer, body, about -9.81 on z in level flight), and
the true airspeed (ArduPlane's airspeed sensor then reads the air-relative speed in the
shear; without it SIM_JSON would take the ground speed). SI throughout; ArduPlane's
units only at the packet.
"""

from __future__ import annotations

import csv
import logging
import math
import random
import select
import socket
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from companion.schema import ConfigError
from sitl.bridge.json_physics import ServoFrame, decode_servo_packet, encode_state, pwm_to_unit
from sitl.plants.base import InitialState
from sitl.plants.point_mass import GliderParams

LOG = logging.getLogger("sitl.bridge.json")
SURFACES = ("aileron", "elevator", "rudder")
G = 9.80665


def port_for(config: dict[str, Any], instance: int) -> int:
    """The UDP port of ArduPilot's ``-I instance``: json.port + 10 instance."""
    return config["json"]["port"] + 10 * instance


@dataclass(frozen=True)
class SurfaceMap:
    """PWM of ArduPlane's servo channels -> the model's aileron, elevator, rudder commands (rad)."""

    channels: tuple[int, int, int]  # 0-based indices into the packet's PWM
    scales: tuple[float, float, float]  # rad at PWM 2000, signed (reversed: negative)

    @classmethod
    def from_config(cls, surfaces: dict[str, Any]) -> "SurfaceMap":
        channels = tuple(surfaces[n]["channel"] - 1 for n in SURFACES)
        if len(set(channels)) != 3:
            raise ConfigError("json.surfaces", f"three different channels needed, got {[c + 1 for c in channels]}")
        scales = tuple(math.radians(surfaces[n]["max_deg"]) * (-1.0 if surfaces[n]["reversed"] else 1.0)
                       for n in SURFACES)
        return cls(channels, scales)

    def __call__(self, pwm: tuple[int, ...]) -> tuple[float, float, float]:
        a, e, r = self.channels
        if max(self.channels) >= len(pwm):
            raise ValueError(f"servo packet of {len(pwm)} channels has no channel {max(self.channels) + 1}")
        sa, se, sr = self.scales
        return pwm_to_unit(pwm[a]) * sa, pwm_to_unit(pwm[e]) * se, pwm_to_unit(pwm[r]) * sr


def trim_CL(V: float, gamma: float = 0.0, params: GliderParams = GliderParams()) -> float:
    """The lift coefficient that carries the weight on a straight path at airspeed V."""
    return 2.0 * params.mass * params.g * math.cos(gamma) / (params.rho * params.wing_area * V * V)


def gravity_specific_force(roll: float, pitch: float) -> tuple[float, float, float]:
    """Accelerometer reading (body, m/s^2) of an unaccelerated body at this attitude: -g in body axes."""
    return (G * math.sin(pitch), -G * math.sin(roll) * math.cos(pitch), -G * math.cos(roll) * math.cos(pitch))


class JsonPhysics:
    """The glider behind ArduPilot's JSON backend: ``answer(frame)`` steps it and returns the line.

    The plant is built at the first frame, with the step ``1 / json.rate_hz`` (or the first
    frame's rate). ``make_plant(initial, dt, CL)`` builds it (``sitl.plants.jsbsim_glider.JSBSimGlider`` with
    the config's wind and air).
    """

    def __init__(self, config: dict[str, Any], make_plant: Callable[[InitialState, float, float], Any],
                 tow_s: float | None = None) -> None:
        self.config = config
        self.surfaces = SurfaceMap.from_config(config["json"]["surfaces"])
        self.initial = InitialState(**config["initial"])
        self.tow_s = config["json"]["tow_s"] if tow_s is None else tow_s
        self.rate_hz = config["json"]["rate_hz"]
        self._make_plant = make_plant
        self.plant: Any = None
        self.dt: float | None = None
        self.frame_rate: int | None = None
        self.steps = 0  # frames stepped (tow and free flight)
        self.released_at: float | None = None  # physics time of the release
        self._release_requested = False
        self._offset = (0.0, 0.0)  # (north, east) m the tow carried the glider
        self._last_count: int | None = None
        self._last_answer = b""
        self.repeats = 0
        self.lost = 0
        self.ditch_logged = False
        noise = config["json"]["imu_noise"]
        self._accel_sigma = noise["accel_mps2"]
        self._gyro_sigma = math.radians(noise["gyro_dps"])
        self._rng = random.Random(noise["seed"])

    @property
    def t(self) -> float:
        return self.steps * self.dt if self.dt else 0.0

    @property
    def towing(self) -> bool:
        return self.released_at is None

    def request_release(self) -> None:
        """End the tow at the next frame (SIGUSR1 calls it)."""
        self._release_requested = True

    def _start(self, frame: ServoFrame) -> None:
        if frame.frame_rate <= 0:
            raise ValueError(f"servo packet with frame rate {frame.frame_rate}")
        # ArduPilot's frame_rate is a request (its SIM_RATE_HZ, approached 1 Hz per frame); it
        # takes its clock and rate from the answers' timestamps, so the physics keeps one step
        self.frame_rate = self.rate_hz or frame.frame_rate
        self.dt = 1.0 / self.frame_rate
        CL = trim_CL(self.initial.V, self.initial.gamma)
        self.plant = self._make_plant(self.initial, self.dt, CL)
        s = self.plant.state()
        self._tow_state = s
        LOG.info("physics at %d Hz (dt %.4f s; ArduPilot asked %d Hz); start %.1f m up at %.1f m/s, heading "
                 "%.0f deg, CL %.2f; tow %s", self.frame_rate, self.dt, frame.frame_rate, s.z, s.V, math.degrees(s.yaw), CL,
                 f"{self.tow_s:g} s" if self.tow_s is not None else "until SIGUSR1")

    def answer(self, frame: ServoFrame) -> bytes:
        """The state line for this frame: one step for a new frame, the last answer again for a repeat."""
        if self.plant is None:
            self._start(frame)
        elif frame.frame_count == self._last_count:
            self.repeats += 1
            return self._last_answer
        if self._last_count is not None and frame.frame_count > self._last_count + 1:
            self.lost += frame.frame_count - self._last_count - 1
        self._last_count = frame.frame_count
        if self.towing and (self._release_requested or (self.tow_s is not None and self.t >= self.tow_s)):
            self.released_at = self.t
            s = self._tow_state
            self._offset = (s.v_north * self.t, s.v_east * self.t)
            LOG.info("released at t = %.2f s, %.0f m North, %.0f m East of the start", self.t, *self._offset)
        # the answer is the state at the end of the step: timestamps advance by dt exactly
        # (ArduPilot takes its clock, and its frame rate, from them)
        self.steps += 1
        if self.towing:
            line = self._tow_line()
        else:
            self.plant.step_surfaces(*self.surfaces(frame.pwm))
            line = self._flight_line()
        self._last_answer = line
        return line

    def _imu(self, gyro: tuple[float, float, float], accel: tuple[float, float, float]) -> tuple[tuple, tuple]:
        """The IMU's reading: the physics' rates and specific force, with ``json.imu_noise`` on them."""
        if self._accel_sigma > 0.0:
            g = self._rng.gauss
            accel = tuple(a + g(0.0, self._accel_sigma) for a in accel)
        if self._gyro_sigma > 0.0:
            g = self._rng.gauss
            gyro = tuple(w + g(0.0, self._gyro_sigma) for w in gyro)
        return gyro, accel

    def _tow_line(self) -> bytes:
        s = self._tow_state
        t = self.t
        position = (s.y + s.v_north * t, s.x + s.v_east * t, -s.z)
        gyro, accel = self._imu((0.0, 0.0, 0.0), gravity_specific_force(s.roll, s.pitch))
        return encode_state(t, gyro, accel, position,
                            (s.v_north, s.v_east, 0.0), (s.roll, s.pitch, s.yaw), airspeed=s.V)

    def _flight_line(self) -> bytes:
        plant = self.plant
        s = plant.state()
        if plant.ditched and not self.ditch_logged:
            self.ditch_logged = True
            LOG.warning("the glider %s at t = %.2f s: answering its last state from now on",
                        plant.ditch_reason, self.released_at + plant.ditch_time)
        north, east = self._offset
        gyro, accel = self._imu((s.p, s.q, s.r), tuple(plant.specific_force_body()))
        return encode_state(self.t, gyro, accel,
                            (s.y + north, s.x + east, -s.z), (s.v_north, s.v_east, s.v_down),
                            (s.roll, s.pitch, s.yaw), airspeed=s.V)

    def truth(self) -> dict[str, float]:
        """The physics' state now (SI, NED angles; for the record and the tests)."""
        if self.plant is None:
            return {}
        if self.towing:
            s = self._tow_state
            z, north, east, V, beta = s.z, s.y + s.v_north * self.t, s.x + s.v_east * self.t, s.V, 0.0
        else:
            s = self.plant.state()
            z, north, east, V, beta = s.z, s.y + self._offset[0], s.x + self._offset[1], s.V, self.plant.sideslip
        return {"t": self.t, "towing": int(self.towing), "north_m": north, "east_m": east, "z_m": z,
                "roll": s.roll, "pitch": s.pitch, "yaw": s.yaw, "p": s.p, "q": s.q, "r": s.r, "V": V, "alpha": s.alpha, "beta": beta, "CL": s.CL,
                "v_north": s.v_north, "v_east": s.v_east, "v_down": 0.0 if self.towing else s.v_down,
                "wind_north": s.wind_north, "wind_east": s.wind_east}

    def close(self) -> None:
        if self.plant is not None:
            self.plant.close()


@dataclass
class JsonSummary:
    frames: int
    repeats: int
    lost: int
    physics_s: float
    wall_s: float
    released_at_s: float | None
    ditched_at_s: float | None
    end: str

    @property
    def realtime_factor(self) -> float:
        return self.physics_s / self.wall_s if self.wall_s > 0 else math.nan

    def line(self) -> str:
        released = "none" if self.released_at_s is None else f"{self.released_at_s:.2f}"
        ditched = "none" if self.ditched_at_s is None else f"{self.ditched_at_s:.2f}"
        return (f"bridge summary: mode=json end={self.end} frames={self.frames} repeats={self.repeats} "
                f"lost={self.lost} physics_s={self.physics_s:.2f} wall_s={self.wall_s:.2f} "
                f"rate={self.realtime_factor:.2f}x_realtime released_at_s={released} ditched_at_s={ditched}")


class Recorder:
    """The physics' truth as CSV at about ``rate_hz`` (``--record``): every n-th frame."""

    def __init__(self, path: Path, rate_hz: float = 50.0) -> None:
        self.file = open(path, "w", newline="")
        self.rate_hz = rate_hz
        self.every = 0
        self.writer: Any = None

    def write(self, physics: JsonPhysics) -> None:
        if not self.every:
            self.every = max(1, round(physics.frame_rate / self.rate_hz))
        if physics.steps % self.every:
            return
        row = physics.truth()
        if self.writer is None:
            self.writer = csv.DictWriter(self.file, fieldnames=list(row))
            self.writer.writeheader()
        self.writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})

    def close(self) -> None:
        self.file.close()


def serve(sock: socket.socket, physics: JsonPhysics, idle_timeout_s: float, duration_s: float | None = None,
          should_stop: Callable[[], bool] = lambda: False, recorder: Recorder | None = None,
          report_interval_s: float = 10.0) -> JsonSummary:
    """Answer servo packets until stopped, idle for ``idle_timeout_s`` after the first, or past ``duration_s``."""
    frames = 0
    started = first = None
    end = "stopped"
    next_report = time.monotonic() + report_interval_s
    recv, send = sock.recvfrom, sock.sendto
    sock.setblocking(False)
    last_packet = time.monotonic()
    try:
        while not should_stop():
            try:
                data, peer = recv(512)
            except BlockingIOError:
                now = time.monotonic()
                if first is not None and now - last_packet > idle_timeout_s:
                    end = "idle"
                    break
                select.select([sock], [], [], 0.2)
                continue
            last_packet = time.monotonic()
            try:
                frame = decode_servo_packet(data)
            except ValueError as err:
                LOG.warning("not a servo packet from %s: %s", peer, err)
                continue
            if first is None:
                first = started = time.monotonic()
                LOG.info("first servo packet from %s:%d (%d channels, %d Hz)", *peer, len(frame.pwm),
                         frame.frame_rate)
            send(physics.answer(frame), peer)
            frames += 1
            if recorder is not None:
                recorder.write(physics)
            if duration_s is not None and not physics.towing and physics.t - physics.released_at >= duration_s:
                end = "duration"
                break
            if frames % 2048 == 0 and last_packet > next_report:
                next_report = last_packet + report_interval_s
                LOG.info("t = %.1f s%s, %.2fx real time", physics.t, " (tow)" if physics.towing else "",
                         physics.t / (last_packet - started))
    finally:
        wall = time.monotonic() - started if started is not None else 0.0
    ditch = physics.plant.ditch_time if physics.plant is not None else None
    return JsonSummary(frames, physics.repeats, physics.lost, physics.t, wall, physics.released_at,
                       None if ditch is None else physics.released_at + ditch, end)


def build(config: dict[str, Any], wind_name: str):
    """The JsonPhysics of a validated bridge config (the JSBSim albatross in its wind and air)."""
    from sitl.air import air_spec_from_config
    from sitl.bridge.plants import make_wind_from_config
    from sitl.plants.jsbsim_glider import JSBSimGlider

    wind = make_wind_from_config(wind_name, config)

    def make_plant(initial: InitialState, dt: float, CL: float) -> Any:
        return JSBSimGlider(wind, initial, dt=dt, CL_target=CL, latitude_deg=config["home"]["lat_deg"],
                            longitude_deg=config["home"]["lon_deg"], air=air_spec_from_config(wind, config, dt))

    return JsonPhysics(config, make_plant)


def run(config: dict[str, Any], wind_name: str, instance: int, duration_s: float | None,
        record: str | None, should_stop: Callable[[], bool], on_physics: Callable[[JsonPhysics], None]) -> JsonSummary:
    """Bind the port, answer ArduPilot until the end, return the summary (the CLI's ``--json``)."""
    physics = build(config, wind_name)
    on_physics(physics)
    port = port_for(config, instance)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind(("127.0.0.1", port))
    except OSError as err:
        sock.close()
        raise ConfigError("json.port", f"cannot bind UDP 127.0.0.1:{port} (instance {instance}): {err}") from None
    LOG.info("JSON physics on udp 127.0.0.1:%d, %s wind; waiting for ArduPilot's servo packets", port, wind_name)
    recorder = None
    try:
        if record:
            recorder = Recorder(Path(record))
        return serve(sock, physics, config["json"]["idle_timeout_s"], duration_s, should_stop, recorder,
                     config["report_interval_s"])
    finally:
        sock.close()
        physics.close()
        if recorder is not None:
            recorder.close()
