"""aa-campaign: run a campaign spec on Dask, list its runs, export its results.

    aa-campaign run SPEC.toml [-o RESULTS.sqlite] [--scheduler tcp://HOST:8786] [--workers N] [--aa-sim PATH]
    aa-campaign list SPEC.toml            # the runs, one aa-sim command line each, without running them
    aa-campaign report RESULTS.sqlite -o DIR [--class-by COLUMN]   # plots and DIR/index.html
    aa-campaign export RESULTS.sqlite -o RESULTS.csv
    aa-campaign bench SPEC.toml [--workers 1,2]   # the whole spec afresh per worker count: runs/s side by side

Exit codes: 0 every run stored (failed runs are results too), 1 a run was not
stored, 2 a bad spec or arguments or no scheduler at --scheduler, 130 Ctrl-C.
"""
from __future__ import annotations

import argparse
import csv
import os
import sys

from . import spec
from .store import Store

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def aa_sim_path(arg: str | None, campaign: spec.Campaign) -> str:
    """--aa-sim, else $AA_SIM, else the spec's aa_sim, else this checkout's build/bin/aa-sim; absolute,
    as the workers see it (on a cluster, every worker needs aa-sim at that path)."""
    path = arg or os.environ.get("AA_SIM") or campaign.aa_sim or os.path.join(REPO, "build", "bin", "aa-sim")
    return os.path.abspath(path)


def default_results(spec_path: str) -> str:
    return os.path.join("out", os.path.splitext(os.path.basename(spec_path))[0] + ".sqlite")


def cmd_run(a) -> int:
    from .execute import run_campaign  # Dask only where it is used

    c = spec.load(a.spec)
    aa_sim = aa_sim_path(a.aa_sim, c)
    if not a.scheduler and not os.access(aa_sim, os.X_OK):
        print(f"aa-campaign: no aa-sim at {aa_sim} (build it, or --aa-sim PATH)", file=sys.stderr)
        return 2
    results = a.output or default_results(a.spec)
    os.makedirs(os.path.dirname(os.path.abspath(results)), exist_ok=True)
    store = Store(results, c)
    where = a.scheduler or f"LocalCluster on 127.0.0.1, {a.workers or os.cpu_count()} workers"
    print(f"aa-campaign: {c.name}: {len(c.runs())} runs on {where} -> {results}", file=sys.stderr)
    try:
        o = run_campaign(c, store, aa_sim, scheduler=a.scheduler, workers=a.workers, progress=not a.no_progress,
                         timeout_s=a.timeout)
    except OSError as e:  # no scheduler at that address (distributed's connection time-out is an OSError)
        if not a.scheduler:
            raise
        print(f"aa-campaign: cannot reach the scheduler at {a.scheduler}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        n = len(store.done_ids())
        print(f"aa-campaign: interrupted; {n} runs stored in {results} (run again to go on)", file=sys.stderr)
        return 130
    finally:
        store.close()
    rate = o.stored / o.wall_s if o.wall_s > 0 else 0.0
    print(f"aa-campaign: {o.stored} runs stored ({o.failed} failed, {o.retried} retried), {o.skipped} already stored; "
          f"{o.wall_s:.1f} s wall, {rate:.2f} runs/s on {o.workers} workers", file=sys.stderr)
    return 0 if o.skipped + o.stored == o.total else 1


def cmd_list(a) -> int:
    c = spec.load(a.spec)
    aa_sim = aa_sim_path(a.aa_sim, c)
    for r in c.runs():
        print(r.run_id, r.command_text(aa_sim))
    return 0


def cmd_report(a) -> int:
    from .report import write_report  # matplotlib only where it is used

    try:
        r = write_report(a.results, a.output, a.class_by)
    except ValueError as e:
        print(f"aa-campaign: {e}", file=sys.stderr)
        return 2
    print(f"aa-campaign: report of {r['runs']} runs ({r['succeeded']} succeeded) -> "
          f"{os.path.join(a.output, 'index.html')}", file=sys.stderr)
    return 0


def cmd_bench(a) -> int:
    """Throughput: the spec run afresh (a scratch results file) on a LocalCluster of each size."""
    import tempfile

    from .execute import run_campaign

    c = spec.load(a.spec)
    aa_sim = aa_sim_path(a.aa_sim, c)
    counts = [int(x) for x in a.workers.split(",")]
    print(f"aa-campaign bench: {c.name}, {len(c.runs())} runs, LocalCluster on 127.0.0.1; wall includes the "
          "cluster's start")
    print(f"{'workers':>7} {'runs':>5} {'failed':>6} {'wall_s':>8} {'runs/s':>7} {'vs ' + str(counts[0]):>6}")
    base = None
    for n in counts:
        with tempfile.TemporaryDirectory() as tmp:
            store = Store(os.path.join(tmp, "bench.sqlite"), c)
            o = run_campaign(c, store, aa_sim, workers=n, progress=False)
            store.close()
        rate = o.stored / o.wall_s
        base = base or rate
        print(f"{n:>7} {o.stored:>5} {o.failed:>6} {o.wall_s:>8.1f} {rate:>7.2f} {rate / base:>5.2f}x")
    return 0


def cmd_export(a) -> int:
    store = Store(a.results)
    rows = store.rows()
    store.close()
    with open(a.output, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["run_id"])
        w.writeheader()
        w.writerows(rows)
    print(f"aa-campaign: {len(rows)} runs -> {a.output}", file=sys.stderr)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="aa-campaign", description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the spec's runs not yet stored")
    r.add_argument("spec")
    r.add_argument("-o", "--output", help="results file (SQLite); default out/SPEC_NAME.sqlite")
    r.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://HOST:8786 "
                                       "(default: a LocalCluster on loopback)")
    r.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    r.add_argument("--aa-sim", help="aa-sim binary (default: $AA_SIM, the spec's aa_sim, build/bin/aa-sim)")
    r.add_argument("--timeout", type=float, help="seconds per run (default: the spec's timeout_s)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(fn=cmd_run)
    ls = sub.add_parser("list", help="print the spec's runs (id and aa-sim command line)")
    ls.add_argument("spec")
    ls.add_argument("--aa-sim")
    ls.set_defaults(fn=cmd_list)
    rp = sub.add_parser("report", help="plots and an index.html of a results file")
    rp.add_argument("results")
    rp.add_argument("-o", "--output", required=True, help="directory")
    rp.add_argument("--class-by", help="column whose values are the CDFs' classes (default: the spec's, "
                                       "else the scenario axis)")
    rp.set_defaults(fn=cmd_report)
    b = sub.add_parser("bench", help="runs per second of the spec on LocalClusters of each size")
    b.add_argument("spec")
    b.add_argument("--workers", default="1,2", help="worker counts, comma-separated (default 1,2)")
    b.add_argument("--aa-sim")
    b.set_defaults(fn=cmd_bench)
    e = sub.add_parser("export", help="results as CSV")
    e.add_argument("results")
    e.add_argument("-o", "--output", required=True)
    e.set_defaults(fn=cmd_export)
    a = p.parse_args(argv)
    try:
        return a.fn(a)
    except spec.SpecError as e:
        print(f"aa-campaign: {e}", file=sys.stderr)
        return 2
