"""Hostile scenarios for the world (issue 10, items 14-16), through aa-sim: event lists far
longer than the run, 10^5 events, overlapping power losses. ctest label "abuse"."""
import json
import re
import subprocess
import sys

from conftest import run_sim

# Runs a command and prints the peak resident set of it (the only child) in kB.
PEAK_RSS = (
    "import resource, subprocess, sys\n"
    "code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode\n"
    "print(code, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
)


def peak_rss_kb(*command):
    out = subprocess.run([sys.executable, "-c", PEAK_RSS, *command], capture_output=True, text=True, timeout=60)
    code, rss_kb = out.stdout.split()
    return int(code), int(rss_kb)


def wind_event(t_s):
    return (f"[[event]]\nkind = \"wind\"\nt_s = {t_s}\namplitude_deg = 0.05\nfrequency_hz = 0.8\n"
            "gust_amplitude_deg = 0.1\ngust_rate_per_min = 60\ngust_duration_s = 4\nduration_s = 604800\n\n")


def test_week_long_gusty_winds_cost_memory_of_the_run_only(aa_sim, tmp_path):
    # Item 14: 100 winds of a week, 60 gusts/min, in a 1 s run took 2.1 GB (every gust of the
    # week drawn at the start). Now the gusts are drawn as the run goes: the default run's memory.
    path = tmp_path / "gales.toml"
    path.write_text("[sim]\nduration_s = 1\n\n" + "".join(wind_event(i / 100) for i in range(100)))
    assert len(path.read_bytes()) > 15000
    code, gales_kb = peak_rss_kb(aa_sim, str(path), "-q")
    assert code == 0
    _, calm_kb = peak_rss_kb(aa_sim, "--duration", "1", "-q")
    assert gales_kb < calm_kb + 20_000, (gales_kb, calm_kb)  # kB; the week's gusts were 2 GB


def test_hundred_thousand_events_fire_in_time_order(aa_sim, tmp_path):
    # Item 15: 10^5 slips of 0.0001 deg, back and forth, over a 60 s run; each is told once,
    # in time order, and the last leaves the base where the sum of all puts it. (Rescanned
    # every step they took 33 s; ctest's timeout of this test is 20 s.)
    count = 100_000
    path = tmp_path / "many.toml"
    times = [round(1.0 + (i * 7919) % 59_000 / 1000.0, 3) for i in range(count)]  # 1..60 s, unsorted
    path.write_text("[sim]\nduration_s = 60\n\n" + "".join(
        f"[[event]]\nkind = \"slip\"\nt_s = {t}\naz_deg = {0.0001 if i % 2 else -0.0001}\n" for i, t in enumerate(times)))
    summary = tmp_path / "s.json"
    result = run_sim(aa_sim, str(path), "--summary-json", str(summary))
    assert result.returncode == 0, result.stderr
    told = [float(m.group(1)) for m in re.finditer(r"^\s*([0-9.]+) s  slip: ", result.stdout, re.M)]
    assert len(told) == count
    assert told == sorted(times)
    assert json.loads(summary.read_text())["duration_s"] == 60.0


def test_overlapping_power_losses_are_one_outage_and_the_timeline_says_so(aa_sim, tmp_path):
    # Item 16: at 1 s for 10 s, and at 2 s for 1 s. The second was deferred to 11 s: the
    # firmware booted at 11 s, lost power again and booted at 12.001 s, while the timeline
    # said "2.000 s power loss for 1.0 s". Now: one outage from 1 s to 11 s.
    path = tmp_path / "overlap.toml"
    path.write_text("[sim]\nduration_s = 15\n\n"
                    "[[event]]\nkind = \"power_loss\"\nt_s = 1.0\nduration_s = 10.0\n\n"
                    "[[event]]\nkind = \"power_loss\"\nt_s = 2.0\nduration_s = 1.0\n")
    result = run_sim(aa_sim, str(path))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert any(re.match(r"\s+1\.000 s  power loss for 10\.0 s   \[", line) for line in lines), result.stdout
    assert any(re.match(r"\s+2\.000 s  power loss for 1\.0 s: the supply is off already \(since 1\.000 s\), merged",
                        line) for line in lines), result.stdout
    backs = [line for line in lines if "power back" in line]
    assert backs == ["   11.000 s  power back after 10.000 s off"], result.stdout
