#include "common/version.hpp"

namespace hrcsim {

const char* hrcsim_version() { return HRCSIM_VERSION; }

} // namespace hrcsim
