// How a long command's job meets the terminal, written once for every such command: Ctrl-C
// cancels it (the job keeps what it finished), a progress bar on a terminal's stderr unless
// --quiet, warnings as "hrcsim: warning: ..." lines, and a hidden --stop-after-units that acts as
// Ctrl-C after that many units (for tests).
#pragma once

#include "app/interrupt.hpp"
#include "lab/job.hpp"

#include <cstddef>
#include <ostream>

namespace hrcsim::app {

class TerminalJob {
public:
  TerminalJob(bool quiet, std::ostream& err, std::size_t stop_after_units = 0);

  /// Runs job(control); an interrupted job ends the bar's line before Interrupted goes on.
  template <class Job> auto run(Job&& job) {
    try {
      return job(static_cast<const lab::JobControl&>(control_));
    } catch (const lab::Interrupted&) {
      end_bar_line();
      throw;
    }
  }

private:
  void end_bar_line() const;

  SigintScope sigint_;
  bool bar_;
  lab::JobControl control_;
};

} // namespace hrcsim::app
