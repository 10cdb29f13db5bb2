"""``python -m sitl bridge``: fly the point-mass or JSBSim glider as an ArduPlane-like MAVLink vehicle.

Thin shell: parse options, load the config, build plant, vehicle and link, run the loop,
print the ``bridge summary:`` line. Heavy imports happen inside ``run``.
"""

from __future__ import annotations

import argparse
import logging
import signal
import socket
import sys
import threading
from pathlib import Path

from companion.schema import ConfigError, merge

PLANTS = ("point-mass", "jsbsim")
WINDS = ("logistic", "log")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.ArgumentDefaultsHelpFormatter
    parser.add_argument("--plant", choices=PLANTS, default="point-mass",
                        help="the simulated glider: the paper's point mass or the JSBSim albatross")
    parser.add_argument("--wind", choices=WINDS, default="logistic",
                        help="wind shear profile (parameters in the config's wind section)")
    parser.add_argument("--connect", default="udpout:127.0.0.1:14550",
                        help="pymavlink connection string: udpout:HOST:PORT (send to a listening client), "
                             "udpin:HOST:PORT (listen), tcp:HOST:PORT (connect), tcpin:HOST:PORT (listen)")
    parser.add_argument("--lockstep", action="store_true",
                        help="advance past each telemetry frame only once a SET_ATTITUDE_TARGET stamped "
                             "with its time_boot_ms arrives (or lockstep.timeout_s passes: a missed frame); "
                             "without it the bridge runs in real time and never waits for setpoints")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="end after S seconds of simulated time (none: run until ditched or stopped; "
                             "with --json: S seconds of free flight after the release)")
    parser.add_argument("--config", default=None, metavar="FILE",
                        help="YAML file merged over sitl/bridge/default.yaml (initial state, wind, rates, "
                             "timeouts, parameters)")
    parser.add_argument("--signing-key", default=None, metavar="FILE",
                        help="MAVLink 2 signing key file: 64 hex characters (the 32-byte key) or a passphrase "
                             "whose SHA-256 is the key; with it, unsigned input is ignored and counted")
    parser.add_argument("--json", action="store_true",
                        help="ArduPilot's JSON physics backend instead of MAVLink: real ArduPlane SITL "
                             "(--model JSON:127.0.0.1) flies the JSBSim glider through its servo outputs; "
                             "listens on UDP json.port + 10 * --instance (docs/arduplane.md)")
    parser.add_argument("--instance", type=int, default=0, metavar="N",
                        help="with --json: ArduPilot's -I N (the port is json.port + 10 N)")
    parser.add_argument("--record", default=None, metavar="CSV",
                        help="with --json: write the physics' state (its truth) at about 50 Hz to this CSV")
    parser.add_argument("--log-level", default="INFO", choices=("DEBUG", "INFO", "WARNING", "ERROR"),
                        help="log verbosity on stderr")


def read_signing_key(path: str | Path) -> bytes:
    """The 32-byte key from a key file in the agreed format (``companion.signing``)."""
    from companion.signing import SigningError, load_signing_key

    try:
        return load_signing_key(path)
    except SigningError as err:
        raise ConfigError("--signing-key", str(err)) from None


def _install_signal_handlers(bridge) -> list:
    """SIGINT/SIGTERM end the flight cleanly; a wake-up socket interrupts any wait at once."""
    if threading.current_thread() is not threading.main_thread():
        return []
    reader, writer = socket.socketpair()
    reader.setblocking(False)
    writer.setblocking(False)
    signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    bridge.link.add_wakeup(reader)

    def handler(signum, frame):
        bridge.request_stop(signal.Signals(signum).name)

    previous = [(sig, signal.signal(sig, handler)) for sig in (signal.SIGINT, signal.SIGTERM)]
    return [reader, writer, previous]


