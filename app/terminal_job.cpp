#include "app/terminal_job.hpp"

#include "app/progress.hpp"

#include <chrono>
#include <cstdio>
#include <unistd.h>

namespace hrcsim::app {

TerminalJob::TerminalJob(bool quiet, std::ostream& err, std::size_t stop_after_units)
    : bar_(!quiet && ::isatty(STDERR_FILENO)) {
  control_.cancel = &SigintScope::flag();
  control_.warning = [&err](const std::string& w) { err << "hrcsim: warning: " << w << "\n"; };
  control_.progress = [this, stop_after_units, start = std::chrono::steady_clock::now()](std::size_t done,
                                                                                         std::size_t total) {
    if (stop_after_units && done >= stop_after_units)
      SigintScope::flag() = true;
    if (bar_)
      print_progress(done, total, start); // ends its line itself once done == total
  };
}

void TerminalJob::end_bar_line() const {
  if (bar_)
    std::fprintf(stderr, "\n");
}

} // namespace hrcsim::app
