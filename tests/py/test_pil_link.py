"""Processor in the loop: the link's checks (docs/pil.md).

aa-sim --board qemu runs the firmware on the Cortex-M4 image under QEMU.
Every tick request and every reply is CRC-checked and sequence-numbered; a
damaged request is refused by the image (no tick runs, as a board that
missed an input), and the run's summary counts it and says the link was not
clean. --pil-corrupt-every N flips one payload bit of every Nth tick request.
"""
import json

from conftest import run_sim

QUIET = "[sim]\nduration_s = 2.0\n"


def run_pil(aa_sim, tmp_path, *extra):
    scenario = tmp_path / "quiet.toml"
    scenario.write_text(QUIET)
    summary = tmp_path / "summary.json"
    done = run_sim(aa_sim, str(scenario), "--board", "qemu", "--summary-json", str(summary), "-q", *extra)
    assert done.returncode == 0, done.stderr
    return json.loads(summary.read_text())["pil"]


def test_clean_link_loses_nothing(aa_sim, tmp_path):
    pil = run_pil(aa_sim, tmp_path)
    assert pil["requests"] == 2001  # the power-on reset and one tick per ms
    assert pil["replies"] == pil["requests"]
    assert pil["lost_requests"] == pil["lost_replies"] == pil["image_rx_errors"] == pil["host_rx_errors"] == 0
    assert pil["telemetry_missing"] == pil["sequence_errors"] == 0
    assert pil["link_ok"] is True
    assert pil["task_work_timer_counts"]["servo"]["runs"] == 2000


def test_damaged_requests_are_detected_and_counted(aa_sim, tmp_path):
    pil = run_pil(aa_sim, tmp_path, "--pil-corrupt-every", "100")
    assert pil["corrupted_on_purpose"] == 20
    # The image saw each bad CRC and refused that request; the host counted it.
    assert pil["image_rx_errors"] == 20
    assert pil["lost_requests"] == 20
    assert pil["replies"] == pil["requests"] - 20
    assert pil["link_ok"] is False
    # The firmware missed those ticks: 20 fewer servo runs.
    assert pil["task_work_timer_counts"]["servo"]["runs"] == 2000 - 20
