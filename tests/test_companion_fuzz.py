"""Hostile input: a 10,000-datagram fuzz campaign against the companion's real link on UDP
loopback (every family counted by its reason, the flight answered throughout), signing
(unsigned, wrongly signed, replayed: refused and counted, the genuine vehicle never locked
out), and a 10 kHz flood against the companion process with its setpoint latency."""

from __future__ import annotations

import io
import os
import socket
import time
from collections import Counter

import pytest

os.environ.setdefault("MAVLINK20", "1")
from companion.app import Companion  # noqa: E402
from companion.config import load_config  # noqa: E402
from companion.link import MALFORMED_REASONS, VehicleLink, mavlink  # noqa: E402
from companion.signing import enable_signing  # noqa: E402
from sitl.run import fuzz  # noqa: E402


class Bench:
    """A real ``Companion`` on a real ``VehicleLink`` (udpin, loopback), a vehicle socket
    and an intruder socket, all in this process: counters are read between families."""

    def __init__(self, key: bytes | None = None) -> None:
        self.port = fuzz._free_port()
        config = load_config(preset="case1-esc2", overrides={"link": {"connect": f"udpin:127.0.0.1:{self.port}"}})
        self.link = VehicleLink(config["link"]["connect"])
        if key is not None:
            enable_signing(self.link.conn, key, rejected=self.link.rejected)
        self.companion = Companion(config, self.link, out=io.StringIO())
        self.vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.vehicle.bind(("127.0.0.1", 0))
        self.vehicle.setblocking(False)
        self.intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.mav = fuzz._mav(*fuzz.VEHICLE, key=key)
        self.rx = mavlink.MAVLink(None, 1, 1)
        self.t_ms, self.k = 0, 0
        self.answered, self.unanswered = 0, 0
        self.signed_heartbeats: list[bytes] = []
        self.send(self.heartbeat())
        hb, backlog = self.link.wait_vehicle(5.0)
        for msg in backlog:
            self.companion.handle(msg)

    def heartbeat(self) -> bytes:
        data = bytes(mavlink.MAVLink_heartbeat_message(1, 3, 0x81, 15, 4, 3).pack(self.mav))
        self.signed_heartbeats.append(data)
        return data

    def send(self, data: bytes, intruder: bool = False) -> None:
        (self.intruder if intruder else self.vehicle).sendto(data, ("127.0.0.1", self.port))

    def pump(self) -> None:
        while True:
            self.link.wait_readable(0.002)
            msgs = self.link.receive()
            if not msgs and not self._readable():
                return
            for msg in msgs:
                self.companion.handle(msg)

    def _readable(self) -> bool:
        import select

        return bool(select.select([self.link.conn.port], [], [], 0)[0])

    def tick(self) -> None:
        """One genuine frame; it must be answered with a setpoint stamped with it."""
        self.t_ms = 20 * self.k
        self.send(fuzz._tick(self.mav, self.t_ms, self.k))
        self.k += 1
        self.pump()
        stamps = []
        while True:
            try:
                data = self.vehicle.recv(65535)
            except BlockingIOError:
                break
            stamps += [m.time_boot_ms for m in self.rx.parse_buffer(data) or []
                       if m.get_type() == "SET_ATTITUDE_TARGET"]
        if self.t_ms in stamps:
            self.answered += 1
        else:
            self.unanswered += 1

    def counters(self) -> Counter:
        c = Counter(self.link.rejected)
        c.update({f"dropped.{k}": v for k, v in self.companion.assembler.drops.items()})
        c["malformed"] = self.link.malformed
        return c

    def close(self) -> None:
        self.link.close()
        self.vehicle.close()
        self.intruder.close()


def run_family(bench: Bench, name: str, make, count: int, seed: int, intruder: bool = False) -> Counter:
    before = bench.counters()
    sent = 0
    for _, data, _ in fuzz.campaign(count, seed, {name: make}, lambda: bench.t_ms):
        bench.send(data, intruder)
        sent += 1
        if sent % 25 == 0:
            bench.pump()
            bench.tick()  # the flight goes on between the junk
    bench.pump()
    bench.tick()
    after = bench.counters()
    return Counter({k: after[k] - before[k] for k in after if after[k] != before[k]})


EXPECTED = {"truncated": "truncated", "bad_crc": "bad_crc", "other_sender": "other_sender",
            "unknown_message": "unknown_message"}


def test_ten_thousand_hostile_datagrams_are_all_counted_by_reason_and_the_flight_goes_on():
    total = 0
    bench = Bench()
    try:
        for _ in range(10):
            bench.tick()
        for i, (name, make) in enumerate(fuzz.FAMILIES.items()):
            delta = run_family(bench, name, make, 1250, seed=i)
            total += 1250
            if name in EXPECTED:
                assert delta[EXPECTED[name]] == 1250, (name, delta)
            elif name == "random_bytes":  # one datagram may hold several broken frames
                assert delta["malformed"] >= 1250 and delta["bad_prefix"] >= 1200, delta
            else:  # hostile values from the vehicle itself: refused by the assembler
                assert delta["dropped.non_finite"] + delta["dropped.implausible"] == 1250, delta
                assert delta["dropped.non_finite"] > 300 and delta["dropped.implausible"] > 300
            assert delta["dropped.out_of_order"] == 0 and delta.get("dropped.stale", 0) == 0, (name, delta)
        delta = run_family(bench, "mixed", lambda rng, t: fuzz.FAMILIES[rng.choice(list(fuzz.FAMILIES))](rng, t),
                           700, seed=99, intruder=True)
        total += 700
        assert delta["foreign_address"] == 700, delta  # another address: refused before parsing
        assert bench.unanswered == 0 and bench.answered > 300  # every genuine frame got its setpoint
        assert bench.companion.link.conn.clients == {bench.link.peer}  # nobody else is sent setpoints
    finally:
        bench.close()
    assert total == 8200  # + 1800 signing datagrams below = the 10,000 campaign


def test_signing_refuses_unsigned_forged_and_replayed_frames_and_the_vehicle_stays_heard():
    key = bytes(range(32))
    bench = Bench(key=key)
    try:
        for _ in range(10):
            bench.tick()
        recorded = list(bench.signed_heartbeats)  # genuine signed frames, already seen: replays
        for i, (name, make) in enumerate(fuzz.signing_families(key, recorded).items()):
            delta = run_family(bench, name, make, 600, seed=10 + i)
            assert delta[name] == 600, (name, delta)
        assert bench.unanswered == 0 and bench.answered > 70
        assert bench.link.rejected["bad_signature"] == 600 and bench.link.rejected["replayed"] == 600
    finally:
        bench.close()


def test_a_10_khz_flood_leaves_the_companion_responsive():
    """The companion process under 10,000 datagrams/s for 1 s from the vehicle's own address
    (valid frames of other systems): all counted, every frame of the vehicle answered, and
    the median setpoint latency during the flood within a tick (20 ms). A companion that
    parsed the flood before its vehicle would answer late or not at all. The tail of the
    latency depends on the machine's load, so it is a benchmark's figure, not a bound here
    (p99 and frames later than a tick: ``python -m benchmarks fuzz``)."""
    import re

    r = fuzz.flood_latency(1.0, rate_hz=10_000, source="vehicle", family="other_sender", warmup_s=0.6)
    assert r["returncode"] == 0 and r["summary"] is not None
    assert int(re.search(r"rejected\.other_sender=(\d+)", r["summary"]).group(1)) == 10_000
    assert r["unanswered"] == 0 and len(r["during"]) >= 40, r
    assert fuzz.percentile(r["during"], 0.5) < 0.02
