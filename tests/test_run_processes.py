"""`sitl run` end to end with real processes: output files, MAVProxy in the middle giving the
same verdict, and a companion killed or a process hung mid-run ending the run cleanly."""

from __future__ import annotations

import json
import os
import pty
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml

from sitl.run.figures import FIGURE_FILES
from sitl.run.tlog_reader import read_tlog

ROOT = Path(__file__).resolve().parents[1]

SHORT = {"description": "short point-mass flight for the process tests", "case": 1, "plant": "point-mass",
         "companion": {"preset": "case1-esc2"}, "duration_s": 3.0,
         "criteria": {"not_ditched": True, "max_abs_energy_drift": 0.5, "max_load_factor": 5.0}}


def scenario_file(tmp_path: Path, **changes) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(dict(SHORT, **changes)))
    return path


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    """Live processes whose command line contains ``text`` (the run's own out folder)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmd:
            found.append((int(entry.name), cmd))
    return found


def sitl_run(*args, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sitl", "run", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def direct(tmp_path_factory):
    """One run with stderr on a terminal (a pty), to see the progress display."""
    tmp = tmp_path_factory.mktemp("direct")
    out = tmp / "out"
    leader, follower = pty.openpty()
    try:
        proc = subprocess.run([sys.executable, "-m", "sitl", "run", str(scenario_file(tmp, lockstep_timeout_s=10.0)), "--out", str(out)],
                              cwd=ROOT, stdout=subprocess.PIPE, stderr=follower, text=True, timeout=120)
        os.close(follower)
        follower = None
        terminal = b""
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # EIO: the writer side is closed and drained
                break
            if not chunk:
                break
            terminal += chunk
    finally:
        os.close(leader)
        if follower is not None:
            os.close(follower)
    proc.stderr = terminal.decode(errors="replace")
    return out, proc


def test_a_run_writes_tlog_report_and_figures(direct):
    out, proc = direct
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert len(proc.stdout.strip().splitlines()) == 1 and proc.stdout.startswith("PASS scenario:")
    assert "x real time" in proc.stderr and "/ 3 s" in proc.stderr  # stderr is a terminal: progress
    report = json.loads((out / "report.json").read_text())
    assert report["verdict"] == "pass" and report["error"] is None
    m = report["metrics"]
    for key in ("e0", "e_end", "e_min", "e_max", "drift_rel", "z_range", "V_range", "phi_range", "n_max",
                "ditch_time", "aloft_s"):
        assert key in m
    assert m["flown_s"] == pytest.approx(3.0, abs=0.03)
    link = report["link"]
    assert isinstance(link["missed_frames"], int) and link["envelope_interventions"]["total"] >= 0
    assert link["real_time_factor"] > 0 and {c["criterion"] for c in report["criteria"]} == {
        "not_ditched", "max_abs_energy_drift", "max_load_factor"}
    log = read_tlog(out / "flight.tlog")
    assert log.has("SET_ATTITUDE_TARGET") and log.has("ATTITUDE")  # both directions
    for name in FIGURE_FILES:
        assert (out / name).stat().st_size > 10_000
    assert not processes_mentioning(str(out))


def test_mavproxy_in_the_middle_gives_the_same_verdict(direct, tmp_path):
    out_direct, proc_direct = direct
    out = tmp_path / "via"
    # a long lockstep timeout: on a loaded machine a frame timed out is a different flight,
    # which is not what this test is about (the route)
    proc = sitl_run(scenario_file(tmp_path, lockstep_timeout_s=10.0), "--out", out, "--via-mavproxy", "--no-figures")
    assert proc.returncode == proc_direct.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == ""  # not a terminal: no progress display
    via = json.loads((out / "report.json").read_text())
    straight = json.loads((out_direct / "report.json").read_text())
    assert "mavproxy" in via["commands"] and via["returncodes"]["mavproxy"] is not None
    assert via["verdict"] == straight["verdict"]
    # lockstep, with the vehicle starting in GUIDED: the route changes nothing in the flight
    for key in ("e0", "e_end", "e_min", "e_max", "z_range", "V_range", "phi_range"):
        assert via["metrics"][key] == straight["metrics"][key], key
    assert not processes_mentioning(str(out))


def _start_and_wait_for_flight(tmp_path: Path, **changes) -> tuple[subprocess.Popen, Path]:
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "sitl", "run", str(scenario_file(tmp_path, **changes)),
                             "--out", str(out), "--no-figures"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    tlog = out / "flight.tlog"
    deadline = time.monotonic() + 60
    while not (tlog.exists() and tlog.stat().st_size > 30_000):
        assert proc.poll() is None and time.monotonic() < deadline, "the flight did not start"
        time.sleep(0.05)
    return proc, out


def _pid_of(out: Path, role_marker: str) -> int:
    pids = [pid for pid, cmd in processes_mentioning(str(out)) if role_marker in cmd]
    assert len(pids) == 1, processes_mentioning(str(out))
    return pids[0]


BREAKS = {  # how a run is broken mid-flight: (process marker, signal, words expected in the error)
    "companion killed": ("-m companion", signal.SIGKILL, "companion killed by SIGKILL"),
    "bridge hung": ("sitl bridge", signal.SIGSTOP, "bridge hung"),
    "companion hung": ("-m companion", signal.SIGSTOP, "companion hung"),
}


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    """The three broken runs, concurrently (each a 60 s flight broken after ~1 s)."""

    def one(name):
        marker, sig, _ = BREAKS[name]
        tmp = tmp_path_factory.mktemp(name.replace(" ", "-"))
        proc, out = _start_and_wait_for_flight(tmp, duration_s=60.0, timeouts={"stall_s": 1.5, "stop_s": 2.0})
        os.kill(_pid_of(out, marker), sig)
        stdout, stderr = proc.communicate(timeout=60)
        return name, (proc.returncode, stdout + stderr, out)

    with ThreadPoolExecutor(max_workers=len(BREAKS)) as pool:
        return dict(pool.map(one, BREAKS))


@pytest.mark.parametrize("name", list(BREAKS))
def test_a_broken_run_names_the_culprit_and_stops_everything(broken, name):
    returncode, output, out = broken[name]
    words = BREAKS[name][2]
    assert returncode == 1 and words in output.splitlines()[0], output
    report = json.loads((out / "report.json").read_text())
    assert words in report["error"] and report["verdict"] == "fail"
    assert all(code is not None for code in report["returncodes"].values())  # both were stopped
    assert not processes_mentioning(str(out))
    assert len(read_tlog(out / "flight.tlog").get("ATTITUDE")) > 20  # the tlog so far is kept


def test_killing_sitl_run_itself_leaves_nothing_running(tmp_path):
    proc, out = _start_and_wait_for_flight(tmp_path, duration_s=60.0)
    proc.kill()  # SIGKILL: no cleanup code of ours runs; the children get SIGTERM from the kernel
    proc.communicate(timeout=30)
    deadline = time.monotonic() + 10
    while processes_mentioning(str(out)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not processes_mentioning(str(out))
    assert len(read_tlog(out / "flight.tlog").get("ATTITUDE")) > 20


def test_demo_flies_the_cycle_scenario_on_jsbsim_and_says_where_the_files_are(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.run([sys.executable, "-m", "sitl", "demo", "--out", str(out), "--duration", "2"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    said = {line.split(":", 1)[0]: line.split(":", 1)[1].strip() for line in proc.stdout.splitlines()
            if line.startswith(("tlog:", "report:", "figure:"))}
    assert Path(said["tlog"]) == out / "flight.tlog" and Path(said["report"]).is_file()
    report = json.loads((out / "report.json").read_text())
    assert report["config"]["plant"] == "jsbsim" and report["config"]["wind_name"] == "logistic"
    assert report["metrics"]["flown_s"] == pytest.approx(2.0, abs=0.03)
    names = sorted(Path(p).name for p in report["files"]["figures"])
    assert names == sorted(FIGURE_FILES + ("adaptation.png",))  # the plan it adopted at 1 s, as values


# -- planned faults: a companion killed and restarted, a vehicle that reboots ------------------
HIGH = {"description": "point mass, case-1 ESC2 from 60 m: stays up for minutes whatever the bank",
        "case": 1, "plant": "point-mass", "initial": {"z": 60.0}, "companion": {"preset": "case1-esc2"},
        "lockstep_timeout_s": 0.02, "criteria": {"not_ditched": True}}


def test_companion_killed_mid_flight_and_restarted_the_flight_goes_on(tmp_path):
    """kill -9 at t = 4 s: the vehicle falls back to wings level after GUIDED_TIMEOUT (0.5 s here)
    while the bridge keeps stepping on missed frames; a new companion waits for telemetry, asks for
    its streams and GUIDED again, takes over from the flown bank at <= 60 deg/s, and the flight
    goes on to the end; the tlog holds both companions' parts, readable throughout."""
    from sitl.run.tlog_reader import read_messages

    out = tmp_path / "out"
    proc = sitl_run("faults-point-mass-restart", "--out", out, "--no-figures")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["metrics"]["aloft_s"] == pytest.approx(8.0, abs=0.03) and report["error"] is None
    killed, started = report["events"]
    assert killed["vehicle_time_s"] >= 4.0 and started["wall_after_kill_s"] >= 0.5
    assert report["returncodes"]["companion-1"] == -signal.SIGKILL and report["returncodes"]["companion"] == 0
    r = report["companion_restart"]
    assert r["outage_s"] > 0.5 and r["restarted"]  # longer than GUIDED_TIMEOUT...
    assert report["link"]["guided_timeouts_at_s"] == [pytest.approx(r["last_setpoint_s"] + 0.5, abs=0.021)]
    assert r["nav_roll_after_deg"] == 0.0  # ...so the new companion found it flying wings level
    assert report["link"]["missed_frames"] >= 25  # the bridge stepped on without a companion
    assert r["first_jump_deg"] < 0.6 and r["max_rate_deg_s"] <= 60.0 + 1e-6  # no bank jump
    second = (out / "companion-2.log").read_text()
    assert "streams at 50 Hz by SET_MESSAGE_INTERVAL" in second and "GUIDED requested: ack result 0" in second
    assert "envelope: handover engaged" in second
    messages, bad = read_messages(out / "flight.tlog")
    assert bad == 0  # the killed companion's part ends on a whole record; the new one appends
    heartbeats = [m._timestamp for m in messages if m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 191]
    assert max(b - a for a, b in zip(heartbeats, heartbeats[1:])) > 0.5  # the gap between the two companions


