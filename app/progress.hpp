// The progress bar long commands draw on a terminal's stderr: runs done, rate and ETA.
#pragma once

#include <chrono>
#include <cstddef>

namespace hrcsim::app {

/// Redraws "[####....] done/total runs, rate/s, ETA s" on stderr; a newline once done == total.
void print_progress(std::size_t done, std::size_t total, std::chrono::steady_clock::time_point start);

} // namespace hrcsim::app
