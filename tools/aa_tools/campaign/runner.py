"""One run: one aa-sim process with a timeout; whatever happens to it comes back as a result.

This module runs on the Dask workers. It uses the standard library only and the
client ships it to them (execute.ship_runner), so a worker needs Python, Dask
and an aa-sim at the task's path, not this repository.
"""
from __future__ import annotations

import ctypes
import json
import os
import shlex
import signal
import socket
import subprocess
import tempfile
import time


try:  # looked up here, not in the forked child (no dlopen between fork and exec)
    _PRCTL = ctypes.CDLL(None, use_errno=True).prctl
except (OSError, AttributeError):  # not Linux
    _PRCTL = None
_PR_SET_PDEATHSIG = 1


def _die_with_worker():
    """In the child: SIGKILL when the worker that started it dies (Linux), so no aa-sim outlives a cluster."""
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGKILL))


def command(aa_sim: str, scenario_path: str | None, sets, seed: int, args=()) -> list:
    """The aa-sim argument vector of a run (also the reproducing command line); args: more aa-sim options."""
    argv = [aa_sim]
    if scenario_path:
        argv.append(scenario_path)
    for s in sets:
        argv += ["--set", s]
    return argv + ["--seed", str(seed)] + list(args)


def command_text(argv) -> str:
    return shlex.join(argv)


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1][:500] if lines else ""


def _pick(summary: dict, metric: str):
    """A summary field by dotted name; lists and tables as JSON text, a missing field as None."""
    v = summary
    for part in metric.split("."):
        if not isinstance(v, dict) or part not in v:
            return None
        v = v[part]
    return json.dumps(v) if isinstance(v, (list, dict)) else v


def run(task: dict) -> dict:
    """task: aa_sim, scenario_text, sets, seed, args (optional), timeout_s, metrics.

    Returns status (ok | exit | crash | timeout | no_summary), exit_code, stderr_tail
    (stderr's last line, or what happened when it printed none), the metrics, wall_s, worker.
    """
    started = time.monotonic()
    result = {"worker": socket.gethostname() + ":" + str(os.getpid()), "metrics": {}}
    with tempfile.TemporaryDirectory(prefix="aa-campaign-") as tmp:
        scenario = None
        if task["scenario_text"]:
            scenario = os.path.join(tmp, "scenario.toml")
            with open(scenario, "w") as f:
                f.write(task["scenario_text"])
        summary_path = os.path.join(tmp, "summary.json")
        argv = command(task["aa_sim"], scenario, task["sets"], task["seed"], task.get("args", ())) + [
            "-q", "--summary-json", summary_path]
        # Its own process group, so that a timeout ends whatever it started too.
        try:
            proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                    start_new_session=True, preexec_fn=_die_with_worker)
        except OSError as e:
            result.update(status="exit", exit_code=127, stderr_tail=f"cannot start aa-sim: {e}")
            result["wall_s"] = time.monotonic() - started
            return result
        try:
            _, err = proc.communicate(timeout=task["timeout_s"])
            timed_out = False
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:  # it ended in the meantime
                pass
            _, err = proc.communicate()
            timed_out = True
        code = proc.returncode
        tail = _last_line(err or "")
        if timed_out:
            status, tail = "timeout", tail or f"no end after {task['timeout_s']:g} s (killed)"
        elif code < 0:
            name = signal.Signals(-code).name if -code in signal.valid_signals() else f"signal {-code}"
            status, tail = "crash", tail or f"killed by {name}"
        elif code != 0:
            status = "exit"
        else:
            try:
                with open(summary_path) as f:
                    summary = json.load(f)
                status = "ok"
                result["metrics"] = {m: _pick(summary, m) for m in task["metrics"]}
            except (OSError, ValueError) as e:
                status, tail = "no_summary", f"exit 0 but no summary: {e}"
        result.update(status=status, exit_code=code, stderr_tail=tail)
    result["wall_s"] = time.monotonic() - started
    return result
