"""Every value inside the ranges `aa-sim --list-keys` prints runs; what the firmware cannot serve is refused.

Issue 9: "Every value inside the documented ranges gives a configuration that
works, or the range is narrowed. A configuration the firmware cannot serve is
refused by aa-sim with exit 2 and one line naming the key and the reason."
"""
import pathlib
import subprocess
import sys

import pytest

from conftest import run_sim

ROOT = pathlib.Path(__file__).resolve().parents[2]

# A second base unlike the default: no rain or wind, another seed, an in-lobe
# slip early enough for a short run.
SLIP_BASE = """
[sim]
seed = 14

[[event]]
t_s = 1.0
kind = "slip"
az_deg = 0.9
el_deg = -0.6
"""


def test_every_value_inside_the_ranges_runs(aa_sim, tmp_path):
    slip = tmp_path / "slip.toml"
    slip.write_text(SLIP_BASE)
    result = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "key-sweep"), "--aa-sim", aa_sim, "--check", "--between", "1",
         "--base", "default:10", "--base", f"{slip}:3"],
        capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    assert " 0 did not exit 0" in result.stdout


# Combinations the firmware cannot serve, each named by its keys, and values outside the ranges.
REFUSED = [
    # A 1.8 m dish at 86 GHz: a 0.14 deg beam.
    (["antenna.diameter_m=1.8", "link.frequency_ghz=86", "link.distance_km=30"],
     "antenna.diameter_m, link.frequency_ghz, antenna.taper_p: beamwidth 0.141 deg is below the firmware's minimum 0.2 deg"),
    # Two 1.8 m dishes 500 m apart: the planned RSL is above any reading's range.
    (["link.distance_km=0.5", "antenna.diameter_m=1.8", "link.far_diameter_m=1.8"], "link.distance_km, "),
    (["rsl.max_dbm=-30", "link.tx_power_dbm=40"], "rsl.max_dbm, link.distance_km, link.tx_power_dbm, link.frequency_ghz, antenna.diameter_m, link.far_diameter_m: "
     "top of the RSL reading's range -30 dBm is at or below the expected RSL -11.54 dBm"),
    (["rsl.min_dbm=-60", "link.distance_km=30"], "rsl.min_dbm, link.distance_km, link.tx_power_dbm, link.frequency_ghz, antenna.diameter_m, link.far_diameter_m: "
     "bottom of the RSL reading's range -60 dBm is not below the alarm threshold (the expected RSL less the alarm margin) -61.22 dBm"),
    (["rsl.update_hz=0.5"], "rsl.update_hz: 0.5 is out of range [1, 1000] Hz"),
    (["rsl.agc_tau_s=2.5"], "rsl.agc_tau_s: 2.5 is out of range [0, 2] s"),
    (["link.frequency_ghz=2"], "link.frequency_ghz: 2 is out of range [6, 100] GHz"),
    (["antenna.diameter_m=5"], "antenna.diameter_m: 5 is out of range [0.2, 1.8] m"),
    (["link.distance_km=0.05"], "link.distance_km: 0.05 is out of range [0.5, 200] km"),
]


@pytest.mark.parametrize("settings,expected", REFUSED, ids=[" ".join(s) for s, _ in REFUSED])
def test_unservable_is_exit_2_with_one_line_naming_the_key(aa_sim, settings, expected):
    args = ["-q", "--duration", "10"]
    for s in settings:
        args += ["--set", s]
    result = run_sim(aa_sim, *args)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("aa-sim: "), lines[0]
    assert expected in lines[0], lines[0]
    assert settings[0].split("=")[0] in lines[0], lines[0]


def test_the_slowest_reading_and_longest_agc_served_run(aa_sim):
    # 1 Hz and a 2 s AGC: a 2.5 s lag, inside the firmware's 2.55 s angle history.
    result = run_sim(aa_sim, "-q", "--duration", "10", "--set", "rsl.update_hz=1", "--set", "rsl.agc_tau_s=2")
    assert result.returncode == 0, result.stderr
