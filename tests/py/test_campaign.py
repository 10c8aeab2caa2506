"""aa-campaign: spec expansion, a LocalCluster campaign with runs that fail, crash, hang or fail once,
resumption (a rerun, Ctrl-C), and a `dask scheduler` + `dask worker` pair on loopback."""
from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from campaign_helpers import (DASK, ENV, REPO, campaign, free_port, rows, start_scheduler, start_worker, stop, stored,
                              wait_for_workers, write_spec)

from aa_tools.campaign import spec

BASE = os.path.join(REPO, "scenarios", "slip_in_lobe.toml")

# A short campaign: 2 reading rates x 2 seeds, the in-lobe slip at 15 s, 20 s simulated.
SMALL = f"""
[campaign]
name = "small"
scenario = "{BASE}"
timeout_s = 120
seeds = [1, 2]
metrics = ["outcome", "realign_time_s", "final_loss_db", "harmed", "faults"]
[set]
sim.duration_s = 20
[[axis]]
key = "rsl.update_hz"
list = [20, 100]
"""


def test_spec_expands_grid_list_random_and_seeds(tmp_path):
    path = write_spec(tmp_path / "s.toml", """
        [campaign]
        samples = 2
        seeds = {first = 5, count = 2}
        [set]
        sim.duration_s = 30
        [[axis]]
        key = "antenna.diameter_m"
        grid = {min = 0.3, max = 0.9, steps = 3}
        [[axis]]
        key = "rsl.update_hz"
        grid = {min = 1, max = 100, steps = 3, log = true}
        [[axis]]
        key = "link.polarization"
        list = ["H", "V"]
        [[axis]]
        key = "rsl.noise_db_rms"
        random = {min = 0.1, max = 1.5}
    """)
    runs = spec.load(path).runs()
    assert len(runs) == 3 * 3 * 2 * 2 * 2
    assert len({r.run_id for r in runs}) == len(runs)
    assert sorted({r.params["antenna.diameter_m"] for r in runs}) == [0.3, 0.6, 0.9]  # no 0.6000000000000001
    assert sorted({r.params["rsl.update_hz"] for r in runs}) == [1.0, 10.0, 100.0]
    assert {r.seed for r in runs} == {5, 6}
    noise = [r.params["rsl.noise_db_rms"] for r in runs]
    assert all(0.1 <= v <= 1.5 for v in noise) and len(set(noise)) == len(runs) // 2  # a draw is shared by the seeds
    first = runs[0]
    assert first.sets[0] == "sim.duration_s=30" and f"rsl.noise_db_rms={spec.value_text(noise[0])}" in first.sets
    # The same spec gives the same runs; one more list value leaves the others' ids as they were.
    assert [r.run_id for r in spec.load(path).runs()] == [r.run_id for r in runs]
    more = write_spec(tmp_path / "more.toml", open(path).read().replace('["H", "V"]', '["H", "V", "H"]'))
    with pytest.raises(spec.SpecError, match="same"):
        spec.load(more).runs()
    grown = write_spec(tmp_path / "grown.toml", open(path).read().replace("max = 0.9, steps = 3", "max = 1.2, steps = 4"))
    assert {r.run_id for r in runs} <= {r.run_id for r in spec.load(grown).runs()}


def test_a_scenario_axis_runs_each_base_scenario(tmp_path):
    path = write_spec(tmp_path / "sc.toml", f"""
        [[axis]]
        key = "scenario"
        list = ["{REPO}/scenarios/slip_in_lobe.toml", "../{os.path.basename(tmp_path)}/near.toml"]
        [[axis]]
        key = "rsl.update_hz"
        list = [10, 100]
    """)
    (tmp_path / "near.toml").write_text(open(os.path.join(REPO, "scenarios", "slip_near.toml")).read())
    runs = spec.load(path).runs()
    assert len(runs) == 4
    assert {r.scenario_path for r in runs} == {BASE, str(tmp_path / "near.toml")}
    assert all(not any(s.startswith("scenario=") for s in r.sets) for r in runs)  # not an aa-sim key
    assert len({r.run_id for r in runs}) == 4  # the same keys on two scenarios are two runs
    with pytest.raises(spec.SpecError, match="only a list"):
        write_spec(tmp_path / "bad.toml", '[[axis]]\nkey = "scenario"\ngrid = {min = 0, max = 1, steps = 2}\n')
        spec.load(str(tmp_path / "bad.toml"))


