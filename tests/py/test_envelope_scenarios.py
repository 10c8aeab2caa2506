"""Fixed-seed points of the operating envelope (scenarios/envelope_*.toml, seeds other than 1).

Each run must not harm the link (summary "harmed": a self-inflicted outage over 1 s against
holding the joints still, or ending more than 0.5 dB worse than holding still). The figures
are judged from the plant's truth in the summary JSON and recorded with the test.
"""
import json
import os

import pytest

from conftest import run_sim

SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios")
FIGURES = ("outcome", "harmed", "self_inflicted_outage_s", "searches", "final_loss_db", "far_end_loss_db",
           "realign_time_s", "relay_switches", "min_rsl_dbm")


def run_envelope(aa_sim, tmp_path, record_property, name):
    summary_path = tmp_path / f"{name}.json"
    result = run_sim(aa_sim, os.path.join(SCENARIOS, f"{name}.toml"), "-q", "--summary-json", str(summary_path))
    assert result.returncode == 0, result.stderr
    s = json.loads(summary_path.read_text())
    figures = ", ".join(f"{k}={s[k]}" for k in FIGURES)
    record_property(name, figures)
    print(f"{name}: {figures}")
    return s, figures


def test_in_lobe_slip_0p6m_23ghz_at_10hz_is_peaked(aa_sim, tmp_path, record_property):
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_in_lobe_23ghz")
    assert not s["harmed"], why
    assert s["outcome"] == "realigned", why
    assert s["searches"] == 0, why  # in the main lobe: a peak-up, no search
    assert s["final_loss_db"] <= 0.2, why  # issue 9, section 4
    assert s["hot_switches"] == 0, why


def test_near_slip_1p8m_11ghz_is_recovered(aa_sim, tmp_path, record_property):
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_near_11ghz")
    assert not s["harmed"], why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] <= 0.2, why
    assert s["hot_switches"] == 0, why


def test_far_slip_leaves_the_mount_on_its_own_peak(aa_sim, tmp_path, record_property):
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_far_slip")
    assert not s["harmed"], why
    assert s["searches"] == 0, why  # no wandering off on a loss this end cannot fix
    assert s["final_loss_db"] <= 0.5, why
    # The far end's loss is reported apart, and what is short of the best is ours alone.
    assert 2.0 < s["far_end_loss_db"] < 6.0, why
    assert abs(s["rsl_shortfall_db"] - s["final_loss_vs_best_db"]) < 0.01, why
    assert s["hot_switches"] == 0, why


# A rain cell at 5 dB/s, and the same 30 dB as a step, which looks like a lost
# beam by its level alone: the shape probe finds the mount on its own peak, so
# there is no search and no harm.
@pytest.mark.parametrize("name", ["envelope_rain_fast", "envelope_rain_step"])
def test_rain_is_probed_and_not_searched(aa_sim, tmp_path, record_property, name):
    s, why = run_envelope(aa_sim, tmp_path, record_property, name)
    assert not s["harmed"], why
    assert s["self_inflicted_outage_s"] == 0.0, why
    assert s["searches"] == 0, why
    assert s["final_loss_db"] < 0.1, why
    assert s["hot_switches"] == 0, why


def test_in_lobe_slip_read_noisily_at_5hz_is_peaked_in_one_go(aa_sim, tmp_path, record_property):
    # 1.25 dB of noise at 5.4 Hz: the peak's rounds must not chase the best
    # single reading (4-5 sigma above the level) back and forth (160 s before).
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_in_lobe_noisy_5hz")
    assert not s["harmed"], why
    assert s["outcome"] == "realigned", why
    assert s["searches"] == 0, why
    assert s["realign_time_s"] <= 100.0, why  # 183 s before
    assert s["final_loss_db"] <= 0.5, why


def test_a_coarse_steady_reading_is_no_stuck_sensor(aa_sim, tmp_path, record_property):
    # 1 dB steps, 0.03 dB of noise: one code held for seconds is a steady link.
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_coarse_reading")
    assert s["faults"] == [], why + f", faults={s['faults']}"
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] <= 0.2, why


def test_a_rain_onset_called_a_step_is_not_searched_when_it_reaches_the_floor(aa_sim, tmp_path, record_property):
    # Its first 2 dB came fast enough to call a slip, the next 50 dB slowly,
    # while the mount peaked: a shallow step leaves the mount on the main lobe,
    # so the reading's floor is the rain's (before: a search, 51 dB off at the end).
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_rain_onset_like_a_step")
    assert not s["harmed"], why
    assert s["searches"] == 0, why
    assert s["final_loss_db"] < 0.2, why
    assert s["hot_switches"] == 0, why


def test_a_far_slip_that_leaves_the_link_at_its_threshold_is_judged_on_the_inner_pair(aa_sim, tmp_path, record_property):
    # The outer pair would take the link down; cut short there, the probe used
    # to say "not the main beam" and search blind (96 s of outage, 53 dB off).
    s, why = run_envelope(aa_sim, tmp_path, record_property, "envelope_far_slip_at_threshold")
    assert not s["harmed"], why
    assert s["searches"] == 0, why
    assert s["self_inflicted_outage_s"] == 0.0, why
    assert s["final_loss_db"] <= 0.5, why
    assert s["beyond_mount_alarm"], why
    assert s["far_end_loss_db"] > 20.0, why  # the far end's turn is reported apart
