#include "app/interrupt.hpp"

#include <csignal>

namespace hrcsim::app {

namespace {
std::atomic<bool> interrupt_requested{false};
extern "C" void hrcsim_on_sigint(int) { interrupt_requested = true; }
} // namespace

std::atomic<bool>& SigintScope::flag() { return interrupt_requested; }

SigintScope::SigintScope() : previous_(std::signal(SIGINT, hrcsim_on_sigint)) {
  interrupt_requested = false;
}

SigintScope::~SigintScope() { std::signal(SIGINT, previous_); }

} // namespace hrcsim::app
