"""The cluster path as separate processes: a `dask scheduler` and two `dask worker`s on loopback run a
60-run campaign; one worker is killed (SIGKILL) in the middle. Every run is stored exactly once, none
is lost, and the report is produced."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from campaign_helpers import (ENV, REPO, campaign, free_port, rows, start_scheduler, start_worker, stop, stored,
                              wait_for_workers, write_spec)

from aa_tools.campaign import spec

SPEC = f"""
[campaign]
name = "cluster_test"
scenario = "{REPO}/scenarios/slip_in_lobe.toml"
seeds = {{first = 1, count = 15}}
timeout_s = 120
[set]
sim.duration_s = 40
[[axis]]
key = "rsl.update_hz"
list = [10, 100]
[[axis]]
key = "antenna.diameter_m"
list = [0.3, 0.6]
"""


def test_a_worker_killed_mid_campaign_loses_no_run_and_counts_none_twice(tmp_path, aa_sim):
    port = free_port()
    log = open(tmp_path / "dask.log", "w")
    scheduler = start_scheduler(port, log)
    w1, w2 = start_worker(port, log, "w1"), start_worker(port, log, "w2")
    run = None
    try:
        wait_for_workers(port, 2)
        path = write_spec(tmp_path / "cluster.toml", SPEC)
        results = str(tmp_path / "cluster.sqlite")
        run = subprocess.Popen([sys.executable, "-m", "aa_tools.campaign", "run", path, "-o", results,
                                "--scheduler", f"tcp://127.0.0.1:{port}", "--aa-sim", aa_sim, "--no-progress"],
                               stderr=subprocess.PIPE, text=True, env=ENV)
        deadline = time.monotonic() + 240
        while stored(results) < 10 and run.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        killed_at = stored(results)
        os.kill(w2.pid, signal.SIGKILL)
        w2.wait(timeout=30)
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
        assert 10 <= killed_at < 60, "the worker must die in the middle of the campaign"
        got = rows(results)
        ids = [g["run_id"] for g in got]
        assert len(ids) == 60 and len(set(ids)) == 60
        assert set(ids) == {r.run_id for r in spec.load(path).runs()}
        assert all(g["status"] == "ok" for g in got), [g for g in got if g["status"] != "ok"]
        workers = {g["worker"].rsplit(":", 1)[1] for g in got}
        assert workers == {str(w1.pid), str(w2.pid)}  # both ran runs; w1 the rest after w2 died
        after = got[killed_at + 4:]  # results of w2 still on their way when it died: at most a few
        assert after and all(g["worker"].endswith(f":{w1.pid}") for g in after)
        assert "60 runs stored" in err
        r = campaign("report", results, "-o", str(tmp_path / "report"))
        assert r.returncode == 0, r.stderr
        assert "report of 60 runs" in r.stderr and (tmp_path / "report" / "index.html").exists()
    finally:
        if run is not None and run.poll() is None:
            run.kill()
        stop(w1, w2, scheduler)
        log.close()
