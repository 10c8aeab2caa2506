"""The closed servo loop of `aa-bench sim --compare-python`, simulated with
python-control: the paper's DC motor and gear, b / (s (s + a)) from volts to
load degrees, held over each step (ZOH, control.c2d), in a loop with the
discrete parallel PID u_k = kp e_k + ki dt sum_{i<=k} e_i + kd (e_k - e_{k-1}) / dt
(C(z) = kp + ki dt z / (z - 1) + kd (z - 1) / (z dt)), closed by
control.feedback and simulated by control.forced_response for a setpoint step
(4 states, the step dt, duration_s simulated seconds).

Usage: python servo_loop_python.py '{"a": .., "b": .., "kp": .., "ki": .., "kd": ..,
        "dt_s": .., "duration_s": .., "step_deg": .., "every": .., "repeats": ..}'
Prints JSON: the wall seconds of each forced_response call (the loop's
construction is not timed), the state count, and the response every `every` steps.
"""
import json
import sys
import time

import control
import numpy as np


def main():
    p = json.loads(sys.argv[1])
    dt = p["dt_s"]
    plant = control.c2d(control.tf([p["b"]], [1.0, p["a"], 0.0]), dt, method="zoh")
    z = control.tf([1.0, 0.0], [1.0], dt)
    pid = p["kp"] + p["ki"] * dt * z / (z - 1) + p["kd"] / dt * (z - 1) / z
    loop = control.ss(control.feedback(pid * plant, 1))
    steps = int(round(p["duration_s"] / dt))
    t = np.arange(steps) * dt
    u = np.full(steps, p["step_deg"])
    walls = []
    for _ in range(p["repeats"]):
        start = time.perf_counter()
        response = control.forced_response(loop, T=t, U=u)
        walls.append(time.perf_counter() - start)
    y = np.asarray(response.outputs).reshape(-1)
    print(json.dumps({"wall_s": walls, "states": int(loop.nstates), "steps": steps,
                      "samples": y[:: p["every"]].tolist()}))


if __name__ == "__main__":
    main()
