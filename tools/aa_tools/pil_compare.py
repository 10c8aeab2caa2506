"""pil-compare: one scenario under the host SIL and under QEMU PIL, compared.

Runs aa-sim twice (--board sim, --board qemu) with the same arguments and
compares, bit for bit:
  * the CSV (every column: the plant driven by the firmware's outputs);
  * the timeline on stdout (acks, alignment events, relay switches, faults);
  * the summary JSON, but for its "host" and "pil" objects (host clocks);
  * the firmware's LCM records in the log: AA_COMMAND_ACK, AA_ALIGN_EVENT,
    AA_FAULT_EVENT, AA_ALIGN, AA_FAULT as bytes, AA_SERVO but for
    tick_work_max_us (the host's clock in SIL, the image's timer in PIL).
Prints one line per comparison and the link's figures; exit 0 only when
everything is identical and the link lost nothing, and within the budgets
asked for: --max-tick-instructions N (the worst tick of all tasks together
on the image, in instructions: timer counts x 1000 / timer_counts_per_us, as
one instruction is 1 ns under -icount shift=0) and --stack-margin-pct P (the
stack reserve at least P % over the painted high-water mark).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import lcm  # noqa: E402

SAME_BYTES = ["AA_COMMAND_ACK", "AA_ALIGN_EVENT", "AA_FAULT_EVENT", "AA_ALIGN", "AA_FAULT"]


def run(aa_sim: str, board: str, args: list[str], out: str, extra: list[str]) -> tuple[str, float]:
    cmd = [aa_sim, *args, "--board", board, "--csv", f"{out}.csv", "--summary-json", f"{out}.json",
           "--log", f"{out}.lcmlog", *extra]
    start = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - start
    if done.returncode != 0:
        sys.exit(f"pil-compare: {' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    return done.stdout, wall


def timeline(stdout: str) -> list[str]:
    # The summary's host and pil lines carry host clock figures.
    return [l for l in stdout.splitlines() if not l.startswith("  host ") and not l.startswith("  pil ")]


def records(path: str, servo_type) -> dict[str, list[tuple[int, bytes]]]:
    by_channel: dict[str, list[tuple[int, bytes]]] = {}
    for event in lcm.EventLog(path, "r"):
        data = event.data
        if event.channel == "AA_SERVO":
            msg = servo_type.decode(data)
            msg.tick_work_max_us = 0
            data = msg.encode()
        elif event.channel not in SAME_BYTES:
            continue
        by_channel.setdefault(event.channel, []).append((event.timestamp, data))
    return by_channel


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--aa-sim", required=True)
    p.add_argument("--lcmgen", required=True, help="directory holding the generated Python package aamsg")
    p.add_argument("--keep", help="keep the outputs under this prefix")
    p.add_argument("--max-tick-instructions", type=int, help="fail if the image's worst tick takes more")
    p.add_argument("--stack-margin-pct", type=float, help="fail if the stack reserve is less than this over the mark")
    p.add_argument("args", nargs=argparse.REMAINDER, help="aa-sim arguments (scenario, --duration ...)")
    o = p.parse_args()
    sys.path.insert(0, o.lcmgen)
    from aamsg import servo_status_t  # noqa: E402

    with tempfile.TemporaryDirectory() as tmp:
        prefix = o.keep or os.path.join(tmp, "run")
        sim_out, sim_wall = run(o.aa_sim, "sim", o.args, prefix + "-sim", [])
        pil_out, pil_wall = run(o.aa_sim, "qemu", o.args, prefix + "-qemu", [])
        checks = []
        with open(prefix + "-sim.csv", "rb") as a, open(prefix + "-qemu.csv", "rb") as b:
            csv_sim, csv_pil = a.read(), b.read()
        rows = csv_sim.count(b"\n")
        checks.append(("csv", csv_sim == csv_pil, f"{rows} rows"))
        t_sim, t_pil = timeline(sim_out), timeline(pil_out)
        checks.append(("timeline", t_sim == t_pil, f"{sum(1 for l in t_sim if l.startswith('  ') and ' s  ' in l)} events"))
        with open(prefix + "-sim.json") as a, open(prefix + "-qemu.json") as b:
            j_sim, j_pil = json.load(a), json.load(b)
        pil = j_pil.pop("pil", {})
        for j in (j_sim, j_pil):
            j.pop("host", None)
        checks.append(("summary", j_sim == j_pil, f"outcome {j_sim.get('outcome')}"))
        r_sim = records(prefix + "-sim.lcmlog", servo_status_t)
        r_pil = records(prefix + "-qemu.lcmlog", servo_status_t)
        for channel in ["AA_SERVO", *SAME_BYTES]:
            a, b = r_sim.get(channel, []), r_pil.get(channel, [])
            checks.append((channel, a == b, f"{len(a)} records"))
    ok = all(same for _, same, _ in checks) and pil.get("link_ok", False)
    per_count = 1000.0 / pil.get("timer_counts_per_us", 25)  # instructions per timer count
    tasks = pil.get("task_work_timer_counts", {})
    worst = {name: round(t.get("worst", 0) * per_count) for name, t in tasks.items()}
    budgets = []
    if o.max_tick_instructions is not None:
        budgets.append((f"worst tick <= {o.max_tick_instructions} instructions",
                        worst.get("tick", 0) <= o.max_tick_instructions))
    mark, reserve = pil.get("stack_high_water_bytes", 0), pil.get("stack_size_bytes", 0)
    if o.stack_margin_pct is not None:
        budgets.append((f"stack reserve >= {o.stack_margin_pct:g} % over the mark",
                        reserve >= mark * (1.0 + o.stack_margin_pct / 100.0)))
    ok = ok and all(met for _, met in budgets)
    for name, same, detail in checks:
        print(f"  {name:16s} {'identical' if same else 'DIFFERENT'} ({detail})")
    print(f"  link             requests {pil.get('requests')}, telemetry frames {pil.get('telemetry_frames')}, "
          f"lost {pil.get('lost_requests', 0) + pil.get('lost_replies', 0)}, link_ok {pil.get('link_ok')}, "
          f"{pil.get('requests_per_s', 0):.0f} requests/s")
    print(f"  wall             sim {sim_wall:.1f} s, qemu {pil_wall:.1f} s")
    print("  worst, instr.    " + ", ".join(f"{name} {w}" for name, w in worst.items()))
    print(f"  stack            high-water {mark} B of {reserve} B")
    for name, met in budgets:
        print(f"  budget           {name}: {'met' if met else 'MISSED'}")
    print("pil-compare: " + ("IDENTICAL" if ok else "DIFFERENT"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
