#!/usr/bin/env python3
"""Writes the seed inputs of command_fuzz to fuzz/corpus/command/.

Run with the generated Python LCM types on the path:
    PYTHONPATH=build/lcmgen .venv/bin/python fuzz/make_command_corpus.py
Input layout (see command_fuzz.cpp): a mount start byte, then records
[delay ticks][len lo][len hi][frame bytes].
"""
import pathlib
import struct

from aamsg import command_t

C = command_t


def cmd(seq, kind, **fields):
    c = command_t()
    c.seq, c.kind = seq, kind
    for name, value in fields.items():
        setattr(c, name, value)
    return c.encode()


def record(frame, delay=5):
    return struct.pack("<BH", delay, len(frame)) + frame


seeds = {
    "stop": [cmd(1, C.KIND_STOP)],
    "goto": [cmd(1, C.KIND_GOTO, q_mdeg=[2000, -1500])],
    "goto_limit": [cmd(1, C.KIND_GOTO, q_mdeg=[44000, -44000])],
    "goto_beyond": [cmd(1, C.KIND_GOTO, q_mdeg=[44001, 0])],
    "jog": [cmd(1, C.KIND_JOG, axis=C.AXIS_Q2, delta_mdeg=-1000)],
    "jog_beyond": [cmd(1, C.KIND_JOG, axis=C.AXIS_Q1, delta_mdeg=88000)],
    "set_gains": [cmd(1, C.KIND_SET_GAINS, axis=C.AXIS_Q1, kp_mv_per_deg=40000, ti_ms=200, td_ms=0)],
    "set_gains_bad": [cmd(1, C.KIND_SET_GAINS, axis=C.AXIS_Q2, kp_mv_per_deg=0, ti_ms=200, td_ms=0)],
    "start_align": [cmd(1, C.KIND_START_ALIGN)],
    "abort": [cmd(1, C.KIND_ABORT)],
    "hold": [cmd(1, C.KIND_HOLD)],
    "set_expected_rsl": [cmd(1, C.KIND_SET_EXPECTED_RSL, expected_rsl_cdbm=-4500)],
    "set_thresholds": [cmd(1, C.KIND_SET_THRESHOLDS, alarm_margin_cdb=600, hysteresis_cdb=200, hold_ms=2000)],
    "clear_fault": [cmd(1, C.KIND_CLEAR_FAULT)],
    "get_param": [cmd(1, C.KIND_GET_PARAM, param_id=0)],
    "set_param": [cmd(1, C.KIND_SET_PARAM, param_id=9, param_value=3000)],
    "commission": [cmd(1, C.KIND_COMMISSION, q_mdeg=[12000, -9000], radius_mdeg=16000)],
    "unknown_kind": [cmd(1, C.KIND_COMMISSION + 1)],
    "sequence": [cmd(1, C.KIND_GOTO, q_mdeg=[1000, 1000]), cmd(2, C.KIND_JOG, axis=C.AXIS_Q1, delta_mdeg=500),
                 cmd(3, C.KIND_STOP), cmd(4, C.KIND_START_ALIGN), cmd(5, C.KIND_HOLD), cmd(6, C.KIND_ABORT),
                 cmd(7, C.KIND_CLEAR_FAULT)],
    "truncated": [cmd(1, C.KIND_GOTO, q_mdeg=[1000, 0])[:-3]],
    "too_long": [cmd(1, C.KIND_STOP) + bytes(300)],
    "bad_fingerprint": [bytes(8) + cmd(1, C.KIND_STOP)[8:]],
}
# Accepted gains the loop cannot follow, then a goto to the limit from 0.1 deg
# inside it (issue 10: kp 8 V/deg ti 0.1 s, kp 0.5 V/deg ti 0.01 s passed it).
for kp, ti, td in [(8000, 100, 0), (500, 10, 0), (1000000, 0, 10000), (100, 60000, 0), (30000, 10, 200)]:
    seeds[f"gains_kp{kp}_ti{ti}_td{td}_limit"] = [
        cmd(1, C.KIND_SET_GAINS, axis=C.AXIS_Q1, kp_mv_per_deg=kp, ti_ms=ti, td_ms=td),
        cmd(2, C.KIND_SET_GAINS, axis=C.AXIS_Q2, kp_mv_per_deg=kp, ti_ms=ti, td_ms=td),
        cmd(3, C.KIND_GOTO, q_mdeg=[44000, 44000])]

out = pathlib.Path(__file__).resolve().parent / "corpus" / "command"
out.mkdir(parents=True, exist_ok=True)
for name, frames in seeds.items():
    # Start at rest, except the limit seeds: both joints at 43.9 deg (start bytes in command_fuzz.cpp).
    start = 0b0101 if "limit" in name or "beyond" in name else 0
    data = bytes([start]) + b"".join(record(f, delay=0 if i == 0 else 12) for i, f in enumerate(frames))
    (out / name).write_bytes(data)
print(f"{len(seeds)} seeds in {out}")
