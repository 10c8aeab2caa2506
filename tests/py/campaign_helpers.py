"""Helpers of the aa-campaign tests: specs, the CLI, a results file, Dask processes on loopback."""
from __future__ import annotations

import contextlib
import os
import socket
import sqlite3
import subprocess
import sys
import textwrap
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(REPO, "tools")
ENV = {**os.environ, "PYTHONPATH": TOOLS + os.pathsep + os.environ.get("PYTHONPATH", "")}
# The workers get no path to this repository: the run function reaches them by value.
WORKER_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
DASK = os.path.join(os.path.dirname(sys.executable), "dask")

if TOOLS not in sys.path:
    sys.path.insert(0, TOOLS)


def write_spec(path, body: str) -> str:
    path.write_text(textwrap.dedent(body))
    return str(path)


def campaign(*args, timeout=240, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aa_tools.campaign", *args], capture_output=True, text=True,
                          env=ENV, timeout=timeout, **kw)


def rows(results) -> list:
    db = sqlite3.connect(results)
    db.row_factory = sqlite3.Row
    out = [dict(r) for r in db.execute("SELECT * FROM runs")]
    db.close()
    return out


def stored(results) -> int:
    """Rows stored so far (0 while the campaign has not made its table yet)."""
    try:
        return len(rows(results))
    except sqlite3.OperationalError:
        return 0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_port(port: int, proc: subprocess.Popen, deadline_s: float = 60.0):
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        assert proc.poll() is None, f"the dask process exited: {proc.returncode}"
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1):
            return
        time.sleep(0.2)
    raise AssertionError(f"nothing listens on 127.0.0.1:{port}")


def start_scheduler(port: int, log) -> subprocess.Popen:
    proc = subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                            stdout=log, stderr=subprocess.STDOUT, env=ENV)
    _wait_for_port(port, proc)
    return proc


def start_worker(port: int, log, name: str) -> subprocess.Popen:
    # No nanny: the test's kill of this process is the worker's death, not a restart.
    return subprocess.Popen([DASK, "worker", f"tcp://127.0.0.1:{port}", "--host", "127.0.0.1", "--nthreads", "1",
                             "--no-nanny", "--no-dashboard", "--name", name], stdout=log, stderr=subprocess.STDOUT,
                            env=WORKER_ENV, cwd="/")


def wait_for_workers(port: int, n: int, deadline_s: float = 60.0):
    from distributed import Client

    with Client(f"tcp://127.0.0.1:{port}", timeout="30s") as c:
        c.wait_for_workers(n, timeout=deadline_s)


def stop(*procs: subprocess.Popen):
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