def test_a_bad_spec_is_one_line_and_exit_2(tmp_path):
    path = write_spec(tmp_path / "bad.toml", """
        [[axis]]
        key = "rsl.update_hz"
        grid = {min = 1, max = 100}
    """)
    r = campaign("run", path, "-o", str(tmp_path / "r.sqlite"))
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [f"aa-campaign: {path}: [[axis]] #1 (rsl.update_hz).grid: "
                                             "'steps' must be an integer >= 1"]


def test_local_cluster_stores_every_run_once_failures_as_results(tmp_path, aa_sim):
    # -2 km is out of range: aa-sim exits 2 with one line naming the key.
    path = write_spec(tmp_path / "c.toml", SMALL.replace("list = [20, 100]", "list = [20, 100]\n"
                                                         "[[axis]]\nkey = \"link.distance_km\"\nlist = [2, -2]"))
    results = str(tmp_path / "c.sqlite")
    r = campaign("run", path, "-o", results, "--workers", "2", "--aa-sim", aa_sim)
    assert r.returncode == 0, r.stderr
    assert "8 runs stored (4 failed, 4 retried), 0 already stored" in r.stderr
    assert "LocalCluster on 127.0.0.1, 2 workers" in r.stderr
    got = rows(results)
    assert len(got) == 8 and len({g["run_id"] for g in got}) == 8
    assert {g["run_id"] for g in got} == {x.run_id for x in spec.load(path).runs()}
    good = [g for g in got if g["link.distance_km"] == 2]
    bad = [g for g in got if g["link.distance_km"] == -2]
    for g in good:
        assert (g["status"], g["exit_code"], g["attempts"], g["first_failure"]) == ("ok", 0, 1, None)
        assert g["outcome"] in ("realigned", "failed") and g["final_loss_db"] >= 0 and g["faults"] == "[]"
    for g in bad:
        assert (g["status"], g["exit_code"], g["attempts"]) == ("exit", 2, 2)
        assert "link.distance_km: -2 is out of range" in g["stderr_tail"]
        assert g["first_failure"].startswith("exit (exit 2): ") and g["outcome"] is None
    # The stored command line reproduces the run.
    again = subprocess.run(bad[0]["command"], shell=True, capture_output=True, text=True, timeout=60)
    assert again.returncode == 2 and again.stderr.strip().splitlines()[-1] == bad[0]["stderr_tail"]
    again = subprocess.run(good[0]["command"] + " -q --summary-json " + str(tmp_path / "s.json"), shell=True,
                           timeout=60)
    import json
    assert again.returncode == 0
    assert json.load(open(tmp_path / "s.json"))["realign_time_s"] == good[0]["realign_time_s"]


FAKE_SIM = """#!/usr/bin/env bash
# aa-sim, except for rsl.offset_db: 1 crashes (SIGSEGV), 2 hangs, 3 fails on its first call only.
case " $* " in
  *" rsl.offset_db=1 "*) echo "about to crash" >&2; kill -SEGV $$ ;;
  *" rsl.offset_db=2 "*) sleep 600 ;;
  *" rsl.offset_db=3 "*)
    if [ ! -e "{marks}/flaky.done" ]; then
      touch "{marks}/flaky.done"; echo "aa-sim: flaky first attempt" >&2; exit 1
    fi ;;
esac
exec "{aa_sim}" "$@"
"""


