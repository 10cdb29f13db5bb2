"""Helpers shared by the bridge's tests (no tests here): free ports, config files, an in-process bridge."""

from __future__ import annotations

import socket
import threading
import time
from pathlib import Path
from typing import Any

import yaml

from sitl.bridge.cli import build
from sitl.bridge.responder import Responder

# A gentle start: level flight at 30 m, about a minute of wings-level glide above the sea.
CALM_START = {"initial": {"x": 0.0, "y": 0.0, "z": 30.0, "V": 12.0, "gamma": 0.0, "psi": 0.3}}

ALL_STREAMED_IDS = (0, 1, 2, 30, 32, 33, 62, 74, 168)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_config(tmp_path: Path, overrides: dict[str, Any], name: str = "bridge.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(overrides))
    return path


class ThreadedBridge:
    """The real bridge (plant, vehicle, UDP link, loop) run in a thread of the test process."""

    def __init__(self, tmp_path: Path, overrides: dict[str, Any], lockstep: bool = True,
                 duration_s: float | None = 2.0, plant: str = "point-mass", wind: str = "logistic") -> None:
        self.port = free_udp_port()
        self.client = Responder(f"udpin:127.0.0.1:{self.port}")
        self.client.answer = False
        config = write_config(tmp_path, overrides)
        self.bridge = build(plant, wind, f"udpout:127.0.0.1:{self.port}", lockstep, duration_s, config)
        self.summary = None
        self._pending: list[Any] = []
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        try:
            self.summary = self.bridge.run()
        except BaseException as err:  # surfaced by finish()
            self.error = err

    def next_frame(self, timeout_s: float = 3.0) -> dict[str, Any]:
        """The messages of one telemetry frame, up to and including its ATTITUDE."""
        frame: dict[str, Any] = {}
        end = time.monotonic() + timeout_s
        while True:
            while self._pending:
                msg = self._pending.pop(0)
                frame[msg.get_type()] = msg
                if msg.get_type() == "ATTITUDE":
                    return frame
            if time.monotonic() > end:
                raise AssertionError(f"no ATTITUDE within {timeout_s} s (got {sorted(frame)})")
            self._pending.extend(self.client.poll(0.05))

    def handshake(self) -> dict[str, Any]:
        """Wait for the first frame (udpin learns the bridge's address from it), answer with a HEARTBEAT."""
        frame = self.next_frame()
        self.client.heartbeat()
        return frame

    def finish(self, timeout_s: float = 10.0):
        """Keep the client polling (and answering, if it does) until the flight ends."""
        end = time.monotonic() + timeout_s
        while self.thread.is_alive() and time.monotonic() < end:
            self.client.poll(0.02)
        assert not self.thread.is_alive(), "bridge thread did not end"
        if self.error is not None:
            raise self.error
        self.bridge.close()
        self.client.close()
        return self.summary

    def stop(self) -> None:
        self.bridge.request_stop("test")
        self.thread.join(5.0)
        self.bridge.close()
        self.client.close()
