"""End-to-end scenarios for the alignment supervisor in aa-sim (fixed seeds in the scenario files).

The default hop: 38.5 GHz, 2 km, 0.3 m dish, HPBW 1.888 deg, first null 2.43 deg,
nominal RSL -33.54 dBm. The firmware stores the commissioned position after 10 s at
plan, so every disturbance comes after t = 12 s. The figures the tests judge come
from the plant's truth (summary JSON, CSV), never from the firmware's own view.
"""
import json
import os
import re

import numpy as np
import pytest

from conftest import run_sim

SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios")

HPBW_DEG = 1.888
FIRST_NULL_DEG = 2.43
NOMINAL_RSL_DBM = -33.54

ALIGN_LINE = re.compile(r"^\s*([0-9.]+) s\s+align: (\w+) -> (\w+): (.*?)\s+\[", re.MULTILINE)


def run_scenario(aa_sim, tmp_path, name, csv_hz=None, seed=None):
    """Runs scenarios/NAME.toml (with another seed if given); returns (summary, align events
    [(t, from, to, reason)], csv or None, stdout)."""
    summary_path = tmp_path / f"{name}.json"
    args = [os.path.join(SCENARIOS, f"{name}.toml"), "--summary-json", str(summary_path)]
    if seed is not None:
        args += ["--seed", str(seed)]
    csv_path = tmp_path / f"{name}.csv"
    if csv_hz is not None:
        args += ["--csv", str(csv_path), "--csv-hz", str(csv_hz)]
    result = run_sim(aa_sim, *args)  # not -q: the timeline names every align event
    assert result.returncode == 0, result.stderr
    summary = json.loads(summary_path.read_text())
    events = [(float(t), a, b, why) for t, a, b, why in ALIGN_LINE.findall(result.stdout)]
    data = np.genfromtxt(csv_path, delimiter=",", names=True) if csv_hz is not None else None
    return summary, events, data, result.stdout


def timeline(events):
    return "\n".join(f"  {t:9.3f} s  {a} -> {b}: {why}" for t, a, b, why in events) or "  (no align events)"


def figures(summary, *keys):
    return ", ".join(f"{k}={summary[k]}" for k in keys)


# --- 1. rain fade: a 20 dB fade, no slip -------------------------------------------------------


# The scenario's seed, and seeds on which an earlier step detector took the
# fade's accelerating fall for a slip (1, 3, 6).
@pytest.mark.parametrize("seed", [11, 1, 3, 6])
def test_rain_fade_of_20_db_does_not_move_the_mount(aa_sim, tmp_path, seed):
    s, events, d, _ = run_scenario(aa_sim, tmp_path, "rain_fade", csv_hz=20, seed=seed)
    # The fade was real: 20 dB of rain attenuation on the plateau (P.838 H, 2 km).
    assert d["rain_loss_db"].max() == pytest.approx(20.0, abs=0.05)
    plateau = (d["t_s"] > 26.0) & (d["t_s"] < 64.0)
    assert np.all(d["rain_loss_db"][plateau] > 19.9)
    why = f"\n{figures(s, 'outcome', 'alignments', 'searches', 'travel_deg', 'max_pointing_error_deg')}\n{timeline(events)}"
    # A fade is not a mispointing: verify's slope probes (HPBW / 15 each way:
    # +d, -d, +d and back on each axis, 12 d in all) are all the motion
    # allowed, and no search. The mount never gets a tenth of a beamwidth from
    # where it was; the path is bounded apart (encoder-count dither included).
    assert s["searches"] == 0, "the supervisor searched during a rain fade" + why
    excursion = np.hypot(d["q1_deg"] - d["q1_deg"][0], d["q2_deg"] - d["q2_deg"][0]).max()
    assert excursion < HPBW_DEG / 10, f"the mount chased the rain fade (excursion {excursion:.4f} deg)" + why
    assert s["travel_deg"] < 12 * HPBW_DEG / 15 * 1.1, "the probes travelled too far" + why
    assert s["hot_switches"] == 0
    assert s["max_pointing_error_deg"] < HPBW_DEG / 10, why
    assert np.all(d["pointing_error_deg"] < HPBW_DEG / 10), why
    assert s["hard_stop_contacts"] == 0
    # After the rain the link is back at plan with the mount where it was.
    assert s["final_loss_db"] < 0.1
    assert abs(s["final_rsl_dbm"] - NOMINAL_RSL_DBM) < 0.3


# --- 2. wind sway of a quarter beamwidth ------------------------------------------------------


