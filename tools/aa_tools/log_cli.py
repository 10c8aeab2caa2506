"""aa-log: turn an aa-sim LCM log into CSV or a PNG of the run."""
from __future__ import annotations

import argparse
import csv
import io
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from aa_tools.lcmlog import flatten, read_log  # noqa: E402


def to_csv(log: str, channel: str, out: str) -> int:
    rows = [flatten(r.message) for r in read_log(log) if r.channel == channel]
    if not rows:
        print(f"aa-log: no messages on {channel} in {log}", file=sys.stderr)
        return 1
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    print(f"aa-log: {len(rows)} rows of {channel} -> {out}")
    return 0


def plant_samples(log: str):
    """pyplot (headless) and the log's AA_PLANT messages, or (None, []) with the error printed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plant = [r.message for r in read_log(log) if r.channel == "AA_PLANT"]
    if not plant:
        print(f"aa-log: no AA_PLANT messages in {log}", file=sys.stderr)
    return plt, plant


def plot(log: str, out: str) -> int:
    plt, plant = plant_samples(log)
    if not plant:
        return 1
    t = [m.utime * 1e-6 for m in plant]
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    axes[0].plot(t, [m.rsl_meas_dbm for m in plant], lw=0.6, label="measured")
    axes[0].plot(t, [m.rsl_true_dbm for m in plant], lw=1.2, label="true")
    axes[0].set_ylabel("RSL [dBm]")
    axes[0].legend(loc="best")
    axes[1].plot(t, [m.q_deg[0] for m in plant], label="q1 horizontal")
    axes[1].plot(t, [m.q_deg[1] for m in plant], label="q2 vertical")
    axes[1].plot(t, [m.pointing_error_deg for m in plant], "--", label="pointing error")
    axes[1].set_ylabel("angle [deg]")
    axes[1].legend(loc="best")
    axes[2].step(t, [m.relay_coil for m in plant], where="post", label="coil (1 = vertical)")
    axes[2].step(t, [m.relay_contact for m in plant], where="post", alpha=0.6, label="contact (2 = open)")
    axes[2].set_ylabel("relay")
    axes[2].set_yticks([0, 1, 2])
    axes[2].legend(loc="best")
    axes[3].plot(t, [m.drive_v for m in plant])
    axes[3].set_ylabel("drive [V]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(os.path.basename(log))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"aa-log: plot of {len(plant)} samples -> {out}")
    return 0


def default_aa_bench() -> str:
    """build/bin/aa-bench of this checkout, where tools/setup.sh builds it."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    return os.path.join(root, "build", "bin", "aa-bench")


