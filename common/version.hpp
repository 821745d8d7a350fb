// Which hrcsim made an output: the version (CMake's project version) and the source commit it
// was built from, recorded in every JSON output so a result can be traced to its code.
#pragma once

namespace hrcsim {

/// "0.1.0": the project version.
const char* hrcsim_version();

/// The git commit of the sources ("1a2b3c4d5e6f", "+modified" appended for uncommitted edits of
/// tracked files, "unknown" outside a git checkout), taken at build time.
const char* source_commit();

} // namespace hrcsim