def test_wind_sway_of_a_quarter_beamwidth_does_not_keep_retriggering(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "wind_sway")
    # The sway was applied: the far end swings a quarter beamwidth off boresight
    # (about 0.75 dB of pointing loss at the extremes).
    assert s["max_pointing_error_deg"] == pytest.approx(HPBW_DEG / 4, abs=0.01)
    assert s["min_rsl_dbm"] < NOMINAL_RSL_DBM - 0.5
    hours = s["duration_s"] / 3600.0
    assert hours >= 0.99, "the scenario runs about an hour"
    why = f"\n{figures(s, 'alignments', 'searches', 'travel_deg', 'relay_switches')}\n{timeline(events)}"
    assert s["alignments"] / hours <= 6.0, "continuous re-triggering under sway" + why
    assert s["searches"] == 0, why
    assert s["hot_switches"] == 0
    assert s["hard_stop_contacts"] == 0
    # With the sway inside the beam the mount has no reason to move at all.
    assert s["travel_deg"] < HPBW_DEG / 10, why
    assert s["outage_s"] == 0.0


# --- 3. power loss during a search ------------------------------------------------------------


def test_power_loss_during_search_resumes_from_nv_and_realigns(aa_sim, tmp_path):
    s, events, _, stdout = run_scenario(aa_sim, tmp_path, "power_loss")
    why = f"\n{figures(s, 'outcome', 'realign_time_s', 'final_loss_db', 'searches', 'hard_stop_contacts')}\n{timeline(events)}"
    assert "power loss for 3.0 s" in stdout
    # Before the power loss: the slip (8, -3) deg loses the beam; the shape probe finds no
    # main beam where the mount points, and the firmware searches.
    assert [e[1:3] for e in events[:2]] == [("monitor", "verify"), ("verify", "acquire")], why
    assert 20.0 < events[0][0] < 25.0 and events[1][0] < 33.0, why
    # After the restart at 33 s it reports the brownout and holds the brake for 0.5 s (a fault
    # that clears itself), then comes up watching and sees the link still down. A restart far
    # below the reference may be a deep fade as well as a lost beam: it probes the beam's shape
    # first, finds no main beam, and searches again around the position kept in NV storage,
    # then peaks and settles.
    after = [e for e in events if e[0] > 33.0]
    assert [e[1:3] for e in after[:2]] == [("monitor", "fault"), ("fault", "monitor")], why
    assert after[1][0] - after[0][0] == pytest.approx(0.5, abs=0.02), why
    assert s["faults"][:2] == [
        {"t_s": 33.0, "kind": "brownout", "raised": True, "axis": -1, "detail": 0},
        {"t_s": 33.499, "kind": "brownout", "raised": False, "axis": -1, "detail": 0},
    ], why
    after = after[2:]
    assert [e[1:3] for e in after[:2]] == [("monitor", "verify"), ("verify", "acquire")], why
    assert after[1][0] < 45.0, why
    assert after[-1][2] == "monitor" and after[-1][3] == "aligned on the main beam", why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] < 1.0, why
    assert s["final_pointing_error_deg"] < 0.3, why
    assert s["sidelobe_lock"] is False
    assert s["hot_switches"] == 0
    assert s["searches"] == 2, why  # one before the power loss, one after
    assert s["realign_time_s"] < 150.0, why  # measured 32.1 s (seed 13; 106.9 s in rows half a beamwidth apart)
    # The supply dropping out at search speed (about 22 deg/s) used to let the horizontal
    # joint coast into its stop; the power-off holding brake stops it (docs/plant.md).
    assert s["hard_stop_contacts"] == 0, why


def test_fault_during_search_takes_up_the_lost_beam_once_it_clears(aa_sim, tmp_path):
    # Soak seed 5's dead day: a fault stopped the search for a lost beam; once it cleared,
    # the link still down looked like a slow drop, was called a fade, and stayed dead.
    s, events, _, stdout = run_scenario(aa_sim, tmp_path, "recover_fault_during_search")
    why = f"\n{figures(s, 'outcome', 'realign_time_s', 'final_loss_db', 'searches')}\n{timeline(events)}"
    assert [e[1:3] for e in events[:3]] == [("monitor", "verify"), ("verify", "acquire"), ("acquire", "fault")], why
    resumed = [e for e in events if e[1] == "fault"]
    assert resumed and resumed[0][2] == "verify" and "the loss remains" in resumed[0][3], why
    assert resumed[0][0] == pytest.approx(81.0, abs=0.1), why  # the fault's 60 s, then at once
    assert not any("a fade" in e[3] for e in events), why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] < 1.0, why
    assert s["searches"] == 2, why  # the interrupted one, and one afresh
    assert s["hard_stop_contacts"] == 0 and s["hot_switches"] == 0


