#pragma once
// SIGINT/SIGTERM ask a run to stop cleanly: it finishes the step it is in, writes a checkpoint,
// flushes its outputs and exits non-zero saying how to resume. A second signal of the same
// kind ends the process at once (the default action).
namespace granseg {

void install_stop_handlers();
// The signal that asked to stop, or 0.
int stop_signal();
// For tests: forget a request.
void clear_stop_request();

}  // namespace granseg