def rsl_map(aa_bench: str, scenario: str, at_s: float, q1: tuple, q2: tuple, step_deg: float):
    """The true RSL over the joint grid at at_s (aa-bench rsl-map): q1 axis, q2 axis, rsl[q2][q1]."""
    cmd = [aa_bench, "rsl-map", scenario, "--at-s", f"{at_s:.3f}", "--q1-deg", f"{q1[0]:.3f}", f"{q1[1]:.3f}",
           "--q2-deg", f"{q2[0]:.3f}", f"{q2[1]:.3f}", "--step-deg", f"{step_deg:.4f}", "--csv", "-"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        raise ValueError(f"{' '.join(cmd)} failed: {done.stderr.strip()}")
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    q1s = sorted({float(r["q1_deg"]) for r in rows})
    q2s = sorted({float(r["q2_deg"]) for r in rows})
    rsl = [[0.0] * len(q1s) for _ in q2s]
    col = {v: i for i, v in enumerate(q1s)}
    row = {v: j for j, v in enumerate(q2s)}
    for r in rows:
        rsl[row[float(r["q2_deg"])]][col[float(r["q1_deg"])]] = float(r["rsl_dbm"])
    return q1s, q2s, rsl


def path_plot(log: str, scenario: str, out: str, aa_bench: str, margin_deg: float, cells: int) -> int:
    """The joint angles of the run drawn on the RSL map of the world at the log's end."""
    plt, plant = plant_samples(log)
    if not plant:
        return 1
    t = [m.utime * 1e-6 for m in plant]
    q1 = [m.q_deg[0] for m in plant]
    q2 = [m.q_deg[1] for m in plant]
    map_at_s = t[-1]
    # The path from the first move to the last: still stretches would squash the time scale.
    away_from_end = [i for i in range(len(t)) if abs(q1[i] - q1[-1]) + abs(q2[i] - q2[-1]) > 0.01]
    away_from_start = [i for i in range(len(t)) if abs(q1[i] - q1[0]) + abs(q2[i] - q2[0]) > 0.01]
    first = max(0, away_from_start[0] - 1) if away_from_start else 0
    end = min(len(t), (away_from_end[-1] if away_from_end else 0) + 2)
    t, q1, q2 = t[first:end], q1[first:end], q2[first:end]
    lo1, hi1 = min(q1) - margin_deg, max(q1) + margin_deg
    lo2, hi2 = min(q2) - margin_deg, max(q2) + margin_deg
    step = max(hi1 - lo1, hi2 - lo2) / cells
    mq1, mq2, rsl = rsl_map(aa_bench, scenario, map_at_s, (lo1, hi1), (lo2, hi2), step)
    fig, ax = plt.subplots(figsize=(9, 7))
    mesh = ax.pcolormesh(mq1, mq2, rsl, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="true RSL at these joint angles [dBm]")
    ax.plot(q1, q2, "-", color="white", lw=0.6, alpha=0.7)
    line = ax.scatter(q1, q2, c=t, s=3, cmap="autumn", label="joint angles over time")
    fig.colorbar(line, ax=ax, label="time [s]")
    ax.plot(q1[0], q2[0], "wo", ms=8, mec="k", label=f"start ({q1[0]:.1f}, {q2[0]:.1f}) deg")
    ax.plot(q1[-1], q2[-1], "w*", ms=14, mec="k", label=f"end ({q1[-1]:.1f}, {q2[-1]:.1f}) deg")
    ax.set_xlabel("q1 horizontal joint [deg]")
    ax.set_ylabel("q2 vertical joint [deg]")
    ax.set_aspect("equal")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"{os.path.basename(scenario)}: the joints' path on the true RSL map at t = {map_at_s:.0f} s")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"aa-log: path of {len(plant)} samples on a {len(mq1)} x {len(mq2)} RSL map -> {out}")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(prog="aa-log", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("csv", help="one channel of the log as CSV")
    c.add_argument("log")
    c.add_argument("--channel", default="AA_PLANT")
    c.add_argument("-o", "--output")
    p = sub.add_parser("plot", help="RSL, joint angles, relay and drive voltage over time, as PNG")
    p.add_argument("log")
    p.add_argument("-o", "--output")
    m = sub.add_parser("path", help="the joint angles drawn on the RSL map of the scenario's world, as PNG")
    m.add_argument("log")
    m.add_argument("--scenario", required=True, help="the scenario the log was recorded from")
    m.add_argument("--aa-bench", default=default_aa_bench(), help="aa-bench that draws the map (rsl-map)")
    m.add_argument("--margin-deg", type=float, default=2.0, help="map beyond the path's extent, deg")
    m.add_argument("--cells", type=int, default=300, help="map cells along its longer side")
    m.add_argument("-o", "--output")
    args = parser.parse_args()
    stem = os.path.splitext(args.log)[0]
    try:
        if args.command == "csv":
            return to_csv(args.log, args.channel, args.output or f"{stem}_{args.channel}.csv")
        if args.command == "path":
            return path_plot(args.log, args.scenario, args.output or f"{stem}_path.png", args.aa_bench,
                             args.margin_deg, args.cells)
        return plot(args.log, args.output or f"{stem}.png")
    except (OSError, ValueError) as error:
        print(f"aa-log: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