def test_crash_hang_and_a_flaky_run_are_retried_once(tmp_path, aa_sim):
    fake = tmp_path / "fake-aa-sim"
    fake.write_text(FAKE_SIM.format(marks=tmp_path, aa_sim=aa_sim))
    fake.chmod(0o755)
    path = write_spec(tmp_path / "f.toml", SMALL.replace("seeds = [1, 2]", "seeds = [1]")
                      .replace("timeout_s = 120", "timeout_s = 3")
                      .replace("list = [20, 100]", "list = [100]\n[[axis]]\nkey = \"rsl.offset_db\"\n"
                                                   "list = [0, 1, 2, 3]"))
    results = str(tmp_path / "f.sqlite")
    r = campaign("run", path, "-o", results, "--workers", "2", "--aa-sim", str(fake))
    assert r.returncode == 0, r.stderr
    got = {g["rsl.offset_db"]: g for g in rows(results)}
    assert len(rows(results)) == 4
    assert (got[0]["status"], got[0]["attempts"]) == ("ok", 1)
    crash = got[1]
    assert (crash["status"], crash["exit_code"], crash["attempts"]) == ("crash", -signal.SIGSEGV, 2)
    assert crash["stderr_tail"] == "about to crash"
    hang = got[2]
    assert (hang["status"], hang["exit_code"], hang["attempts"]) == ("timeout", -signal.SIGKILL, 2)
    assert hang["stderr_tail"] == "no end after 3 s (killed)" and hang["wall_s"] < 30
    flaky = got[3]
    assert (flaky["status"], flaky["attempts"]) == ("ok", 2) and flaky["outcome"] is not None
    assert flaky["first_failure"] == "exit (exit 1): aa-sim: flaky first attempt"
    # No sleep outlived its timeout (the run's process group is killed).
    assert subprocess.run(["pgrep", "-f", "sleep 600"], capture_output=True).stdout == b""


def test_a_rerun_runs_only_what_is_not_stored(tmp_path, aa_sim):
    path = write_spec(tmp_path / "r.toml", SMALL)
    results = str(tmp_path / "r.sqlite")
    assert campaign("run", path, "-o", results, "--workers", "1", "--aa-sim", aa_sim).returncode == 0
    first = {g["run_id"]: g["finished_at"] for g in rows(results)}
    db = sqlite3.connect(results)
    gone = sorted(first)[:2]
    db.executemany("DELETE FROM runs WHERE run_id = ?", [(g,) for g in gone])
    db.commit()
    db.close()
    r = campaign("run", path, "-o", results, "--workers", "1", "--aa-sim", aa_sim)
    assert r.returncode == 0 and "2 runs stored (0 failed, 0 retried), 2 already stored" in r.stderr
    assert sorted(g["run_id"] for g in rows(results)) == sorted(first)
    r = campaign("run", path, "-o", results, "--aa-sim", aa_sim)
    assert r.returncode == 0 and "0 runs stored (0 failed, 0 retried), 4 already stored" in r.stderr


