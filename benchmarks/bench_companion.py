"""Companion speed: processing latency per telemetry frame and CPU use at 50 Hz.

Three measurements in one run:
- processing: a real ``Companion`` + ``VehicleLink`` in this process; each tick's
  datagrams (GLOBAL_POSITION_INT, VFR_HUD, WIND, ATTITUDE) are parsed and handled, and
  the time from the ATTITUDE's bytes being in hand to its SET_ATTITUDE_TARGET leaving
  (``sendto`` returned) is taken with perf_counter;
- round trip: the companion as its own process, a pymavlink vehicle here; ATTITUDE sent
  -> setpoint received over UDP loopback (two pymavlink stacks and the kernel included);
- CPU: that process's CPU time (/proc, user + system) over wall time while the vehicle
  streams in real time at 50 Hz. Goals (issue 4): p99 < 1 ms, < 5 % of one core.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MAVLINK20", "1")

ROOT = Path(__file__).resolve().parents[1]
RATE_HZ = 50


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tick_packets(mav, t_ms: int, phase: float) -> list[bytes]:
    from companion.link import mavlink

    z = 8.0 + 3.0 * math.sin(phase)
    msgs = [
        mavlink.MAVLink_global_position_int_message(t_ms, 0, 0, int(z * 1000), int(z * 1000), 0, 0,
                                                     int(-300 * math.cos(phase)), 0),
        mavlink.MAVLink_vfr_hud_message(14.0, 14.0, 0, 0, 3.0 * math.cos(phase), z),
        mavlink.MAVLink_wind_message(0.0, 5.0 + math.sin(phase), 0.0),
        mavlink.MAVLink_attitude_message(t_ms, 0.1, 0.0, 0.3 + 0.1 * phase, 0, 0, 0),
    ]
    return [m.pack(mav) for m in msgs]


def _percentile(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def processing_latency(frames: int = 3000) -> tuple[list[float], list[float]]:
    """Wall latency and thread CPU time per ATTITUDE frame (the second ignores preemption)."""
    from companion.app import Companion
    from companion.config import load_config
    from companion.link import VehicleLink, mavlink

    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    config = load_config(preset="case1-esc2")
    link = VehicleLink(f"udpout:127.0.0.1:{sink.getsockname()[1]}")
    link.target_system, link.target_component = 1, 1
    with open(os.devnull, "w") as quiet:
        companion = Companion(config, link, out=quiet)
        vehicle = mavlink.MAVLink(None, 1, 1)
        latencies, cpu_times = [], []
        for k in range(frames):
            packets = _tick_packets(vehicle, 20 * k, 0.02 * k)
            for packet in packets[:-1]:
                for msg in link.conn.mav.parse_buffer(packet) or []:
                    companion.handle(msg)
            before = companion.setpoints
            cpu_start = time.thread_time()
            start = time.perf_counter()
            for msg in link.conn.mav.parse_buffer(packets[-1]) or []:  # the ATTITUDE
                companion.handle(msg)
            latencies.append(time.perf_counter() - start)
            cpu_times.append(time.thread_time() - cpu_start)
            assert companion.setpoints == before + 1
    link.close()
    sink.close()
    return latencies[100:], cpu_times[100:]  # after the start-up transient of the filters


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _cpu_seconds_tree(pid: int) -> float:
    """CPU seconds of a process and its live children (the cycle controller's planner)."""
    total = _cpu_seconds(pid)
    for task in Path(f"/proc/{pid}/task").iterdir():
        children = (task / "children").read_text().split() if (task / "children").exists() else []
        total += sum(_cpu_seconds_tree(int(child)) for child in children)
    return total


def process_round_trip_and_cpu(seconds: float = 10.0, preset: str = "case1-esc2") -> tuple[list[float], float, float]:
    from pymavlink import mavutil

    mavutil.set_dialect("ardupilotmega")
    mavlink = mavutil.mavlink
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "companion", "--preset", preset, "--connect",
                             f"udpin:127.0.0.1:{port}", "--wide-envelope"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1, source_component=1)
    try:
        deadline = time.monotonic() + 60  # the cycle controller builds its planner's solvers first
        seen = False
        while not seen and time.monotonic() < deadline:
            conn.mav.heartbeat_send(mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 15, 4)
            end = time.monotonic() + 0.2
            while time.monotonic() < end:
                m = conn.recv_match(blocking=True, timeout=0.05)
                if m is not None and m.get_type() == "HEARTBEAT":
                    seen = True
                elif m is not None and m.get_type() == "COMMAND_LONG":
                    conn.mav.command_ack_send(m.command, 0)
        if not seen:
            raise RuntimeError("the companion did not answer")
        round_trips, k = [], 0
        period = 1.0 / RATE_HZ
        start_wall = time.monotonic()
        cpu_start = None
        while time.monotonic() - start_wall < seconds + 1.0:
            tick_at = start_wall + k * period
            if k % RATE_HZ == 0:
                conn.mav.heartbeat_send(mavlink.MAV_TYPE_FIXED_WING, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 15, 4)
            packets = _tick_packets(conn.mav, 20 * k, 0.02 * k)
            sent_at = 0.0
            for packet in packets:
                sent_at = time.perf_counter()
                conn.write(packet)
            got = None
            while got is None and time.monotonic() < tick_at + period:
                m = conn.recv_match(blocking=True, timeout=max(0.0, tick_at + period - time.monotonic()))
                if m is None:
                    break
                if m.get_type() == "COMMAND_LONG":
                    conn.mav.command_ack_send(m.command, 0)
                if m.get_type() == "SET_ATTITUDE_TARGET" and m.time_boot_ms == 20 * k:
                    got = time.perf_counter() - sent_at
            if got is not None and k >= RATE_HZ:
                round_trips.append(got)
            if k == RATE_HZ:  # measure CPU after the first second (imports, start-up)
                cpu_start, wall_cpu_start = _cpu_seconds_tree(proc.pid), time.monotonic()
            k += 1
            time.sleep(max(0.0, start_wall + k * period - time.monotonic()))
        cpu = _cpu_seconds_tree(proc.pid) - cpu_start
        wall = time.monotonic() - wall_cpu_start
        return round_trips, cpu, wall
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        conn.close()