def test_fault_during_a_probe_in_rain_ends_realigned_after_the_operators_clear(aa_sim, tmp_path):
    # Soak seed 4: a fault during a verify in rain kept the supervisor in fault
    # for 14 hours; 92 CLEAR_FAULTs and 20 slips did not bring it back.
    s, events, _, stdout = run_scenario(aa_sim, tmp_path, "fault_during_verify_in_rain")
    why = f"\n{figures(s, 'outcome', 'final_loss_db', 'searches', 'faults')}\n{timeline(events)}"
    into_fault = [e for e in events if e[2] == "fault"]
    assert into_fault and into_fault[0][1] == "verify", why  # the weld came during the probe
    out_of_fault = [e for e in events if e[1] == "fault"]
    assert len(out_of_fault) == 1 and out_of_fault[0][0] == pytest.approx(600.0, abs=0.1), why  # on the first clear
    assert "the loss remains" in out_of_fault[0][3], why
    assert events[-1][2] == "monitor", why
    assert s["final_loss_db"] < 1.0, why
    assert [f["raised"] for f in s["faults"]] == [True, False], why
    assert s["hard_stop_contacts"] == 0 and s["hot_switches"] == 0


def test_slip_during_a_long_fault_is_found_once_the_fault_clears(aa_sim, tmp_path):
    # Soak seed 7: a slip during a 563 s fault; the day ended 46.5 deg off, in fault.
    s, events, _, stdout = run_scenario(aa_sim, tmp_path, "slip_during_long_fault")
    why = f"\n{figures(s, 'outcome', 'final_loss_db', 'searches')}\n{timeline(events)}"
    out_of_fault = [e for e in events if e[1] == "fault"]
    assert out_of_fault and out_of_fault[0][2] == "verify" and "fell deep during the fault" in out_of_fault[0][3], why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] < 0.5, why
    assert s["searches"] == 1, why
    assert s["hard_stop_contacts"] == 0 and s["hot_switches"] == 0


@pytest.mark.parametrize("seed", [21, 25, 27])
def test_slip_in_a_fade_is_found_at_the_fade_level_without_taking_the_link_down(aa_sim, tmp_path, seed):
    # Soak seed 1: three slips of about a beamwidth in rain of 22-73 mm/h, each
    # searched for 720 s against the clear-sky reference the rain left out of
    # reach, and parked, with the link down all that time though it was up.
    s, events, _, stdout = run_scenario(aa_sim, tmp_path, "slip_in_rain", seed=seed)
    why = f"\n{figures(s, 'outcome', 'final_loss_db', 'self_inflicted_outage_s', 'searches')}\n{timeline(events)}"
    after_slip = [e for e in events if e[0] >= 150.0]
    assert after_slip and after_slip[-1][2] == "monitor", why
    assert "a fade" in after_slip[-1][3], why  # on its peak, below the clear-sky reference
    assert after_slip[-1][0] < 150.0 + 20.0, why  # seconds, not the 720 s search budget
    assert not any(e[2] == "parked" for e in events), why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] < 0.5, why
    assert s["self_inflicted_outage_s"] < 0.5, why  # the shape probe stops short of the null beyond
    assert s["hard_stop_contacts"] == 0 and s["hot_switches"] == 0


# --- 4. slips: in the main lobe, into the first sidelobe, gross ------------------------------

SLIPS = {
    # name: (max final loss dB, realign time bound s (measured), searches expected)
    "slip_in_lobe": (0.5, 10.0, 0),  # measured 2.2 s (seed 14)
    "slip_near": (0.5, 30.0, 1),  # measured 10.6 s (seed 15)
    "slip_gross": (1.0, 40.0, 1),  # measured 19.5 s (seed 16): a row through the sidelobes, a climb (153.2 s in rows half a beamwidth apart)
}


@pytest.mark.parametrize("name", sorted(SLIPS))
def test_slip_realigns_on_the_main_beam(aa_sim, tmp_path, name):
    max_loss_db, max_realign_s, searches = SLIPS[name]
    s, events, _, _ = run_scenario(aa_sim, tmp_path, name)
    why = (
        f"\n{figures(s, 'outcome', 'realign_time_s', 'final_loss_db', 'searches', 'alignments', 'sidelobe_lock')}"
        f"\n{timeline(events)}"
    )
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] <= max_loss_db, why
    assert s["sidelobe_lock"] is False, why
    assert s["hot_switches"] == 0
    assert s["hard_stop_contacts"] == 0
    # The step detector calls the slip at 15 s within 0.5 s (issue 9), without the RSL alarm's 2 s hold.
    assert 15.0 < s["trigger_time_s"] <= 15.5, why
    assert s["realign_time_s"] < max_realign_s, why
    assert s["searches"] == searches, why
    assert s["alignments"] == 1, "realigned once and then left alone" + why
    assert events[-1][2] == "monitor" and events[-1][3] == "aligned on the main beam", why


