#pragma once
// SIGINT and SIGTERM ask the run to stop at the end of the current tick, so
// that every output is flushed and closed and the summary written (outcome
// "interrupted"). A second signal ends the process at once (default action).
namespace aa::sim {

void install_stop_handlers();

// The signal that asked to stop, 0 while none did.
int stop_signal();

}  // namespace aa::sim
