"""aa-sim and aa-bench under hostile input (issue 10, items 4-13): bad arguments,
unwritable outputs, signals, unreadable and oddly named scenarios, huge values.

Every refusal is one line on stderr starting with the program's name; bad
input is exit 2, a write error exit 1, a stop by SIGINT / SIGTERM 130 / 143
with every output complete. Each test is its own ctest (abuse.<name>, label
"abuse"; tools/abuse runs them all).
"""
import json
import os
import pathlib
import signal
import subprocess
import time

import pytest

from conftest import run_sim

# A scenario with no events, so that a run of any length is valid.
EMPTY = "# no events\n"


@pytest.fixture
def empty(tmp_path) -> str:
    path = tmp_path / "empty.toml"
    path.write_text(EMPTY)
    return str(path)


@pytest.fixture(scope="session")
def aa_bench() -> str:
    path = os.environ.get("AA_BENCH")
    assert path and os.path.exists(path), "AA_BENCH must name the aa-bench binary (ctest sets it)"
    return path


def one_line(result: subprocess.CompletedProcess, program: str = "aa-sim") -> str:
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr[:2000]
    assert lines[0].startswith(f"{program}: "), lines[0][:2000]
    return lines[0]


def refused(result: subprocess.CompletedProcess, program: str = "aa-sim") -> str:
    assert result.returncode == 2, (result.returncode, result.stderr[:2000])
    return one_line(result, program)


# Item 4: --duration is checked as sim.duration_s is (0.01 .. 604800 s, finite);
# nan ran forever (the timeout of run_sim turns that into a failure).
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e12", "700000", "604800.5"])
def test_duration_range(aa_sim, empty, value):
    line = refused(run_sim(aa_sim, empty, "-q", "--duration", value))
    assert line.startswith(f"aa-sim: --duration {value}: sim.duration_s: "), line


# Item 5: values that used to run nothing (duration_s 0.0, outcome no_trigger) and exit 0.
@pytest.mark.parametrize("value", ["1e300", "2e19", "1e-9"])
def test_duration_nothing_simulated(aa_sim, empty, tmp_path, value):
    summary = tmp_path / "s.json"
    line = refused(run_sim(aa_sim, empty, "-q", "--duration", value, "--summary-json", str(summary)))
    assert "is out of range [0.01, 604800] s" in line, line
    assert not summary.exists()


# Item 6: a write error is exit 1 and one line naming the file.
@pytest.mark.parametrize("target", ["/dev/full", "/proc/version"])
@pytest.mark.parametrize("option", ["--csv", "--log", "--summary-json"])
def test_write_errors(aa_sim, empty, option, target):
    if not os.path.exists(target):
        pytest.skip(f"{target} is not on this machine")
    result = run_sim(aa_sim, empty, "-q", "--duration", "2", option, target)
    assert result.returncode == 1, (result.returncode, result.stderr)
    line = one_line(result)
    assert line.startswith(f"aa-sim: {target}: cannot write "), line


def test_write_error_on_stdout(aa_sim, empty):
    with open("/dev/full", "w") as full:
        result = subprocess.run([aa_sim, empty, "--duration", "1"], stdout=full, stderr=subprocess.PIPE,
                                text=True, timeout=120)
    assert result.returncode == 1
    assert one_line(result).startswith("aa-sim: stdout: cannot write"), result.stderr


def last_log_utime(path: pathlib.Path) -> int:
    import lcm  # the project's .venv has LCM's Python bindings
    last = -1
    for event in lcm.EventLog(str(path), "r"):
        last = max(last, event.timestamp)
    return last


