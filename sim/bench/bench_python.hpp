#pragma once
#include <string>

namespace aa::bench {

struct PythonCompareOptions {
  double simulated_s = 60.0;
  int repeats = 3;
  std::string python;  // the interpreter with python-control (default: the project's .venv)
};

// The paper's closed servo loop (DC motor, gear, parallel PID at 1 kHz, a
// setpoint step) simulated here and by python-control (tools/servo_loop_python.py)
// side by side: both times, their ratio, and how far the two responses differ.
int run_python_compare(const PythonCompareOptions& options);

}  // namespace aa::bench
