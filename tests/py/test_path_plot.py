"""aa-bench rsl-map (the true RSL over the joints) and aa-log path (a run's path drawn on it)."""
import csv
import io
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GROSS = os.path.join(ROOT, "scenarios", "slip_gross.toml")


def aa_bench() -> str:
    path = os.environ.get("AA_BENCH")
    assert path and os.path.exists(path), "AA_BENCH must name the aa-bench binary (ctest sets it)"
    return path


def rsl_map(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([aa_bench(), "rsl-map", *args], capture_output=True, text=True, timeout=120)


def peak_of(stdout: str):
    rows = list(csv.DictReader(io.StringIO(stdout)))
    best = max(rows, key=lambda r: float(r["rsl_dbm"]))
    return float(best["q1_deg"]), float(best["q2_deg"]), float(best["rsl_dbm"]), len(rows)


def test_the_map_peaks_where_the_beam_is_before_and_after_the_slip(aa_sim, tmp_path):
    summary = tmp_path / "s.json"
    done = subprocess.run([aa_sim, GROSS, "-q", "--summary-json", str(summary)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    s = json.loads(summary.read_text())
    assert s["outcome"] == "realigned" and s["final_pointing_error_deg"] < 0.2
    beam_rsl_dbm = s["final_rsl_dbm"] + s["final_loss_db"]  # the RSL on the peak

    before = rsl_map(GROSS, "--at-s", "1", "--q1-deg", "-2", "2", "--q2-deg", "-2", "2", "--step-deg", "0.1", "--csv", "-")
    assert before.returncode == 0, before.stderr
    q1, q2, peak_dbm, cells = peak_of(before.stdout)
    assert cells == 41 * 41
    assert abs(q1) <= 0.1 and abs(q2) <= 0.1  # the commissioned pointing, before the slip at 15 s
    assert abs(peak_dbm - beam_rsl_dbm) < 0.1

    fq1, fq2 = s["final_q_deg"]
    after = rsl_map(GROSS, "--at-s", "20", "--q1-deg", str(fq1 - 3), str(fq1 + 3), "--q2-deg", str(fq2 - 3), str(fq2 + 3),
                    "--step-deg", "0.05", "--csv", "-")
    assert after.returncode == 0, after.stderr
    q1, q2, peak_dbm, _ = peak_of(after.stdout)
    # The firmware ended on the main beam: the map's peak lies where it stopped.
    assert abs(q1 - fq1) < 0.25 and abs(q2 - fq2) < 0.25
    assert abs(peak_dbm - beam_rsl_dbm) < 0.1


def test_bad_ranges_and_scenarios_are_refused_with_exit_2(tmp_path):
    reversed_range = rsl_map(GROSS, "--q1-deg", "5", "1")
    assert reversed_range.returncode == 2 and "LO < HI" in reversed_range.stderr
    too_fine = rsl_map(GROSS, "--q1-deg", "-40", "40", "--q2-deg", "-40", "40", "--step-deg", "0.01")
    assert too_fine.returncode == 2 and "--step-deg" in too_fine.stderr
    broken = tmp_path / "broken.toml"
    broken.write_text("[sim\nduration_s = 1\n")
    refused = rsl_map(str(broken))
    assert refused.returncode == 2 and "aa-bench" in refused.stderr and refused.stdout == ""


def test_aa_log_path_draws_a_logged_run_on_its_map(aa_sim, tmp_path):
    log = tmp_path / "gross.lcmlog"
    done = subprocess.run([aa_sim, GROSS, "-q", "--duration", "40", "--log", str(log)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    png = tmp_path / "path.png"
    drawn = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "aa_tools", "log_cli.py"), "path", str(log),
                            "--scenario", GROSS, "--aa-bench", aa_bench(), "--cells", "80", "-o", str(png)],
                           capture_output=True, text=True, timeout=120)
    assert drawn.returncode == 0, drawn.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert "RSL map" in drawn.stdout
