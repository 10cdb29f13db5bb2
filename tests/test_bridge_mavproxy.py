"""A real ground station, MAVProxy, between the bridge and a companion-like pymavlink client.

MAVProxy connects to the bridge as its master; the test's client sits on MAVProxy's
``--out`` port and must see the vehicle, its mode and its parameters there, and its
setpoints, forwarded by MAVProxy, must reach the vehicle (NAV_CONTROLLER_OUTPUT.nav_roll).
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl.bridge.responder import Responder
from test_bridge_helpers import CALM_START, free_udp_port, write_config

ROOT = Path(__file__).resolve().parents[1]
MAVPROXY = shutil.which("mavproxy.py") or str(Path(sys.executable).with_name("mavproxy.py"))


def _stop(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)
    out = proc.stdout.read() if proc.stdout else ""
    return out


@pytest.mark.skipif(not Path(MAVPROXY).exists(), reason="MAVProxy is not installed (pip install MAVProxy)")
def test_mavproxy_sees_vehicle_mode_params_and_forwards_setpoints(tmp_path):
    master_port, out_port = free_udp_port(), free_udp_port()
    client = Responder(f"udpin:127.0.0.1:{out_port}", lambda t: 0.4)
    env = dict(os.environ, HOME=str(tmp_path))
    mavproxy = subprocess.Popen([sys.executable, MAVPROXY, f"--master=udpin:127.0.0.1:{master_port}",
                                 f"--out=udpout:127.0.0.1:{out_port}", "--daemon", "--non-interactive",
                                 f"--state-basedir={tmp_path}"],
                                cwd=tmp_path, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    config = write_config(tmp_path, CALM_START)
    bridge = subprocess.Popen([sys.executable, "-m", "sitl", "bridge", "--plant", "point-mass", "--connect",
                               f"udpout:127.0.0.1:{master_port}", "--config", str(config), "--duration", "60"],
                              cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        def vehicle_heartbeat():
            hb = client.last.get("HEARTBEAT")
            return hb is not None and hb.get_srcSystem() == 1 and hb.type == mavlink.MAV_TYPE_FIXED_WING

        assert client.run_until(vehicle_heartbeat, 30), "no vehicle HEARTBEAT through MAVProxy"
        hb = client.last["HEARTBEAT"]
        assert (hb.autopilot, hb.custom_mode) == (mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 5)  # FBWA
        # parameters, read through MAVProxy
        client.send(mavlink.MAVLink_param_request_read_message(1, 1, b"ROLL_LIMIT_DEG", -1))
        client.send(mavlink.MAVLink_param_request_read_message(1, 1, b"GUIDED_TIMEOUT", -1))
        values = client.params

        def got_params():
            return {"ROLL_LIMIT_DEG", "GUIDED_TIMEOUT"} <= set(values)

        assert client.run_until(got_params, 15, heartbeat_s=0.3), f"params seen: {values}"
        assert values["ROLL_LIMIT_DEG"] == 80.0 and values["GUIDED_TIMEOUT"] == 3.0
        # GUIDED and setpoints (answering every ATTITUDE), forwarded by MAVProxy to the vehicle
        client.set_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, 50000)
        client.set_interval(mavlink.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT, 100000)
        client.set_guided()

        def flying_the_setpoint():
            hb, nav = client.last.get("HEARTBEAT"), client.last.get("NAV_CONTROLLER_OUTPUT")
            if hb is not None and hb.get_srcSystem() == 1 and hb.custom_mode != 15:
                client.set_guided()
            return (hb is not None and hb.custom_mode == 15 and nav is not None
                    and abs(nav.nav_roll - math.degrees(0.4)) < 1e-3)

        assert client.run_until(flying_the_setpoint, 15), (
            f"nav_roll {getattr(client.last.get('NAV_CONTROLLER_OUTPUT'), 'nav_roll', None)}")
        acks = client.received.get("COMMAND_ACK", 0)
        assert acks >= 3  # our three commands were acknowledged back through MAVProxy
    finally:
        bridge_out = _stop(bridge)
        mavproxy_out = _stop(mavproxy)
        client.close()
    assert "bridge summary:" in bridge_out, mavproxy_out[-2000:]
    summary = [ln for ln in bridge_out.splitlines() if ln.startswith("bridge summary:")][0]
    setpoints = int(summary.split(" setpoints=")[1].split()[0])
    print(summary)
    assert setpoints > 0, summary