def cycle_cpu_in_flight(duration_s: float = 120.0) -> str:
    """The cycle controller's CPU per second of flight: a lockstep ``sitl run cycle`` (the bridge
    waits for each setpoint, so the companion does a real-time flight's work per vehicle second),
    from the companion's summary: its process from the first sample on, plus its planner's solves."""
    import json
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run([sys.executable, "-m", "sitl", "run", "cycle", "--duration", f"{duration_s:g}",
                               "--no-figures", "--out", tmp], cwd=ROOT, capture_output=True, text=True)
        path = Path(tmp) / "companion-summary.json"
        if not path.exists():  # the verdict does not matter here, the flight's work does
            return f"the cycle controller's CPU: no companion summary ({done.stdout.strip()[-200:]})"
        summary = json.loads(path.read_text())
    loop_cpu = summary["cpu_s"]
    solves = summary["controller_summary"]["solves"]
    flown = summary["flown_s"]
    share = (loop_cpu + solves["cpu_s"]) / flown
    return (f"the cycle controller (preset cycle) in a {flown:.0f} s lockstep flight: the 50 Hz process "
            f"{loop_cpu:.1f} CPU s + its planner's {solves['solves']} solves {solves['cpu_s']:.1f} CPU s "
            f"(median {solves['median_s']:.2f} s, p99 {solves['p99_s']:.2f} s wall) = {100 * share:.1f} % of one "
            f"core at real time (issue 23's bar <= 50 %; solve p99 < the 30 s re-plan interval)")


def main() -> list[str]:
    lat, cpu_per_frame = processing_latency()
    lines = [f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (other processes preempt this one)",
             f"processing (frame bytes in hand -> setpoint sent, in process), {len(lat)} frames: "
             f"median {1e6 * _percentile(lat, 0.5):.0f} us, p99 {1e6 * _percentile(lat, 0.99):.0f} us, "
             f"max {1e6 * max(lat):.0f} us (goal p99 < 1000 us)",
             f"processing CPU time per frame: median {1e6 * _percentile(cpu_per_frame, 0.5):.0f} us, "
             f"p99 {1e6 * _percentile(cpu_per_frame, 0.99):.0f} us"]
    rtt, cpu, wall = process_round_trip_and_cpu()
    lines.append(f"round trip over UDP loopback (ATTITUDE sent -> setpoint received), {len(rtt)} frames: "
                 f"median {1e6 * _percentile(rtt, 0.5):.0f} us, p99 {1e6 * _percentile(rtt, 0.99):.0f} us")
    lines.append(f"CPU at {RATE_HZ} Hz real time: {cpu:.2f} s over {wall:.1f} s = {100 * cpu / wall:.1f} % of one core "
                 f"(goal < 5 %)")
    lines.append(cycle_cpu_in_flight())
    return lines


if __name__ == "__main__":
    print("\n".join(main()))
