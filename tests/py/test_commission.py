"""Commissioning from a rough bearing (issue 12): the installer points the dish by
compass and eye, 12 deg off in azimuth and 9 deg in elevation, and sends COMMISSION
with that bearing and a 16 deg search radius; the mount has no last good position in
NV. The figures come from the plant's truth (summary JSON, CSV) and from what the
firmware published (AA_ALIGN in the LCM log).

On the code before the command existed, the scenario does not load: `commission` is
not a command kind (aa-sim exits 2).
"""
import json
import os
import sys

import numpy as np

from conftest import run_sim
from test_alignment_scenarios import ALIGN_LINE, SCENARIOS, timeline

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
from aa_tools.lcmlog import read_log  # noqa: E402

BEARING_DEG = (12.0, -9.0)
RADIUS_DEG = 16.0
COMMAND_T_S = 1.0
# A leg brakes past its end by at most a few hundredths of a degree (max_overshoot_deg).
OVERSHOOT_DEG = 0.1


def test_commission_from_a_rough_bearing_aligns_measures_and_stores(aa_sim, tmp_path):
    log = tmp_path / "commission.lcm"
    summary, csv = tmp_path / "commission.json", tmp_path / "commission.csv"
    result = run_sim(aa_sim, os.path.join(SCENARIOS, "commission_rough_bearing.toml"), "--summary-json", str(summary),
                     "--csv", str(csv), "--csv-hz", "20", "--log", str(log))
    assert result.returncode == 0, result.stderr
    s = json.loads(summary.read_text())
    events = [(float(t), a, b, r) for t, a, b, r in ALIGN_LINE.findall(result.stdout)]
    d = np.genfromtxt(csv, delimiter=",", names=True)
    why = f"\noutcome={s['outcome']} final_loss_db={s['final_loss_db']} realign_time_s={s['realign_time_s']}\n{timeline(events)}"
    assert events[0][1:] == ("monitor", "acquire", "operator: COMMISSION: searching around the bearing"), why
    assert s["outcome"] == "realigned", why
    assert s["final_loss_db"] <= 0.2, why
    assert s["sidelobe_lock"] is False, why
    assert s["hot_switches"] == 0 and s["hard_stop_contacts"] == 0
    assert events[-1][2] == "monitor" and events[-1][3] == "aligned on the main beam", why
    # The searched area: the bearing +- the radius on each axis, from the command on.
    after = d["t_s"] >= COMMAND_T_S
    for axis, name in enumerate(("q1_deg", "q2_deg")):
        off = np.abs(d[name][after] - BEARING_DEG[axis])
        assert off.max() <= RADIUS_DEG + OVERSHOOT_DEG, f"{name} left the radius: {off.max():.3f} deg" + why
    # The reference was measured on the peak and the position stored in NV.
    status = [r.message for r in read_log(str(log)) if r.channel == "AA_ALIGN"]
    first, last = status[0], status[-1]
    assert first.reference_measured == 0 and list(first.last_good_q_mdeg) == [0, 0]
    assert last.reference_measured == 1, why
    assert abs(last.rsl_expected_cdbm / 100.0 - s["final_rsl_dbm"]) <= 0.5, "the reference is the level on the peak"
    for axis in range(2):
        assert abs(last.last_good_q_mdeg[axis] / 1000.0 - s["final_q_deg"][axis]) <= 0.05, "NV holds where it aligned"
    assert max(abs(q) for q in last.last_good_q_mdeg) > 0, "a position was stored"


def test_a_commission_wider_than_the_configured_radius_is_refused_and_changes_nothing(aa_sim, tmp_path):
    toml = tmp_path / "wide.toml"
    text = open(os.path.join(SCENARIOS, "commission_rough_bearing.toml")).read()
    toml.write_text(text.replace("radius_deg = 16.0", "radius_deg = 33.0").replace("duration_s = 240.0", "duration_s = 5.0"))
    result = run_sim(aa_sim, str(toml))
    assert result.returncode == 0, result.stderr
    assert "commission: REJECTED: search radius beyond the configured search_radius_mdeg" in result.stdout, result.stdout
    # Nothing changed: the firmware goes its own way (a start far below the reference), not the commission's.
    assert "COMMISSION" not in result.stdout
