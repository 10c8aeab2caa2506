"""aa-bench envelope as a campaign ([envelope] spec): the same seeded draws, each run as one aa-sim process
(ended where the bench ends its run), give the bench's per-run outcomes and figures, bit for bit."""
from __future__ import annotations

import json
import math
import os
import subprocess

from campaign_helpers import campaign, rows, write_spec

RUNS_PER_CLASS = 3
SEED = 20240901
# Bench JSON field -> campaign column (the aa-sim summary's name), compared exactly.
SAME = {"outcome": "outcome", "realign_s": "realign_time_s", "final_loss_db": "final_loss_db",
        "far_end_loss_db": "far_end_loss_db", "harmed": "harmed", "self_inflicted_outage_s": "self_inflicted_outage_s",
        "sidelobe_lock": "sidelobe_lock", "ended_in": "ended_in", "alignments": "alignments",
        "relay_ops": "relay_switches", "hot_switches": "hot_switches"}


def bench_runs(tmp_path) -> dict:
    out = tmp_path / "bench.json"
    subprocess.run([os.environ["AA_BENCH"], "envelope", "--runs", str(RUNS_PER_CLASS), "--seed", str(SEED), "--jobs", "2",
                    "--json", str(out)], check=True, capture_output=True, timeout=600)
    return {(r["class"], r["index"]): r for r in json.loads(out.read_text())["runs"]}


def comparable(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def test_envelope_campaign_gives_the_benchs_runs(tmp_path):
    spec = write_spec(tmp_path / "envelope.toml", f"""
        [campaign]
        name = "envelope_test"
        timeout_s = 300
        metrics = {json.dumps(sorted(set(SAME.values()) | {"trigger_time_s", "early_triggers", "searches", "duration_s", "hpbw_deg"}))}
        [envelope]
        runs = {RUNS_PER_CLASS}
        seed = {SEED}
        """)
    results = str(tmp_path / "envelope.sqlite")
    r = campaign("run", spec, "-o", results, "--workers", "2", "--no-progress", timeout=900)
    assert r.returncode == 0, r.stderr
    stored = rows(results)
    bench = bench_runs(tmp_path)
    assert len(stored) == len(bench) == 7 * RUNS_PER_CLASS
    for row in stored:
        b = bench[(row["class"], row["index"])]
        assert row["status"] == "ok", row
        assert row["seed"] == b["seed"]
        for bench_key, column in SAME.items():
            assert comparable(row[column]) == comparable(b[bench_key]), (row["class"], row["index"], column)
        # The run ended at the bench's step (the bench's sim_s), and the rest of its verdicts.
        assert round(row["duration_s"], 3) == round(b["sim_s"], 3), (row["class"], row["index"])
        trigger = row["trigger_time_s"]
        assert comparable(None if trigger is None else trigger - 12.0) == comparable(b["detection_s"])
        assert (row["searches"] > 0) == b["searched"]
        assert (row["early_triggers"] > 0) == b["early_trigger"]
        # The bench's HPBW is its draw's; aa-sim's is of the keys as --set (6 significant digits).
        assert math.isclose(row["hpbw_deg"], b["hpbw_deg"], rel_tol=1e-4)
    # The stored command (one line, the scenario by process substitution) reproduces a run in bash.
    row = stored[0]
    assert "\n" not in row["command"]
    summary = tmp_path / "again.json"
    subprocess.run(["bash", "-c", row["command"] + f" -q --summary-json {summary}"], check=True, timeout=300)
    again = json.loads(summary.read_text())
    assert (again["outcome"], again["final_loss_db"], again["duration_s"]) == (row["outcome"], row["final_loss_db"],
                                                                                row["duration_s"])
    # Not a vacuous match: the runs differ among themselves.
    assert len({row["outcome"] for row in stored}) >= 2
    assert len({row["duration_s"] for row in stored}) >= 10


def test_envelope_spec_refuses_axes(tmp_path):
    spec = write_spec(tmp_path / "bad.toml", """
        [envelope]
        runs = 1
        [[axis]]
        key = "rsl.update_hz"
        list = [5, 10]
        """)
    r = campaign("list", spec)
    assert r.returncode == 2
    assert "[envelope]" in r.stderr and "no [[axis]]" in r.stderr
