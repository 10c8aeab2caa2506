"""aa-gateway with Hamlib's own client: rotctl -m 2 (NET rotctl, 4.5.4) drives
aa-sim's firmware through the rotctld protocol."""
import re

from gateway_rig import wait_for

# In position: the firmware settles within 0.01 deg, then holds the joint inside its
# 0.03 deg deadband with the drive off; plus get_pos's two decimals.
IN_POSITION_DEG = 0.03 + 0.005


def numbers(text):
    return [float(x) for x in re.findall(r"-?\d+\.\d+", text)]


def test_set_pos_then_get_pos_until_in_position(rig):
    result = rig.rotctl("P", "10", "5")
    assert result.returncode == 0, result.stdout + result.stderr

    def in_position():
        r = rig.rotctl("p")
        assert r.returncode == 0, r.stdout + r.stderr
        az, el = numbers(r.stdout)
        return abs(az - 10) <= IN_POSITION_DEG and abs(el - 5) <= IN_POSITION_DEG
    wait_for(in_position, 30, "rotctl get_pos within the in-position window of (10, 5)")


def test_stop_park_and_get_info(rig):
    stop = rig.rotctl("S")
    assert stop.returncode == 0, stop.stdout + stop.stderr
    park = rig.rotctl("K")
    assert park.returncode == 0, park.stdout + park.stderr
    # Park is the last accepted aligned position: the calm hop's start, q = (0, 0).
    wait_for(lambda: all(abs(v) <= IN_POSITION_DEG for v in numbers(rig.rotctl("p").stdout)), 30,
             "park at the last aligned position (0, 0)")
    info = rig.rotctl("_")
    assert info.returncode == 0, info.stdout + info.stderr
    assert "aa-gateway" in info.stdout


def test_out_of_range_set_pos_is_refused_by_rotctl_itself(rig):
    sent_before = rig.metric("aa_commands_sent_total")
    result = rig.rotctl("P", "50", "0")
    # rotctl read the +/-44 deg soft limits from \dump_state and refuses on its own.
    assert result.returncode != 0
    assert "Invalid parameter" in result.stdout + result.stderr
    assert rig.metric("aa_commands_sent_total") == sent_before  # nothing reached the firmware


def test_dump_state_advertises_the_soft_limits(rig):
    state = rig.ask("\\dump_state\n", r"done\n$")
    assert state == ("1\n2\nmin_az=-44.000000\nmax_az=44.000000\nmin_el=-44.000000\nmax_el=44.000000\n"
                     "south_zero=0\nrot_type=AzEl\ndone\n")


def test_set_pos_is_rejected_while_an_alignment_runs_until_stop(rig):
    rig.send_firmware_command("KIND_START_ALIGN")  # on the calm hop: straight to peaking
    wait_for(lambda: rig.metric('aa_alignment_mode{mode="peak"}') == 1, 10, "the alignment to run")
    rejected = rig.rotctl("P", "1", "1")
    assert rejected.returncode != 0
    assert "rejected" in (rejected.stdout + rejected.stderr).lower(), rejected.stdout + rejected.stderr
    stop = rig.rotctl("S")  # aborts the alignment: the operator has the mount again
    assert stop.returncode == 0, stop.stdout + stop.stderr
    wait_for(lambda: rig.metric('aa_alignment_mode{mode="hold"}') == 1, 5, "HOLD after STOP")
    accepted = rig.rotctl("P", "1", "1")
    assert accepted.returncode == 0, accepted.stdout + accepted.stderr
