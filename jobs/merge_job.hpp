// `hrcsim merge`: the part files of a sharded run turned into what the unsharded run writes.
// The one place that knows every job that writes parts (parts.hpp itself knows none).
#pragma once

#include <string>
#include <vector>

namespace hrcsim::lab {

struct Merged {
  std::string text;                  ///< what the unsharded run writes
  std::vector<std::string> warnings; ///< the warning lines the unsharded run prints
};

/// Reads the part files and returns what the unsharded run writes: a sweep's CSV, the seeds.json
/// report of `replicate --seeds`, a plan's CSV, or a sensitivity analysis' CSV or JSON.
/// PartError when they do not belong together.
Merged merge_part_files(const std::vector<std::string>& paths);

} // namespace hrcsim::lab
