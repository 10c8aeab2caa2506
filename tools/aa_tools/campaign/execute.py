"""Runs a campaign's missing runs on a Dask cluster and stores each as it finishes.

A run that fails (non-zero exit, crash, timeout, a summary it did not write,
or a task the cluster lost) is submitted once more; the second attempt's
result is stored, whatever it is, with the first one's in first_failure.
Every run is stored once: the client alone writes, and the store's primary
key refuses a second row.
"""
from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import time
from dataclasses import dataclass

import tempfile
import zipfile

from distributed import Client, LocalCluster, as_completed
from tqdm import tqdm

from . import runner
from .spec import Campaign
from .store import Store

MAX_ATTEMPTS = 2  # a failed run is retried once


@dataclass
class Outcome:
    total: int  # runs in the spec
    skipped: int  # already stored before this call
    stored: int  # stored by this call
    failed: int  # of those, status other than ok
    retried: int
    wall_s: float
    workers: int


@contextlib.contextmanager
def cluster_client(scheduler: str | None, workers: int):
    """A client of the scheduler at that address, or of a LocalCluster on loopback."""
    if scheduler:
        with Client(scheduler, timeout="30s") as client:
            yield client
        return
    # Worker processes with one thread each: every task is one aa-sim process. They start with
    # SIGINT ignored (and keep it so), so that Ctrl-C at a terminal reaches the client alone,
    # which stops the cluster in order. The HTTP servers listen on loopback, on a free port.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
    with cluster, Client(cluster) as client:
        yield client


def ship_runner(client):
    """Puts the run function's module on every worker, now and joining later (Client.upload_file: a
    zip on their sys.path), so that a worker needs Python and Dask, not a copy of this repository."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "aa_campaign_runner.zip")
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("aa_tools/__init__.py", "")
            z.writestr("aa_tools/campaign/__init__.py", "")
            z.write(runner.__file__, "aa_tools/campaign/runner.py")
        client.upload_file(path)  # load: puts the zip on sys.path


def _failure_text(result: dict) -> str:
    return f"{result['status']} (exit {result.get('exit_code')}): {result.get('stderr_tail', '')}"


def _lost(error: BaseException) -> dict:
    """A task the cluster could not run (its workers died, say) as a result."""
    return {"status": "lost", "exit_code": None, "stderr_tail": f"{type(error).__name__}: {error}"[:500],
            "metrics": {}, "wall_s": None, "worker": None}


def run_campaign(c: Campaign, store: Store, aa_sim: str, scheduler: str | None = None, workers: int | None = None,
                 progress: bool = True, timeout_s: float | None = None) -> Outcome:
    started = time.monotonic()
    runs = c.runs()
    done = store.done_ids()
    todo = [r for r in runs if r.run_id not in done]
    outcome = Outcome(total=len(runs), skipped=len(runs) - len(todo), stored=0, failed=0, retried=0, wall_s=0.0,
                      workers=0)
    if not todo:
        outcome.wall_s = time.monotonic() - started
        return outcome
    timeout_s = timeout_s or c.timeout_s
    with cluster_client(scheduler, workers or os.cpu_count() or 1) as client:
        outcome.workers = len(client.scheduler_info(n_workers=-1)["workers"])
        ship_runner(client)
        outstanding, attempts, first_failure = {}, {}, {}  # outstanding: future key -> (future, run)

        def submit(run):
            task = {"aa_sim": aa_sim, "scenario_text": run.scenario_text, "sets": list(run.sets), "seed": run.seed,
                    "args": list(run.args), "timeout_s": timeout_s, "metrics": c.metrics}
            attempts[run.run_id] = attempts.get(run.run_id, 0) + 1
            # pure=False: a retry is a new task, not the cached first one.
            future = client.submit(runner.run, task, pure=False, key=f"run-{run.run_id}-{attempts[run.run_id]}")
            outstanding[future.key] = (future, run)
            return future

        pending = as_completed([submit(r) for r in todo], with_results=True, raise_errors=False)
        bar = tqdm(total=len(runs), initial=outcome.skipped, unit="run", disable=not progress, file=sys.stderr,
                   smoothing=0.05, dynamic_ncols=True)
        try:
            for future, result in pending:
                _, run = outstanding.pop(future.key)
                if future.status == "error":
                    result = _lost(future.exception())
                if result["status"] != "ok" and attempts[run.run_id] < MAX_ATTEMPTS:
                    first_failure[run.run_id] = _failure_text(result)
                    outcome.retried += 1
                    pending.add(submit(run))
                    continue
                if store.add(run, result, attempts[run.run_id], first_failure.get(run.run_id), run.command_text(aa_sim)):
                    outcome.stored += 1
                    outcome.failed += result["status"] != "ok"
                bar.update(1)
                bar.set_postfix(failed=outcome.failed, retried=outcome.retried, refresh=False)
        finally:
            bar.close()
            # Ctrl-C: what is stored stays stored; the rest runs on the next call.
            client.cancel([f for f, _ in outstanding.values()])
    outcome.wall_s = time.monotonic() - started
    return outcome
