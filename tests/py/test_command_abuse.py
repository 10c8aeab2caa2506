"""Command floods (issue 10, items 2 and 3): every command is acknowledged or counted as lost, nothing is silent.

ctest label "abuse". The live test uses LCM over loopback multicast (ttl=0) on a port of its own.
"""
import json
import os
import random
import subprocess
import threading
import time

import lcm
from aamsg import command_ack_t, command_t, servo_status_t

from conftest import run_sim


def summary_of(path):
    return json.loads(path.read_text())


def answered(summary):
    return summary["commands_accepted"] + summary["commands_rejected"] + summary["commands_busy"]


def test_a_burst_of_1000_scenario_commands_gets_1000_acks(aa_sim, tmp_path):
    scenario = tmp_path / "burst.toml"
    scenario.write_text("[sim]\nduration_s = 3\n" + '[[command]]\nt_s = 1.0\nkind = "stop"\n' * 1000)
    out = tmp_path / "s.json"
    result = run_sim(aa_sim, str(scenario), "-q", "--summary-json", str(out))
    assert result.returncode == 0, result.stderr
    s = summary_of(out)
    assert answered(s) == 1000, s
    # 64 frames answered per 10 ms command cycle, 16 of them run.
    assert (s["commands_accepted"], s["commands_busy"], s["commands_rejected"]) == (256, 744, 0)
    assert (s["commands_lost"], s["commands_unread"]) == (0, 0)


class AckListener:
    """Collects acks and the firmware's servo status from aa-sim, on its own thread."""

    def __init__(self, url):
        self.lc = lcm.LCM(url)
        self.acks = []
        self.status = None
        self.lc.subscribe("AA_COMMAND_ACK", self._ack).set_queue_capacity(0)
        self.lc.subscribe("AA_SERVO", self._status).set_queue_capacity(0)
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _ack(self, _channel, data):
        self.acks.append(command_ack_t.decode(data))

    def _status(self, _channel, data):
        self.status = servo_status_t.decode(data)

    def _run(self):
        while not self.stop:
            self.lc.handle_timeout(20)


def test_a_live_flood_is_acked_or_counted_as_lost(aa_sim, tmp_path):
    url = f"udpm://239.255.76.67:{random.randint(20000, 60000)}?ttl=0"
    out = tmp_path / "s.json"
    scenario = tmp_path / "quiet.toml"
    scenario.write_text("[sim]\nduration_s = 5\n")  # no events: the mount at rest, the flood alone
    sim = subprocess.Popen([aa_sim, str(scenario), "--realtime", "--lcm-url", url, "-q", "--summary-json", str(out)],
                           stderr=subprocess.PIPE, text=True)
    listener = AckListener(url)
    try:
        deadline = time.monotonic() + 10
        while listener.status is None and time.monotonic() < deadline:  # aa-sim is up
            time.sleep(0.01)
        assert listener.status is not None, "no telemetry from aa-sim"
        n = 10000
        sender = lcm.LCM(url)
        started = time.monotonic()
        for seq in range(1, n + 1):
            c = command_t()
            c.seq, c.kind = seq, command_t.KIND_STOP
            sender.publish("AA_COMMAND", c.encode())
        send_s = time.monotonic() - started
        _, stderr = sim.communicate(timeout=30)
    finally:
        if sim.poll() is None:
            sim.kill()
        listener.stop = True
        listener.thread.join(timeout=5)
    assert sim.returncode == 0, stderr
    s = summary_of(out)
    seqs = [a.seq for a in listener.acks]
    assert len(seqs) == len(set(seqs)), "a command was acknowledged twice"
    assert set(seqs) <= set(range(1, n + 1))
    # Each command was answered, lost on the way (counted), or still unread at the end.
    assert answered(s) <= n
    assert answered(s) + s["commands_lost"] + s["commands_unread"] >= n, (s, send_s)
    assert listener.status.commands_lost <= s["commands_lost"]
    print(f"flood: {n} sent in {send_s:.3f} s; answered {answered(s)} (busy {s['commands_busy']}), "
          f"lost {s['commands_lost']}, unread {s['commands_unread']}; acks seen by the sender {len(seqs)}")