# Item 7: a signal stops the run at the end of a tick, with every output complete.
@pytest.mark.parametrize("signum,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_clean_stop(aa_sim, tmp_path, signum, code):
    csv, log, summary = tmp_path / "run.csv", tmp_path / "run.lcmlog", tmp_path / "run.json"
    # memq://: live LCM inside the process, nothing on the network.
    proc = subprocess.Popen([aa_sim, "--realtime", "--lcm-url", "memq://", "--csv", str(csv), "--log", str(log),
                             "--summary-json", str(summary)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while (not csv.exists() or csv.stat().st_size < 8192) and time.monotonic() < deadline:
            time.sleep(0.05)  # waiting for the run to be under way (the CSV's first buffers), not a timing check
        assert proc.poll() is None, proc.stderr.read()
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == code, err
    assert err == ""
    data = json.loads(summary.read_text())
    assert data["outcome"] == "interrupted"
    assert 0 < data["duration_s"] < 60
    assert '"interrupted"' in out  # the printed summary too
    rows = csv.read_text().split("\n")
    assert rows[-1] == ""  # the last row is whole
    header, last = rows[0].split(","), rows[-2].split(",")
    assert len(last) == len(header)
    assert float(last[0]) == pytest.approx(data["duration_s"], abs=0.0105)  # the CSV runs to the stop (100 Hz)
    assert last_log_utime(log) / 1e6 == pytest.approx(data["duration_s"], abs=0.0205)  # and the log (50 Hz)


# Item 8: a scenario that cannot be read is exit 2, not an empty scenario.
def test_scenario_read_error(aa_sim, tmp_path):
    summary = tmp_path / "s.json"
    line = refused(run_sim(aa_sim, "/proc/self/mem", "--summary-json", str(summary)))
    assert line.startswith("aa-sim: /proc/self/mem: cannot read the scenario file: "), line
    assert not summary.exists()


# Item 9: a path that is not UTF-8 is escaped in the messages and the summary.
def test_non_utf8_path(aa_sim, tmp_path):
    path = os.path.join(os.fsencode(tmp_path), b"sc\xff\xfe.toml")
    with open(path, "w") as f:
        f.write(EMPTY)
    summary = tmp_path / "s.json"
    result = subprocess.run([os.fsencode(aa_sim), path, b"--duration", b"1", b"--summary-json", os.fsencode(summary)],
                            capture_output=True, timeout=120)
    assert result.returncode == 0, result.stderr
    out = result.stdout.decode("utf-8")  # valid UTF-8 whatever the path's bytes
    assert "outage_s" in out and "sc\\\\xff\\\\xfe.toml" in out
    data = json.loads(summary.read_text())
    assert data["scenario"].endswith("sc\\xff\\xfe.toml")
    bad = os.path.join(os.fsencode(tmp_path), b"bad\xff\xfe.toml")
    with open(bad, "w") as f:
        f.write("[link]\ncolour = 1\n")
    result = subprocess.run([os.fsencode(aa_sim), bad], capture_output=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.decode("utf-8").count("\n") == 1
    assert b"bad\\xff\\xfe.toml:2: link.colour: unknown key" in result.stderr


# Item 10: --seed is sim.seed (0 .. 9e15, an integer); --csv-hz must be finite.
@pytest.mark.parametrize("args", [["--seed", "-1"], ["--seed", "99999999999999999999999"], ["--seed", "9000000000000001"],
                                  ["--seed", "1.5"], ["--csv-hz", "nan"], ["--csv-hz", "inf"], ["--csv-hz", "0"]],
                         ids=lambda a: " ".join(a))
def test_seed_and_csv_hz(aa_sim, empty, tmp_path, args):
    line = refused(run_sim(aa_sim, empty, "-q", "--duration", "0.1", "--csv", str(tmp_path / "x.csv"), *args))
    assert line.startswith(f"aa-sim: {args[0]}"), line


def test_seed_at_its_maximum_runs(aa_sim, empty, tmp_path):
    summary = tmp_path / "s.json"
    result = run_sim(aa_sim, empty, "-q", "--duration", "0.1", "--seed", "9000000000000000", "--summary-json", str(summary))
    assert result.returncode == 0, result.stderr
    assert json.loads(summary.read_text())["seed"] == 9000000000000000


# Item 11: the mount's limits and start angles agree; the message gives the line of the key that breaks it.
def test_mount_limits_consistency(aa_sim, tmp_path):
    sets = ["mount.hard_stop_deg=3", "mount.limit_switch_deg=2", "mount.soft_limit_deg=1", "mount.q1_init_deg=45"]
    args = [a for s in sets for a in ("--set", s)]
    line = refused(run_sim(aa_sim, "-q", *args))
    assert line.startswith("aa-sim: --set mount.q1_init_deg=45: mount.q1_init_deg: "), line
    assert "mount.hard_stop_deg = 3 deg" in line and "from --set mount.hard_stop_deg=3" in line, line
    path = tmp_path / "mount.toml"
    path.write_text("[mount]\nhard_stop_deg = 3\nlimit_switch_deg = 2\nsoft_limit_deg = 1\nq2_init_deg = -4\n")
    line = refused(run_sim(aa_sim, str(path), "-q"))
    assert line.startswith(f"aa-sim: {path}:5: mount.q2_init_deg: mount.q2_init_deg = -4 deg must be inside"), line
    assert f"(mount.hard_stop_deg from {path}:2)" in line, line


# Item 12: every error is one line, prefixed "aa-sim:", exit 2.
@pytest.mark.parametrize("args", [["--no-such-option"], ["--csv-hz", "-3"], ["--duration"], ["/no/such/file.toml"],
                                  ["--random-faults", "x"], ["a.toml", "b.toml"]], ids=lambda a: " ".join(a))
def test_cli_errors_one_line(aa_sim, args):
    refused(run_sim(aa_sim, *args))


def test_duration_zero_message(aa_sim):
    line = refused(run_sim(aa_sim, "--duration", "0"))
    assert line == "aa-sim: --duration 0: sim.duration_s: 0 is out of range [0.01, 604800] s"


CROSS_FIELD = {
    "limit_switch": ("[mount]\nlimit_switch_deg = 40\n", ":2: mount.limit_switch_deg: mount.soft_limit_deg = 44 deg must be inside"),
    "hard_stop": ("[mount]\n\nhard_stop_deg = 45\n", ":3: mount.hard_stop_deg: mount.hard_stop_deg = 45 deg must be beyond"),
    "attenuator": ("[rsl]\nattenuator_db = 10\nattenuator_on_dbm = -50\nattenuator_off_dbm = -40\n",
                   ":4: rsl.attenuator_off_dbm: rsl.attenuator_off_dbm = -40 dBm must be below"),
    "step": ("[sim]\nstep_s = 0.0003\n", ":2: sim.step_s: 0.0003 does not divide"),
    # The firmware's refusal, behind the line of the key set last among those it names.
    "beam": ("[antenna]\ndiameter_m = 1.8\n[link]\nfrequency_ghz = 86\ndistance_km = 30\n",
             ":4: antenna.diameter_m, link.frequency_ghz, antenna.taper_p: beamwidth 0.141 deg is below"),
}


@pytest.mark.parametrize("name", sorted(CROSS_FIELD))
def test_cross_field_line(aa_sim, tmp_path, name):
    text, expected = CROSS_FIELD[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    line = refused(run_sim(aa_sim, str(path), "-q"))
    assert line.startswith(f"aa-sim: {path}{expected}"), line


def test_table_given_as_array(aa_sim, tmp_path):
    path = tmp_path / "t.toml"
    path.write_text("sim = [1, 2]\n")
    line = refused(run_sim(aa_sim, str(path)))
    assert line == f"aa-sim: {path}:1: sim: expected a table ([sim]), got an array"


LONG = {
    "string_value_50MB": lambda n: f'[link]\npolarization = "{"x" * n}"\n',
    "event_kind": lambda n: f'[[event]]\nt_s = 1\nkind = "{"x" * n}"\n',
    "key": lambda n: f'[sim]\n{"k" * n} = 1\n',
}


@pytest.mark.parametrize("name", sorted(LONG))
def test_long_value_cut(aa_sim, tmp_path, name):
    n = 50 * 2**20 if name.endswith("50MB") else 2**20
    path = tmp_path / "long.toml"
    path.write_text(LONG[name](n))
    line = refused(run_sim(aa_sim, str(path)))
    assert len(line) < 400 and " bytes)" in line, line[:1000]


def test_long_override_cut(aa_sim):
    line = refused(run_sim(aa_sim, "--set", "link.polarization=" + "x" * 100_000))
    assert len(line) < 400, line[:1000]


@pytest.mark.parametrize("url", ["bogus://x", "udpm://300.1.1.1:7667"])
def test_bad_lcm_url(aa_sim, empty, url):
    line = refused(run_sim(aa_sim, empty, "-q", "--duration", "0.1", "--lcm-url", url))
    assert line.startswith(f"aa-sim: --lcm-url {url}: LCM cannot open it"), line


def test_integer_key_messages(aa_sim):
    listing = run_sim(aa_sim, "--list-keys").stdout
    assert [l for l in listing.splitlines() if l.startswith("antenna.taper_p ")][0].endswith("(0 .. 3, integer)")
    for value in ["1.5", "4", "-1"]:
        line = refused(run_sim(aa_sim, "--set", f"antenna.taper_p={value}"))
        assert line.endswith(f"antenna.taper_p: {value} is not an integer in [0, 3]"), line


# Item 13: aa-bench checks its options as aa-sim does.
@pytest.mark.parametrize("args", [["soak", "--hours", "nan"], ["sim", "--seconds", "nan"], ["align", "--noise", "nan"],
                                  ["align", "--resolution", "inf"], ["servo", "--cap", "nan"], ["faults", "--timeout", "nan"],
                                  ["sim", "--seconds", "1e300"], ["soak", "--seed", "-1"],
                                  ["envelope", "--seed", "99999999999999999999999"], ["faults", "--runs", "nan"],
                                  ["no-such-command"]],
                         ids=lambda a: " ".join(a))
def test_bench_options(aa_bench, args):
    result = subprocess.run([aa_bench, *args], capture_output=True, text=True, timeout=60)
    line = refused(result, "aa-bench")
    if len(args) > 1:
        assert line.startswith(f"aa-bench: {args[1]}: "), line
