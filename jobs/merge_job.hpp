// `hrcsim merge`: the part files of a sharded run turned into what the unsharded run writes.
// The one place that knows every job that writes parts (parts.hpp itself knows none).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hrcsim::lab {

struct Merged {
  std::string text;                  ///< what the unsharded run writes
  std::vector<std::string> warnings; ///< the warning lines the unsharded run prints
  /// Instead of `text`, the files of a folder (name, bytes): `posterior --certify`'s.
  std::vector<std::pair<std::string, std::string>> files;
};

/// Reads the part files and returns what the unsharded run writes: a sweep's CSV, the seeds.json
/// report of `replicate --seeds`, a plan's CSV, a sensitivity analysis' CSV or JSON, or the
/// folder of `posterior --certify`.
/// PartError when they do not belong together.
Merged merge_part_files(const std::vector<std::string>& paths);

} // namespace hrcsim::lab
