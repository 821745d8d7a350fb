// Ctrl-C for long commands: while a SigintScope lives, SIGINT sets a flag the library's jobs poll
// (lab::JobControl::cancel) instead of killing the process, so they can keep what is finished.
#pragma once

#include <atomic>

namespace hrcsim::app {

class SigintScope {
public:
  SigintScope();  ///< clears the flag and installs the handler
  ~SigintScope(); ///< restores the previous handler
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

  /// Set by SIGINT (or by a test hook that simulates it).
  static std::atomic<bool>& flag();

private:
  void (*previous_)(int);
};

} // namespace hrcsim::app
