#include "run/stop_signal.hpp"

#include <atomic>
#include <csignal>

namespace granseg {
namespace {
std::atomic<int> requested{0};
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need a lock-free flag");

extern "C" void on_stop_signal(int sig) {
  requested.store(sig, std::memory_order_relaxed);
  std::signal(sig, SIG_DFL);  // the next one is not caught
}
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

int stop_signal() { return requested.load(std::memory_order_relaxed); }

void clear_stop_request() { requested.store(0, std::memory_order_relaxed); }

}  // namespace granseg