def test_ctrl_c_loses_nothing_stored(tmp_path, aa_sim):
    # Enough runs that the campaign cannot finish before the interrupt lands
    # (the small spec runs at about 25 runs/s: 40 runs were done in 1.6 s).
    seeds = 200
    total = 2 * seeds
    path = write_spec(tmp_path / "i.toml", SMALL.replace("seeds = [1, 2]", f"seeds = {{first = 1, count = {seeds}}}"))
    results = str(tmp_path / "i.sqlite")
    proc = subprocess.Popen([sys.executable, "-m", "aa_tools.campaign", "run", path, "-o", results, "--workers", "1",
                             "--aa-sim", aa_sim, "--no-progress"], stderr=subprocess.PIPE, text=True, env=ENV,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if stored(results) >= 3:
                break
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C at a terminal: the whole process group, workers too
        _, err = proc.communicate(timeout=60)
    finally:
        stop(proc)
    assert proc.returncode == 130, err
    kept = rows(results)
    assert 3 <= len(kept) < total and f"interrupted; {len(kept)} runs stored" in err
    assert "Traceback" not in err and "Error" not in err, err  # the client alone stops, in order
    r = campaign("run", path, "-o", results, "--aa-sim", aa_sim)
    assert r.returncode == 0 and f"{total - len(kept)} runs stored" in r.stderr
    final = rows(results)
    assert len(final) == total and len({g["run_id"] for g in final}) == total
    assert {g["run_id"]: g["finished_at"] for g in final if g["run_id"] in {k["run_id"] for k in kept}} == \
        {k["run_id"]: k["finished_at"] for k in kept}


def test_a_scheduler_and_a_worker_on_loopback(tmp_path, aa_sim):
    port = free_port()
    log = open(tmp_path / "dask.log", "w")
    scheduler = start_scheduler(port, log)
    worker = start_worker(port, log, "w1")
    try:
        wait_for_workers(port, 1)
        path = write_spec(tmp_path / "d.toml", SMALL)
        results = str(tmp_path / "d.sqlite")
        r = campaign("run", path, "-o", results, "--scheduler", f"tcp://127.0.0.1:{port}", "--aa-sim", aa_sim)
        assert r.returncode == 0, r.stderr
        assert f"on tcp://127.0.0.1:{port}" in r.stderr and "4 runs stored" in r.stderr and "1 workers" in r.stderr
        got = rows(results)
        assert len(got) == 4 and all(g["status"] == "ok" for g in got)
        assert len({g["worker"] for g in got}) == 1 and str(worker.pid) in got[0]["worker"]
    finally:
        stop(worker, scheduler)
        log.close()


def test_an_aa_sim_dies_with_its_worker(tmp_path):
    # A "worker" (a Python process running one run of a hanging aa-sim) is SIGKILLed: its aa-sim goes too.
    fake = tmp_path / "hang"
    fake.write_text("#!/bin/sh\nexec sleep 617\n")
    fake.chmod(0o755)
    worker = subprocess.Popen([sys.executable, "-c", "from aa_tools.campaign import runner; runner.run("
                               f"dict(aa_sim={str(fake)!r}, scenario_text='', sets=[], seed=1, timeout_s=600,"
                               " metrics=[]))"], env=ENV)
    def running_sleep(pid) -> bool:  # alive (not a zombie) and already the exec'd sleep
        try:
            return (open(f"/proc/{pid}/stat").read().split()[2] != "Z"
                    and open(f"/proc/{pid}/cmdline").read().startswith("sleep"))
        except OSError:
            return False

    sim_pid = None
    try:
        deadline = time.monotonic() + 60
        while sim_pid is None:
            assert time.monotonic() < deadline, "the fake aa-sim never started"
            time.sleep(0.1)
            children = subprocess.run(["pgrep", "-P", str(worker.pid)], capture_output=True, text=True).stdout.split()
            sim_pid = int(children[0]) if children and running_sleep(children[0]) else None
        worker.kill()
        worker.wait(timeout=30)
        deadline = time.monotonic() + 10
        while running_sleep(sim_pid):
            assert time.monotonic() < deadline, "the aa-sim outlived its worker"
            time.sleep(0.1)
    finally:
        stop(worker)
        if sim_pid is not None and running_sleep(sim_pid):
            os.kill(sim_pid, signal.SIGKILL)


def test_an_interrupt_just_after_a_runs_insert_leaves_no_phantom_in_the_count(tmp_path):
    """Ctrl-C landing between a run's INSERT and its commit: the run is not stored, and the
    count the interrupted campaign prints (done_ids) does not include it (it said 6 where 5
    were stored)."""
    from aa_tools.campaign.store import Store

    c = spec.load(write_spec(tmp_path / "s.toml", SMALL))
    store = Store(str(tmp_path / "s.sqlite"), c)

    class InterruptAfterExecute:
        def __init__(self, db):
            self.db = db

        def execute(self, *args):
            cur = self.db.execute(*args)
            if args[0].startswith("INSERT OR IGNORE INTO runs"):
                raise KeyboardInterrupt
            return cur

        def __getattr__(self, name):
            return getattr(self.db, name)

        def __enter__(self):
            return self.db.__enter__()

        def __exit__(self, *exc):
            return self.db.__exit__(*exc)

    real = store.db
    store.db = InterruptAfterExecute(real)
    run = c.runs()[0]
    with pytest.raises(KeyboardInterrupt):
        store.add(run, {"status": "ok", "metrics": {}}, 1, None, "aa-sim ...")
    store.db = real
    assert store.done_ids() == set()
    store.close()
    assert rows(str(tmp_path / "s.sqlite")) == []
