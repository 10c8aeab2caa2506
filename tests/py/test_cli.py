"""aa-sim's command line: bad scenarios give one line naming file, line and key, and exit code 2."""
import json

import pytest

from conftest import run_sim

BAD_SCENARIOS = {
    "unknown_key": ("[link]\ndistance_km = 2.0\nfrequncy_ghz = 38\n", ":3: link.frequncy_ghz: unknown key"),
    "wrong_type": ("[antenna]\ndiameter_m = \"big\"\n", ":2: antenna.diameter_m: expected a number [m], got a string"),
    "negative_distance": ("[link]\ndistance_km = -2\n", ":2: link.distance_km: -2 is out of range"),
    "event_after_end": (
        "[sim]\nduration_s = 5\n\n[[event]]\nt_s = 9\nkind = \"slip\"\naz_deg = 1\n",
        ":4: event.t_s: 9 s is after the end of the run",
    ),
    "syntax": ("[sim\nduration_s = 5\n", ":1: TOML syntax"),
    "unknown_event": ("[[event]]\nt_s = 1\nkind = \"earthquake\"\n", ":3: event.kind: 'earthquake' is not one of"),
}


@pytest.mark.parametrize("name", sorted(BAD_SCENARIOS))
def test_bad_scenario_is_one_line_and_exit_2(aa_sim, tmp_path, name):
    text, expected = BAD_SCENARIOS[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    result = run_sim(aa_sim, str(path), "--summary-json", str(tmp_path / "s.json"))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"aa-sim: {path}{expected}"), lines[0]
    assert result.stdout == ""
    assert not (tmp_path / "s.json").exists()  # nothing ran


def test_bad_override_is_exit_2(aa_sim):
    result = run_sim(aa_sim, "--set", "antenna.diameter_m=-1", "-q")
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "aa-sim: --set antenna.diameter_m=-1: antenna.diameter_m: -1 is out of range [0.2, 1.8] m"
    )


def test_missing_file_and_bad_option_are_exit_2(aa_sim, tmp_path):
    assert run_sim(aa_sim, str(tmp_path / "nope.toml")).returncode == 2
    assert run_sim(aa_sim, "--csv-hz", "-3").returncode == 2
    assert run_sim(aa_sim, "--no-such-option").returncode == 2


def test_list_keys_has_key_default_unit_meaning(aa_sim):
    result = run_sim(aa_sim, "--list-keys")
    assert result.returncode == 0
    rows = {line.split()[0]: line.split(None, 3) for line in result.stdout.splitlines()}
    assert rows["antenna.diameter_m"][1:3] == ["0.3", "m"]
    assert rows["link.frequency_ghz"][1:3] == ["38.5", "GHz"]
    assert "event.slip.az_deg" in rows and "drive.volts" in rows
    assert all(len(r) == 4 for r in rows.values())


def test_default_run_and_set_override(aa_sim, tmp_path):
    summary = tmp_path / "s.json"
    result = run_sim(aa_sim, "--duration", "20", "--set", "antenna.diameter_m=0.6", "--summary-json", str(summary))
    assert result.returncode == 0, result.stderr
    assert "slip" in result.stdout
    data = json.loads(summary.read_text())
    assert data["duration_s"] == pytest.approx(20.0)
    assert data["hot_switches"] == 0
    # the slip at 10 s drops the RSL far below the threshold of the firmware's alarm, and it reacts
    assert data["min_rsl_dbm"] < -60
    assert data["trigger_time_s"] is not None
