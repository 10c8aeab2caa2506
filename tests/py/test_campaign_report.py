"""aa-campaign report: heatmaps, CDFs per class and the worst runs of a real campaign, and what a person
sees: headless Chromium (Debian's) screenshots index.html, and the screenshot must show the plots."""
from __future__ import annotations

import os
import re
import shutil
import subprocess

import matplotlib.image
import numpy as np

from campaign_helpers import REPO, campaign, rows, write_spec

SPEC = f"""
[campaign]
name = "report_test"
seeds = [1]
samples = 2
metrics = ["final_loss_db"]
[set]
sim.duration_s = 30
[[axis]]
key = "scenario"
list = ["{REPO}/scenarios/slip_in_lobe.toml", "{REPO}/scenarios/slip_near.toml"]
[[axis]]
key = "antenna.diameter_m"
list = [0.3, 0.6]
[[axis]]
key = "rsl.update_hz"
list = [10, 100]
[[axis]]
key = "rsl.noise_db_rms"
random = {{min = 0.0, max = 1.2}}
[[axis]]
key = "link.distance_km"
list = [2, -1]
"""

VIRIDIS_TOP = np.array([253, 231, 37]) / 255  # success 100 %
TAB_BLUE = np.array([31, 119, 180]) / 255  # the first class's CDF


def screenshot(page: str, png: str, profile: str):
    chromium = shutil.which("chromium")
    assert chromium, "Debian's chromium is missing (tools/setup.sh installs it)"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--user-data-dir={profile}", "--window-size=1280,2600", f"--screenshot={png}",
                    "file://" + page], capture_output=True, timeout=120, check=True)
    return matplotlib.image.imread(png)[..., :3]


def colourful(img) -> float:
    return float(((img.max(-1) - img.min(-1)) > 0.25).mean())


def has_colour(img, rgb) -> bool:
    return bool((np.abs(img - rgb).max(-1) < 0.04).any())


def test_report_maps_classes_and_worst_runs_and_chromium_shows_it(tmp_path, aa_sim):
    path = write_spec(tmp_path / "rep.toml", SPEC)
    results = str(tmp_path / "rep.sqlite")
    r = campaign("run", path, "-o", results, "--workers", "2", "--aa-sim", aa_sim, "--no-progress")
    assert r.returncode == 0, r.stderr
    stored = rows(results)
    assert len(stored) == 32
    out = tmp_path / "report"
    r = campaign("report", results, "-o", str(out))
    assert r.returncode == 0, r.stderr
    ran = [x for x in stored if x["status"] == "ok"]
    ok = [x for x in ran if x["outcome"] == "realigned"]
    assert f"report of 32 runs ({len(ok)} succeeded)" in r.stderr
    page = (out / "index.html").read_text()
    assert '<img src="heatmaps.png"' in page and '<img src="cdf.png"' in page
    assert "Success and median realign time against hpbw_deg, rsl.noise_db_rms, rsl.update_hz" in page
    assert "16 runs stored" not in page and f"{len(ok)} succeeded" in page and "exit 16, ok 16" in page
    # The worst runs: the 16 that aa-sim refused first (the -1 km hop), each with its command line.
    table = page[page.index("The worst 20 runs"):]
    commands = re.findall(r'<tr class="cmd"><td colspan="\d+"><code>(.*?)</code>', table)
    assert len(commands) == 20
    assert all("link.distance_km=-1" in c for c in commands[:16])
    assert all("link.distance_km=2" in c for c in commands[16:])
    assert table.count("link.distance_km: -1 is out of range") == 16
    # After them, the runs that did not realign come before those that did.
    by_id = {x["run_id"]: x for x in stored}
    listed = [by_id[i] for i in re.findall(r"<tr><td>([0-9a-f]{16})</td>", table)]
    assert len(listed) == 20 and [x["status"] for x in listed[:16]] == ["exit"] * 16
    realigned = [x["outcome"] == "realigned" for x in listed[16:]]
    assert realigned == sorted(realigned)
    assert "16 runs without a summary" in page
    for name in ("heatmaps.png", "cdf.png"):
        img = matplotlib.image.imread(out / name)
        assert img.shape[0] > 300 and img.shape[1] > 600
    # The screenshot shows the plots: heatmap colours and the CDF's lines; the same page whose images
    # do not load shows none of them.
    shot = screenshot(str(out / "index.html"), str(tmp_path / "shot.png"), str(tmp_path / "profile"))
    assert colourful(shot) > 0.03
    assert has_colour(shot, VIRIDIS_TOP) and has_colour(shot, TAB_BLUE)
    (out / "blind.html").write_text(page.replace('src="heatmaps.png"', 'src="none.png"')
                                    .replace('src="cdf.png"', 'src="none.png"'))
    blind = screenshot(str(out / "blind.html"), str(tmp_path / "blind.png"), str(tmp_path / "profile"))
    assert colourful(blind) < 0.002 and not has_colour(blind, VIRIDIS_TOP)
