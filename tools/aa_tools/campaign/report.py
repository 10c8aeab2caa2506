"""aa-campaign report: plots of a campaign's results and an index.html that shows them.

  heatmaps.png  success rate and median realign time against beamwidth (hpbw_deg), reading rate
                (rsl.update_hz) and noise (rsl.noise_db_rms), a pair of them per row: those that vary
  cdf.png       CDFs of realign time per class (the scenario axis, or --class-by COLUMN)
  index.html    the counts, both figures and the worst runs with the aa-sim command that reproduces each

A run succeeds when aa-sim ran (status ok) and its outcome is one of the
spec's [report] success outcomes (default: realigned).
"""
from __future__ import annotations

import html
import itertools
import json
import math
import os
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .store import Store  # noqa: E402

# The report's dimensions: column, label.
DIMENSIONS = [("hpbw_deg", "beamwidth HPBW [deg]"), ("rsl.update_hz", "reading rate [Hz]"),
              ("rsl.noise_db_rms", "reading noise [dB rms]")]
MAX_CATEGORIES = 8  # more distinct values than this are binned
BINS = 6
WORST = 20


def _bins(values: list):
    """Edges and labels of a dimension: its values when few, else 6 bins, log-spaced when the values
    span over a decade and crowd at the low end as a log-uniform draw does (median below a quarter
    of the range), linear otherwise."""
    distinct = sorted(set(values))
    if len(distinct) <= MAX_CATEGORIES:
        return None, [f"{v:.3g}" for v in distinct], distinct
    lo, hi = distinct[0], distinct[-1]
    if lo > 0 and hi / lo > 10 and statistics.median(values) < lo + (hi - lo) / 4:
        edges = np.geomspace(lo, hi, BINS + 1)
    else:
        edges = np.linspace(lo, hi, BINS + 1)
    labels = [f"{a:.3g}-{b:.3g}" for a, b in zip(edges[:-1], edges[1:])]
    return edges, labels, None


def _index(v, edges, distinct) -> int:
    if edges is None:
        return distinct.index(v)
    return min(int(np.searchsorted(edges, v, side="right")) - 1, len(edges) - 2)


def _grid(runs, x, y, value):
    """A matrix over the bins of columns x and y of value(runs in the cell); NaN where no run falls."""
    ex, lx, dx = _bins([r[x] for r in runs])
    ey, ly, dy = _bins([r[y] for r in runs])
    cells = {}
    for r in runs:
        cells.setdefault((_index(r[y], ey, dy), _index(r[x], ex, dx)), []).append(r)
    m = np.full((len(ly), len(lx)), np.nan)
    counts = np.zeros_like(m, dtype=int)
    for (i, j), rs in cells.items():
        m[i, j] = value(rs)
        counts[i, j] = len(rs)
    return m, counts, lx, ly


def _success_pct(rs):
    return 100.0 * sum(r["success"] for r in rs) / len(rs)


def _median_realign(rs):
    t = [r["realign_time_s"] for r in rs if r["realign_time_s"] is not None]
    return statistics.median(t) if t else math.nan


def _heatmap(ax, m, counts, lx, ly, xlabel, ylabel, title, cmap, fmt):
    im = ax.imshow(m, origin="lower", aspect="auto", cmap=cmap)
    ax.set_xticks(range(len(lx)), lx, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(ly)), ly, fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    for (i, j), v in np.ndenumerate(m):
        if not counts[i, j]:
            continue
        # Text that reads on its cell: dark on light colours (and on the blank of a cell with no value).
        r, g, b, _ = im.cmap(im.norm(v)) if not math.isnan(v) else (1, 1, 1, 1)
        ax.text(j, i, (fmt.format(v) if not math.isnan(v) else "-") + f"\nn={counts[i, j]}", ha="center",
                va="center", fontsize=7, color="black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white")
    plt.colorbar(im, ax=ax)


def varying_dimensions(runs) -> list:
    """The dimensions with more than one value (a run aa-sim refused has no beamwidth: it is left out)."""
    return [(c, label) for c, label in DIMENSIONS if len({r.get(c) for r in runs} - {None}) > 1]


def plot_heatmaps(runs, path) -> list:
    """One row per pair of varying dimensions: success %, median realign time. Returns the pairs drawn."""
    dims = varying_dimensions(runs)
    pairs = list(itertools.combinations(dims, 2)) or [(d, d) for d in dims]
    if not pairs:
        return []
    fig, axes = plt.subplots(len(pairs), 2, figsize=(12, 4.2 * len(pairs)), squeeze=False)
    for row, ((x, xl), (y, yl)) in enumerate(pairs):
        mapped = [r for r in runs if r.get(x) is not None and r.get(y) is not None]
        m, n, lx, ly = _grid(mapped, x, y, _success_pct)
        _heatmap(axes[row][0], m, n, lx, ly, xl, yl, "success [%]", "viridis", "{:.0f}%")
        m, n, lx, ly = _grid(mapped, x, y, _median_realign)
        _heatmap(axes[row][1], m, n, lx, ly, xl, yl, "median realign time [s] (realigned runs)", "magma_r", "{:.1f}")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [(x, y) for (x, _), (y, _) in pairs]


