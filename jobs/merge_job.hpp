// `hrcsim merge`: the part files of a sharded run turned into what the unsharded run writes.
// The one place that knows every job that writes parts (parts.hpp itself knows none).
#pragma once

#include <string>
#include <vector>

namespace hrcsim::lab {

/// Reads the part files and returns what the unsharded run writes: a sweep's CSV, the seeds.json
/// report of `replicate --seeds`, or a plan's CSV. PartError when they do not belong together.
std::string merge_part_files(const std::vector<std::string>& paths);

} // namespace hrcsim::lab
