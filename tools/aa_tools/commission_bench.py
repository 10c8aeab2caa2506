"""Commissioning from a rough bearing (issue 12), many seeds: the installer's error drawn
uniformly within +-MAX deg on each axis (the mount starts there, no last good position in
NV), COMMISSION with that bearing and RADIUS deg sent at 1 s; scenarios/commission_rough_bearing.toml
otherwise. Prints success (realigned, final loss <= 0.2 dB, no sidelobe), the time from the
command until the pointing loss is within 1 dB and stays there (median, 95th percentile),
relay switches and outage (median).

  .venv/bin/python -m aa_tools.commission_bench --seeds 200 [--aa-sim build/bin/aa-sim]
"""
from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "..", "scenarios", "commission_rough_bearing.toml")
FINAL_LOSS_DB = 0.2


def scenario_for(text: str, az_deg: float, el_deg: float, radius_deg: float) -> str:
    out = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        value = {"q1_init_deg": az_deg, "az_deg": az_deg, "q2_init_deg": el_deg, "el_deg": el_deg,
                 "radius_deg": radius_deg}.get(key)
        out.append(line if value is None else f"{key} = {value:.4f}")
    return "\n".join(out) + "\n"


def run_one(aa_sim: str, text: str, seed: int, max_deg: float, radius_deg: float, work: str) -> dict:
    rng = random.Random(seed * 7919 + 13)
    az, el = rng.uniform(-max_deg, max_deg), rng.uniform(-max_deg, max_deg)
    path = os.path.join(work, f"s{seed}.toml")
    with open(path, "w") as f:
        f.write(scenario_for(text, az, el, radius_deg))
    summary = os.path.join(work, f"s{seed}.json")
    result = subprocess.run([aa_sim, path, "-q", "--seed", str(seed), "--summary-json", summary],
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(result.stderr)
    with open(summary) as f:
        s = json.load(f)
    ok = s["outcome"] == "realigned" and s["final_loss_db"] <= FINAL_LOSS_DB and not s["sidelobe_lock"]
    return {"seed": seed, "az_deg": az, "el_deg": el, "success": ok, "time_s": s["realign_time_s"],
            "final_loss_db": s["final_loss_db"], "relay_switches": s["relay_switches"], "outage_s": s["outage_s"]}


def percentile(values: list[float], p: float) -> float:
    v = sorted(values)
    return v[round(p * (len(v) - 1))] if v else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--max-deg", type=float, default=15.0, help="the installer's error, per axis")
    ap.add_argument("--radius-deg", type=float, default=16.0, help="COMMISSION's search radius")
    ap.add_argument("--aa-sim", default=os.environ.get("AA_SIM", os.path.join(HERE, "..", "..", "build", "bin", "aa-sim")))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="write every run here")
    a = ap.parse_args()
    with open(SCENARIO) as f:
        text = f.read()
    with tempfile.TemporaryDirectory() as work, ThreadPoolExecutor(a.workers) as pool:
        runs = list(pool.map(lambda seed: run_one(a.aa_sim, text, seed, a.max_deg, a.radius_deg, work),
                             range(1, a.seeds + 1)))
    good = [r for r in runs if r["success"]]
    times = [r["time_s"] for r in good if r["time_s"] is not None]
    print(f"commission: error within +-{a.max_deg:g} deg per axis, radius {a.radius_deg:g} deg, {a.seeds} seeds")
    print(f"{'runs':>5} {'success':>8} {'median_s':>9} {'p95_s':>7} {'max_s':>7} {'loss_dB':>8} {'switches':>9} {'outage_s':>9}")
    print(f"{len(runs):5d} {100.0 * len(good) / len(runs):7.1f}% {percentile(times, 0.5):9.1f} {percentile(times, 0.95):7.1f} "
          f"{max(times, default=float('nan')):7.1f} {statistics.median(r['final_loss_db'] for r in runs):8.3f} "
          f"{statistics.median(r['relay_switches'] for r in runs):9.0f} {statistics.median(r['outage_s'] for r in runs):9.1f}")
    for r in runs:
        if not r["success"]:
            print(f"  failed: seed {r['seed']} error ({r['az_deg']:.2f}, {r['el_deg']:.2f}) deg, loss {r['final_loss_db']:.2f} dB")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(runs, f, indent=1)
    return 0 if len(good) == len(runs) else 1


if __name__ == "__main__":
    sys.exit(main())