def plot_cdfs(runs, class_by, path) -> dict:
    """The realign-time CDF of each class over all of its runs (runs that never realigned keep it below 1)."""
    classes = {}
    for r in runs:
        classes.setdefault(str(r.get(class_by)) if class_by else "all", []).append(r)
    fig, ax = plt.subplots(figsize=(9, 5))
    for name, rs in sorted(classes.items()):
        t = sorted(r["realign_time_s"] for r in rs if r["realign_time_s"] is not None)
        if t:
            ax.step([t[0]] + t, np.arange(len(t) + 1) / len(rs), where="post", lw=2,
                    label=f"{os.path.basename(name)} (n={len(rs)}, {len(t)} with a realign time)")
        else:
            ax.plot([], [], label=f"{os.path.basename(name)} (n={len(rs)}, none with a realign time)")
    ax.set_xscale("log")
    ax.set_xlabel("realign time [s] (trigger to within 1 dB, staying; a time of 0 is drawn at the left edge)")
    ax.set_ylabel("fraction of the class's runs")
    ax.set_ylim(0, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"realign time per {class_by or 'campaign'}")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return {k: len(v) for k, v in classes.items()}


def worst(runs, n=WORST) -> list:
    """Runs that did not run first (crash, timeout, ...), then failures, then the slowest; n of them."""
    def badness(r):
        t = r["realign_time_s"]
        return (r["status"] == "ok", r["success"], -(t if t is not None else math.inf), -(r.get("final_loss_db") or 0))
    return sorted(runs, key=badness)[:n]


def _cell(param: str, v) -> str:
    if v is None:
        return "-"
    return os.path.basename(v) if param == "scenario" else str(v)


def _table(runs, params) -> str:
    """One row per run, and under it the aa-sim command line that reproduces it."""
    head = ["run", *params, "status (exit)", "outcome", "realign s", "final loss dB", "stderr (last line)"]
    lines = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    for r in runs:
        t, loss = r["realign_time_s"], r.get("final_loss_db")
        cells = [r["run_id"], *(_cell(p, r.get(p)) for p in params), f"{r['status']} ({r['exit_code']})",
                 r.get("outcome") or "-", "-" if t is None else f"{t:.2f}", "-" if loss is None else f"{loss:.2f}",
                 r.get("stderr_tail") or ""]
        lines.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
        lines.append(f"<tr class=\"cmd\"><td colspan=\"{len(head)}\"><code>{html.escape(r['command'])}</code></td></tr>")
    return "\n".join(lines + ["</table>"])


STYLE = """body{font-family:sans-serif;margin:2em;max-width:1400px}img{max-width:100%;border:1px solid #ccc}
table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
tr.cmd td{border-top:none;background:#f6f6f6}code{font-size:11px;word-break:break-all}"""


def write_report(results: str, out_dir: str, class_by: str | None = None) -> dict:
    store = Store(results)
    meta, runs = store.meta(), store.rows()
    store.close()
    if not runs:
        raise ValueError(f"{results}: no runs stored")
    params = json.loads(meta.get("params", "[]"))
    success_outcomes = set(json.loads(meta.get("success", '["realigned"]')))
    for r in runs:
        r.setdefault("realign_time_s", None)
        r["success"] = r["status"] == "ok" and r.get("outcome") in success_outcomes
    class_by = class_by or json.loads(meta.get("class_by", "null")) or ("scenario" if "scenario" in params else None)
    os.makedirs(out_dir, exist_ok=True)
    figures = []
    drawn = plot_heatmaps(runs, os.path.join(out_dir, "heatmaps.png"))
    if drawn:
        figures.append(("heatmaps.png", "Success and median realign time against "
                        + ", ".join(sorted({c for p in drawn for c in p}))))
    missing = [c for c, _ in DIMENSIONS if c not in {c for p in drawn for c in p}]
    classes = plot_cdfs(runs, class_by, os.path.join(out_dir, "cdf.png"))
    figures.append(("cdf.png", f"CDF of realign time per {class_by or 'campaign'}"))
    statuses = {}
    for r in runs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    ok = sum(r["success"] for r in runs)
    body = [f"<h1>Campaign {html.escape(meta.get('name', ''))}</h1>",
            f"<p>{len(runs)} runs stored in <code>{html.escape(os.path.abspath(results))}</code>; "
            f"{ok} succeeded ({100.0 * ok / len(runs):.1f} %, outcome in {html.escape(', '.join(sorted(success_outcomes)))}); "
            "status: " + ", ".join(f"{html.escape(k)} {v}" for k, v in sorted(statuses.items())) + "</p>"]
    unmapped = sum(any(r.get(c) is None for p in drawn for c in p) for r in runs)
    if unmapped:
        body.append(f"<p>{unmapped} runs without a summary (aa-sim refused them, or they did not end) are left out "
                    "of the maps and counted as failures elsewhere.</p>")
    if missing:
        body.append("<p>Not mapped (not collected, or one value only): "
                    + html.escape(", ".join(missing)) + ".</p>")
    for name, caption in figures:
        body.append(f"<h2>{html.escape(caption)}</h2><img src=\"{name}\" alt=\"{html.escape(caption)}\">")
    body.append(f"<h2>The worst {min(WORST, len(runs))} runs</h2>")
    body.append(_table(worst(runs), params))
    page = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>aa-campaign report</title>"
            f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    with open(os.path.join(out_dir, "index.html"), "w") as f:
        f.write(page)
    return {"runs": len(runs), "succeeded": ok, "figures": [n for n, _ in figures], "heatmap_pairs": drawn,
            "classes": classes}
