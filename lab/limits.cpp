#include "lab/limits.hpp"

#include "lab/job.hpp"

#include <string>

namespace hrcsim::lab {

void check_count(const CountLimit& limit, long long value) {
  check_option_range(std::string(limit.option), value, limit.lo, limit.hi);
}

} // namespace hrcsim::lab
