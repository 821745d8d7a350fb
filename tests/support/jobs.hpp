// A job stopped part-way as Ctrl-C would stop it: the progress callback sets the cancel flag once
// `units` units are done, and (when given) checks the total the job announces.
#pragma once

#include "lab/job.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

namespace hrcsim::testing {

class StopAfter {
public:
  explicit StopAfter(std::size_t units, std::size_t expected_total = 0) {
    control.cancel = &stop_;
    control.progress = [this, units, expected_total](std::size_t done, std::size_t total) {
      if (expected_total != 0) {
        EXPECT_EQ(total, expected_total);
      }
      if (done >= units)
        stop_ = true;
    };
  }
  StopAfter(const StopAfter&) = delete;
  StopAfter& operator=(const StopAfter&) = delete;

  lab::JobControl control;

private:
  std::atomic<bool> stop_{false};
};

} // namespace hrcsim::testing