def build(plant_name: str, wind_name: str, connect: str, lockstep: bool, duration_s: float | None = None,
          config_path: str | Path | None = None, signing_key_path: str | Path | None = None):
    """Plant, vehicle, link and loop for one flight (what ``run`` flies; tests use it in-process)."""
    from sitl.bridge.config import load_config, steps_per_tick
    from sitl.bridge.link import Link
    from sitl.bridge.loop import Bridge, Pacing, Reboot
    from sitl.bridge.plants import make_plant, make_wind_from_config, sensor_spec_from_config
    from sitl.bridge.sensors import Sensors
    from sitl.bridge.vehicle import Vehicle

    if duration_s is not None and not duration_s > 0:
        raise ConfigError("--duration", f"must be > 0 seconds, got {duration_s}")
    config = load_config(config_path, plant_name, wind_name)
    key = read_signing_key(signing_key_path) if signing_key_path else None
    plant = make_plant(plant_name, make_wind_from_config(wind_name, config), config)
    vehicle = Vehicle(config)
    try:
        link = Link(connect, vehicle.sysid, vehicle.compid, key)
    except Exception as err:
        plant.close()
        raise ConfigError("--connect", f"cannot open {connect!r}: {err}") from None
    pacing = Pacing(steps_per_tick=steps_per_tick(config, plant_name), lockstep=lockstep,
                    timeout_s=config["lockstep"]["timeout_s"], duration_s=duration_s,
                    resend_before_heartbeat_s=config["lockstep"]["resend_before_heartbeat_s"],
                    spin_s=config["lockstep"]["spin_s"], latency_s=config["lockstep"]["latency_s"],
                    wait_for_heartbeat=config["realtime"]["wait_for_heartbeat"],
                    report_interval_s=config["report_interval_s"])
    logging.getLogger("sitl.bridge").info(
        "%s plant, %s wind, %s, %s%s, tick %g Hz x %d physics steps", plant_name, wind_name, connect,
        "lockstep" if lockstep else "real time", ", signed" if key else "",
        config["telemetry"]["tick_rate_hz"], pacing.steps_per_tick)
    sensors = Sensors(sensor_spec_from_config(config), 1.0 / config["telemetry"]["tick_rate_hz"])
    turb, sched = config["turbulence"], config["wind_schedule"]
    logging.getLogger("sitl.bridge").info(
        "air: turbulence %s (seed %d), %d gust(s), wind from %g deg with %d scheduled change(s); sensors: %s (seed %d)",
        turb["intensity"], turb["seed"], len(config["gusts"]), sched["from_deg"], len(sched["events"]),
        config["sensors"]["preset"] if not sensors.perfect else "perfect", config["sensors"]["seed"])
    reboot = None
    if config["reboot"]["at_s"]:
        mode = config["reboot"]["mode"] or config["vehicle"]["initial_mode"]
        after = merge(config, {"vehicle": {"initial_mode": mode}})
        reboot = Reboot(list(config["reboot"]["at_s"]), config["reboot"]["silent_s"], lambda: Vehicle(after))
    return Bridge(plant, vehicle, link, pacing, sensors, reboot)


def run_json(args: argparse.Namespace) -> int:
    """``--json``: answer ArduPilot's servo packets with the JSBSim glider (sitl.bridge.json_loop)."""
    from sitl.bridge import json_loop
    from sitl.bridge.config import load_config

    if args.plant != "jsbsim":
        raise ConfigError("--plant", f"--json flies the JSBSim glider's control surfaces: give --plant jsbsim, "
                                     f"not {args.plant!r}")
    if args.duration is not None and not args.duration > 0:
        raise ConfigError("--duration", f"must be > 0 seconds, got {args.duration}")
    if not 0 <= args.instance <= 200:
        raise ConfigError("--instance", f"must be 0..200, got {args.instance}")
    config = load_config(args.config, args.plant, args.wind)
    if config["plant"]["aircraft"] != "albatross":
        raise ConfigError("plant.aircraft", f"--json flies the albatross (ArduPlane's parameters, "
                                            f"sitl/arduplane/albatross.parm, are its): not {config['plant']['aircraft']!r}")
    stop = threading.Event()
    holder = {}

    def on_signal(signum, frame):
        if signum == signal.SIGUSR1:
            if "physics" in holder:
                holder["physics"].request_release()
            return
        stop.set()

    previous = [(sig, signal.signal(sig, on_signal)) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1)]
    try:
        summary = json_loop.run(config, args.wind, args.instance, args.duration, args.record, stop.is_set,
                                lambda physics: holder.setdefault("physics", physics))
    finally:
        for sig, old in previous:
            signal.signal(sig, old)
    print(summary.line(), flush=True)
    return 0


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(level=getattr(logging, args.log_level), stream=sys.stderr,
                        format="%(asctime)s bridge %(levelname)s %(message)s")
    if args.json:
        return run_json(args)
    bridge = build(args.plant, args.wind, args.connect, args.lockstep, args.duration, args.config, args.signing_key)
    handlers = _install_signal_handlers(bridge)
    try:
        summary = bridge.run()
    finally:
        bridge.close()
        if handlers:
            reader, writer, previous = handlers
            signal.set_wakeup_fd(-1)
            for sig, old in previous:
                signal.signal(sig, old)
            reader.close()
            writer.close()
    print(summary.line(), flush=True)
    return 0
