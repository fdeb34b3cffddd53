"""Interrupts: SIGINT or SIGTERM to the parent process alone (as `timeout` or a batch system
sends them) stops a campaign's workers, writes the summary of what finished and exits 130; an
interrupted `auv-mj run` keeps a folder with what was simulated. Subprocesses, since signals
are the point; the timeouts only tell a hang from a slow machine."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

HANG = 120          # s: far beyond the few seconds a stop takes; only a hang reaches it


def _children(pid: int) -> set[int]:
    out = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.add(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _default_sigint():
    # a shell's background job inherits SIGINT ignored, and Python then keeps it so: the test
    # run may be such a job, the command under test must get Ctrl-C as a terminal gives it
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, cwd):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "auv_mj.cli", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)


def _wait_for(cond, proc, what):
    deadline = time.monotonic() + HANG
    while not cond():
        assert proc.poll() is None, f"exited early while waiting for {what}: {proc.communicate()}"
        assert time.monotonic() < deadline, f"never saw {what}"
        time.sleep(0.2)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_to_the_campaign_parent_alone_stops_workers_and_writes_the_summary(tmp_path, sig):
    out = tmp_path / "c"
    proc = _start(["campaign", "station_keeping", "--seeds", "4", "--workers", "2", "--out", str(out),
                   "--set", "duration=600", "--quiet"], tmp_path)
    workers = set()

    def started():           # the worker processes spawned
        workers.update(_children(proc.pid))
        return len(workers) >= 2
    _wait_for(started, proc, "the workers")
    time.sleep(3.0)          # into their runs
    workers.update(_children(proc.pid))
    proc.send_signal(sig)                      # the parent only, not its process group
    try:
        _, err = proc.communicate(timeout=HANG)
    except subprocess.TimeoutExpired:
        proc.kill()
        for pid in workers:
            os.kill(pid, signal.SIGKILL)
        pytest.fail("the campaign did not exit after the signal")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is True and s["per_scenario"]["station_keeping"]["n_missing"] == 4
    # (multiprocessing's resource tracker leaves on its own once the parent is gone: give it a moment)
    deadline = time.monotonic() + 30
    while [pid for pid in workers if _alive(pid)] and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [pid for pid in workers if _alive(pid)], "worker processes outlived the campaign"
    assert not list(out.rglob(".seed_*")), "a worker's half-written run folder was left behind"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_run_keeps_a_folder_with_what_was_simulated(tmp_path, sig):
    out = tmp_path / "r"
    proc = _start(["run", "station_keeping", "--out", str(out), "--set", "duration=100000", "--quiet"],
                  tmp_path)
    _wait_for(lambda: any(tmp_path.glob(".r.*/trajectory.csv")), proc, "the trajectory being written")
    time.sleep(3.0)                            # into the run
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=HANG)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the run did not exit after the signal")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and str(out) in err
    m = json.loads((out / "metrics.json").read_text())
    assert m["interrupted"] is True and m["failed"] is None and m["diverged"] is None
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert rows[0].startswith("t,x,y,z") and len(rows) > 2
    t_last = float(rows[-1].split(",")[0])
    assert m["sim_time_s"] == pytest.approx(t_last) and 0 < t_last < 100000
    assert (out / "scenario.toml").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"], "temporary or lock files left beside --out"
