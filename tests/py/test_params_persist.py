"""Parameters set by command survive a power loss (scenarios/params_persist_power_loss.toml).

The timeline prints each GET_PARAM's and SET_PARAM's value in force under its ack
("key = value"); the firmware reboots once, and afterwards answers the values set
before the loss, not the defaults it answered first.
"""
import os
import re

from conftest import run_sim

SCENARIO = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios", "params_persist_power_loss.toml")
LINE = re.compile(r"^\s*([\d.]+) s    (\S+) = (-?\d+)$")


def values(stdout):
    """(t_s, key, value) of every parameter line of the timeline."""
    out = []
    for line in stdout.splitlines():
        m = LINE.match(line)
        if m:
            out.append((float(m.group(1)), m.group(2), int(m.group(3))))
    return out


def test_gains_set_before_a_power_loss_are_in_force_after_the_reboot(aa_sim):
    result = run_sim(aa_sim, SCENARIO)
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("REJECTED") == 0, result.stdout
    got = values(result.stdout)
    kp = [(t, v) for t, k, v in got if k == "servo[0].kp_mv_per_deg"]
    assert len(kp) == 3, result.stdout
    (t0, default_kp), (t1, before), (t2, after) = kp
    assert t0 < 1.0 and 1.0 < t1 < 3.0 and t2 > 4.0
    assert default_kp != 20000  # the default the firmware derives from the motors
    assert before == 20000
    assert after == 20000  # stored, and in force again after the reboot
    after_reboot = {k: v for t, k, v in got if t > 4.0}
    assert after_reboot["servo[0].ti_ms"] == 2000
    assert after_reboot["servo[0].td_ms"] == 100
    assert after_reboot["rsl.hold_ms"] == 3500
    assert "power loss for 1.0 s" in result.stdout
