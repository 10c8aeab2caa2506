"""Fault injection scenarios (scenarios/fault_*.toml) in aa-sim: each fault is detected by the
firmware within its documented bound (docs/faults.md), the mount reaches its safe state, and no
run touches a hard stop or switches the relay under load. Detection times come from the
firmware's own fault events (summary "faults"); motion and safety figures from the plant's truth.
"""
import json
import os
import re

import numpy as np
import pytest

from conftest import run_sim

SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios")
ACK = re.compile(r"^\s*([0-9.]+) s\s+command #(\d+) (\w+): (accepted|REJECTED)(?:: (.*))?$", re.MULTILINE)


def run(aa_sim, tmp_path, name, *extra):
    summary_path = tmp_path / f"{name}.json"
    csv_path = tmp_path / f"{name}.csv"
    args = [os.path.join(SCENARIOS, f"{name}.toml"), "--summary-json", str(summary_path),
            "--csv", str(csv_path), "--csv-hz", "1000", *extra]
    result = run_sim(aa_sim, *args)
    assert result.returncode == 0, result.stderr
    summary = json.loads(summary_path.read_text())
    data = np.genfromtxt(csv_path, delimiter=",", names=True)
    acks = [(float(t), int(n), k, r == "accepted", why or "") for t, n, k, r, why in ACK.findall(result.stdout)]
    return summary, data, acks


def raised(summary, kind):
    return [f["t_s"] for f in summary["faults"] if f["kind"] == kind and f["raised"]]


def cleared(summary, kind):
    return [f["t_s"] for f in summary["faults"] if f["kind"] == kind and not f["raised"]]


def safe(summary):
    assert summary["hard_stop_contacts"] == 0, summary
    assert summary["hot_switches"] == 0, summary
    assert summary["past_soft_limit_s"] == 0.0, summary


def at(data, t_s):
    return data[np.searchsorted(data["t_s"], t_s)]


def still_after(data, t_s, axis="q1"):
    """The joint is braked: it moves no more after t_s."""
    after = data[data["t_s"] >= t_s]
    return np.ptp(after[f"{axis}_deg"]) < 1e-6 and np.all(after["drive_v"] == 0.0)


def test_stall_is_latched_within_two_windows_and_the_mount_is_braked(aa_sim, tmp_path):
    s, d, _ = run(aa_sim, tmp_path, "fault_stall")
    t = raised(s, "stall")
    assert len(t) == 1 and 12.5 < t[0] <= 12.5 + 0.400, s["faults"]  # bound: 2 x 200 ms of drive >= 3 V
    assert not cleared(s, "stall")  # latched
    assert s["outcome"] == "fault"
    assert np.all(d["drive_v"][d["t_s"] >= t[0] + 0.002] == 0.0)
    assert s["peak_motor_current_a"] > 0.2  # the stalled motors drew their stall current until then
    safe(s)


def test_reversed_encoder_is_caught_before_the_runaway_goes_far(aa_sim, tmp_path):
    s, d, _ = run(aa_sim, tmp_path, "fault_encoder")
    t = raised(s, "encoder")
    assert len(t) == 1 and 12.5 < t[0] <= 12.5 + 0.200, s["faults"]  # bound: 2 x 100 ms windows
    assert not raised(s, "stall")
    assert still_after(d, t[0] + 0.1)  # holding brake: 10 ms to engage, then it stops within a degree
    assert at(d, t[0] + 0.1)["q1_deg"] - at(d, 12.5)["q1_deg"] < 2.0
    safe(s)


def test_limit_switch_brakes_at_once_and_allows_only_motion_away(aa_sim, tmp_path):
    s, d, acks = run(aa_sim, tmp_path, "fault_limit_switch")
    t = raised(s, "limit")
    assert len(t) == 1 and 12.5 < t[0] <= 12.502, s["faults"]  # the next tick
    assert np.all(d["drive_v"][(d["t_s"] >= t[0] + 0.001) & (d["t_s"] < 13.5)] == 0.0)
    q_at = at(d, t[0])["q1_deg"]
    assert d["q1_deg"][d["t_s"] < 13.5].max() < q_at + 1.0  # braked: about 0.1 deg at 4 deg/s
    assert [a[3:] for a in acks] == [(True, ""), (False, "limit fault: only motion away from the limit"), (True, "")]
    assert cleared(s, "limit") == [pytest.approx(14.5 + 1.0, abs=0.002)]  # 1 s after the switch lets go
    # The move away went home while the fault was still active (it brakes towards the limit at
    # its end, which must not count as motion towards it), and the mount stays in manual after.
    assert abs(at(d, 15.0)["q1_deg"]) < 0.05
    assert abs(d["q1_deg"][-1]) < 0.05
    safe(s)


