// Error type of the statistics library: one-line messages naming the file, line and column.
#pragma once

#include <stdexcept>

namespace hrcsim::stats {

/// Data that cannot be analysed as asked (bad CSV, missing column, too few observations...).
class DataError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace hrcsim::stats
