#include "app/progress.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace hrcsim::app {

void print_progress(std::size_t done, std::size_t total, std::chrono::steady_clock::time_point start) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = static_cast<double>(done) / std::max(seconds, 1e-9);
  const int width = 30, filled = static_cast<int>(width * done / std::max<std::size_t>(total, 1));
  std::fprintf(stderr, "\r[%s%s] %zu/%zu runs, %.1f/s, ETA %.0f s   ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total,
               rate, static_cast<double>(total - done) / std::max(rate, 1e-9));
  if (done == total)
    std::fprintf(stderr, "\n");
}

} // namespace hrcsim::app