def test_welded_relay_is_latched_and_clear_fault_waits_for_the_contact(aa_sim, tmp_path):
    s, d, acks = run(aa_sim, tmp_path, "fault_relay")
    t = raised(s, "relay")
    assert len(t) == 1, s["faults"]
    coil = d["relay"]
    drop = d["t_s"][(d["t_s"] > 14.0) & (np.abs(np.diff(coil, prepend=coil[0])) > 0)][0]
    assert drop < t[0] <= drop + 0.003 + 0.001 + 0.005 + 0.002, (drop, t)  # release + bounce + margin
    assert [f["detail"] for f in s["faults"] if f["kind"] == "relay" and f["raised"]] == [7]  # welded
    assert np.all(d["drive_v"][(d["t_s"] > t[0]) & (d["t_s"] < 19.0)] == 0.0)
    kinds = [(a[2], a[3], a[4]) for a in acks]
    assert kinds[2] == ("clear_fault", False, "relay contact still disagrees with the coil")
    assert kinds[3] == ("clear_fault", True, "")  # the weld let go at 18 s
    assert kinds[4][:2] == ("goto", True)
    assert abs(d["q1_deg"][-1]) < 0.02 and abs(d["q2_deg"][-1]) < 0.02
    safe(s)


def test_stuck_rsl_reading_stops_the_alignment_and_clears_itself(aa_sim, tmp_path):
    s, d, _ = run(aa_sim, tmp_path, "fault_rsl_sensor")
    assert raised(s, "rsl_sensor") == [pytest.approx(12.0 + 1.0, abs=0.02)]  # one code for 1 s
    assert cleared(s, "rsl_sensor") == [pytest.approx(17.0 + 1.0, abs=0.05)]
    assert s["travel_deg"] == 0.0  # nothing was chased on a dead reading
    safe(s)


def test_brownout_at_speed_is_braked_short_of_the_stop_and_reported(aa_sim, tmp_path):
    s, d, acks = run(aa_sim, tmp_path, "fault_brownout")
    assert raised(s, "brownout") == [pytest.approx(17.0, abs=0.002)]  # at the first tick back
    assert cleared(s, "brownout") == [pytest.approx(17.5, abs=0.002)]
    moved = at(d, 17.0)["q1_deg"] - at(d, 14.0)["q1_deg"]
    assert at(d, 14.0)["q1_rate_dps"] > 15.0 and 0.0 < moved < 1.5, moved
    assert all(a[3] for a in acks)
    safe(s)
    # Without the brake the same run coasts into the hard stop: the test can fail.
    s0, _, _ = run(aa_sim, tmp_path, "fault_brownout", "--set", "motors.h.brake_torque_nm=0")
    assert s0["hard_stop_contacts"] >= 1


def test_overruns_and_a_hang_are_caught_by_the_scheduler_and_the_watchdog(aa_sim, tmp_path):
    s, d, _ = run(aa_sim, tmp_path, "fault_overrun")
    t = raised(s, "overrun")
    assert len(t) == 1 and 12.5 < t[0] <= 12.5 + 0.004, s["faults"]  # 3 ticks over the slot, seen on the 4th
    assert cleared(s, "overrun") == [pytest.approx(13.0 + 1.0, abs=0.002)]
    assert raised(s, "watchdog") == [pytest.approx(16.5 + 0.020, abs=0.002)]  # 20 ms watchdog
    assert np.all(d["drive_v"][(d["t_s"] >= t[0] + 0.001) & (d["t_s"] < 14.0)] == 0.0)
    safe(s)


def test_fault_event_errors_name_file_and_line(aa_sim, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[event]]\nt_s = 1\nkind = "fault"\nfault = "encoder"\nmode = "melted"\nduration_s = 1\n')
    result = run_sim(aa_sim, str(bad))
    assert result.returncode == 2
    assert result.stderr.strip() == (f"aa-sim: {bad}:5: event.fault.mode: 'melted' is not one of "
                                     "frozen | jump | reversed (fault 'encoder')")


def test_random_fault_schedule_is_seeded_and_leaves_the_mount_safe(aa_sim, tmp_path):
    inject = re.compile(r"^\s*([0-9.]+) s\s+inject fault (.*?)   \[", re.MULTILINE)
    runs = []
    for _ in range(2):
        path = tmp_path / "random.json"
        result = run_sim(aa_sim, "--random-faults", "6", "--seed", "5", "--duration", "120", "--summary-json", str(path))
        assert result.returncode == 0, result.stderr
        runs.append((inject.findall(result.stdout), json.loads(path.read_text())))
    (faults, s), (again, _) = runs
    assert len(faults) == 6 and faults == again  # the seed decides the schedule
    assert all(12.0 <= float(t) <= 120.0 for t, _ in faults)
    assert s["faults"], "the firmware saw none of six faults"
    safe(s)


def test_runaway_into_the_limit_switch_is_braked_short_of_the_hard_stop(aa_sim, tmp_path):
    s, d, _ = run(aa_sim, tmp_path, "fault_limit_runaway")
    limit = [f for f in s["faults"] if f["kind"] == "limit" and f["raised"]]
    assert limit and limit[0]["detail"] == 4 and limit[0]["axis"] == 0, s["faults"]  # the switch, on q1
    reached = d["t_s"][d["limit_switches"] > 0][0]  # the plant's switch closed during this step
    assert reached - 0.001 < limit[0]["t_s"] <= reached + 0.001
    assert np.all(d["drive_v"][d["t_s"] >= limit[0]["t_s"] + 0.001] == 0.0)
    assert d["q1_deg"].max() < 45.5  # stopped within half a degree of the switch
    assert s["past_soft_limit_s"] > 0.0  # the truth saw the excursion
    assert s["hard_stop_contacts"] == 0 and s["hot_switches"] == 0
