"""Runs are byte-identical for a seed: the default scenario run twice gives the same CSV and the
same summary JSON but for its "host" object (figures of the host's clock)."""
import json
import re

from conftest import run_sim

HOST_KEYS = {"firmware_tick_work_max_us", "wall_s", "sim_speed_x"}


def run_default(aa_sim, tmp_path, name):
    summary, csv = tmp_path / f"{name}.json", tmp_path / f"{name}.csv"
    result = run_sim(aa_sim, "-q", "--summary-json", str(summary), "--csv", str(csv))
    assert result.returncode == 0, result.stderr
    return summary.read_text(), csv.read_bytes()


def without_host(text):
    # The host object holds numbers only (no nested braces): cut it out of the text, comma and all.
    cut, n = re.subn(r',\n  "host": \{[^{}]*\}|\n  "host": \{[^{}]*\},', "", text)
    assert n == 1, text
    return cut


def test_default_scenario_twice_is_byte_identical_but_for_host(aa_sim, tmp_path):
    first_json, first_csv = run_default(aa_sim, tmp_path, "a")
    second_json, second_csv = run_default(aa_sim, tmp_path, "b")
    summary = json.loads(first_json)
    assert set(summary["host"]) == HOST_KEYS
    assert not HOST_KEYS & set(summary)  # only under host
    assert summary["host"]["firmware_tick_work_max_us"] >= 0  # the firmware ran
    assert without_host(first_json) == without_host(second_json)
    assert len(first_csv) > 100_000
    assert first_csv == second_csv