def test_slip_in_lobe_peaks_without_leaving_the_main_lobe(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_in_lobe")
    # About 1.08 deg off, a 4 dB drop: straight to peak, never acquire.
    assert [e[1:3] for e in events] == [("monitor", "peak"), ("peak", "monitor")], timeline(events)
    # The peak sweeps stay inside the first null (measured 2.12 deg at most).
    assert s["max_pointing_error_deg"] < FIRST_NULL_DEG
    assert s["final_pointing_error_deg"] < 0.2


def test_small_slip_in_noise_is_a_step_not_a_fade(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_small")
    assert events and events[0][1:3] == ("monitor", "peak"), timeline(events)
    assert s["outcome"] == "realigned", timeline(events)
    assert s["final_loss_db"] <= 0.3
    assert s["hot_switches"] == 0


def test_a_ring_crossed_at_an_angle_is_not_taken_for_our_own_peak(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_gross_diagonal")
    why = f"\n{figures(s, 'outcome', 'realign_time_s', 'final_loss_db', 'searches', 'beyond_mount_alarm')}\n{timeline(events)}"
    # Our own slip, so no far-end alarm: the diagonal pair saw the ring's
    # cross term, and the search found the main beam.
    assert s["beyond_mount_alarm"] is False, why
    assert s["outcome"] == "realigned" and s["sidelobe_lock"] is False, why
    assert s["final_loss_db"] <= 1.0, why
    assert s["searches"] == 1, why
    assert s["self_inflicted_outage_s"] == 0.0, why


def test_a_row_leg_back_over_the_floor_reaches_the_rows_other_half(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_near_from_a_null")
    why = f"\n{figures(s, 'outcome', 'realign_time_s', 'relay_switches', 'searches')}\n{timeline(events)}"
    assert s["outcome"] == "realigned" and s["sidelobe_lock"] is False, why
    assert s["searches"] == 1, why
    # One row through the rings and one climb through its chord's middle
    # (measured 17.0 s, 1 relay transfer; a one-sided chord took 49.7 s, 8).
    assert s["realign_time_s"] < 25.0, why
    assert s["relay_switches"] <= 3, why
    assert s["self_inflicted_outage_s"] == 0.0, why


def test_a_search_in_a_fade_deeper_than_its_margin_peaks_where_its_climbs_meet(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_in_rain_during_fault")
    why = f"\n{figures(s, 'outcome', 'final_loss_db', 'searches')}\n{timeline(events)}"
    searches = [e for e in events if e[2] == "acquire"]
    ends = [e for e in events if e[1] == "acquire"]
    assert len(searches) == 1 and ends, why
    assert ends[0][2] == "peak" and "chords meet" in ends[0][3], why
    assert ends[0][0] - searches[0][0] < 60.0, why  # measured 27.5 s
    assert s["final_loss_db"] < 0.5, why
    assert s["hot_switches"] == 0 and s["hard_stop_contacts"] == 0


def test_a_peak_two_searches_meet_on_in_a_fade_under_wind_ends_the_search(aa_sim, tmp_path):
    s, events, _, _ = run_scenario(aa_sim, tmp_path, "slip_in_rain_and_wind_during_fault")
    why = f"\n{figures(s, 'outcome', 'final_loss_db', 'searches', 'self_inflicted_outage_s')}\n{timeline(events)}"
    met_again = [e for e in events if "met again" in e[3]]
    assert met_again, why
    # The resumed search's guarded row through the doubted peak and one climb
    # ending on its crest (measured 11.5 s; 24.3 s when a climb had to close
    # both ends, 77 s for the unguarded rows); the peak after it ends the
    # alignment, a fade on the beam.
    doubted = [e for e in events if e[1] == "verify" and e[2] == "acquire" and "sidelobe" in e[3]]
    assert doubted and met_again[0][0] - doubted[0][0] < 30.0, why
    after = [e for e in events if e[0] > met_again[0][0]]
    assert after and after[0][1] == "peak" and after[0][2] == "monitor" and "two searches met on" in after[0][3], why
    # Our own slip, 46 dB gained on the level the fault left: a fade, not a
    # loss beyond this mount (the trigger level was the one before the fault).
    assert "a fade" in after[0][3], why
    # Before: search, doubt, search again until the run's end, the link
    # down in every search (66.7 s of it the controller's doing).
    assert s["outcome"] == "realigned" and s["final_loss_db"] < 1.0, why
    assert s["self_inflicted_outage_s"] == 0.0, why
    assert s["hot_switches"] == 0 and s["hard_stop_contacts"] == 0