def test_vehicle_reboot_the_companion_resynchronises_and_never_answers_in_the_old_time_base(tmp_path):
    from sitl.run.tlog_reader import read_messages

    path = tmp_path / "reboot.yaml"
    path.write_text(yaml.safe_dump(dict(HIGH, duration_s=9.0, bridge={
        "reboot": {"at_s": [6.0], "silent_s": 0.5, "mode": "FBWA"}})))
    out = tmp_path / "out"
    proc = sitl_run(path, "--out", out, "--no-figures")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["link"]["vehicle_reboots"] == 1 and report["companion_summary"]["reboots"] == 1
    assert report["metrics"]["flown_s"] == pytest.approx(9.0, abs=0.05)  # the reader continues the clock
    messages, _ = read_messages(out / "flight.tlog")
    frames = [(i, m.time_boot_ms) for i, m in enumerate(messages)
              if m.get_type() == "ATTITUDE" and m.get_srcComponent() == 1]
    reboot_at = next(i for (i, t), (_, prev) in zip(frames[1:], frames) if t < prev - 5000)
    new_base = {t for i, t in frames if i >= reboot_at}
    after = [m for m in messages[reboot_at:] if m.get_type() == "SET_ATTITUDE_TARGET"]
    assert len(after) > 100 and all(m.time_boot_ms in new_base for m in after)  # no old stamp after it
    assert max(m.time_boot_ms for m in after) < 3100  # the new clock: 0.5 s silence + 2.5 s flown
    companion = (out / "companion.log").read_text()
    assert "vehicle rebooted" in companion and companion.count("streams at 50 Hz by SET_MESSAGE_INTERVAL") == 2
    bridge = (out / "bridge.log").read_text()
    assert "vehicle reboot at t=6.000 s" in bridge and bridge.rindex("mode FBWA -> GUIDED") > bridge.index("reboot")
    assert report["link"]["envelope_interventions"]["by_guard"]["handover"]["count"] >= 1
