// Partial results: what one shard (`--shard K/N`) of a long job (sweep, `replicate --seeds`,
// plan) and a resumable job's journal hold, and what `hrcsim merge` puts back together. JSON Lines:
//   {"format": "hrcsim-part/1", "identity": {...}, "shard": K, "shards": N, "points_total": P}
//   {"point": i, "rows": "<grid point i's CSV rows, or replication i's claim checks>"}
//   {"end": true, "points": n}                                     (a complete part only)
// The identity holds everything the output bytes depend on (for a sweep: a hash of the resolved
// scenario, the seed, the grid, reps, alpha and the CSV header; for seeds: the report without
// its summaries), so parts of different runs are never merged.
#pragma once

#include "lab/job.hpp" // PartError

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// "K/N" with 1 <= K <= N.
struct Shard {
  int index = 1; ///< 1-based
  int count = 1;
  /// Grid points of this shard: i with i mod N = K - 1 (round robin, so neighbouring points, which
  /// cost about the same, spread over the shards).
  std::vector<std::size_t> points(std::size_t total) const;
  bool operator==(const Shard&) const = default;
};
/// Parses "K/N"; PartError "--shard: expected K/N with 1 <= K <= N, got ..." otherwise.
Shard parse_shard(const std::string& text);
/// A command's --shard option: 1/1 when `text` is empty, else parse_shard(text); then PartError
/// when it comes without `out`, the part file.
Shard shard_option(const std::string& text, const std::string& out);

struct PartHeader {
  nlohmann::json identity; ///< what the output depends on: parts of one run share it
  Shard shard;
  std::size_t points_total = 0;
};

struct Part {
  std::string source;
  PartHeader header;
  std::map<std::size_t, std::string> rows; ///< by grid point
  bool complete = false;                   ///< has its end line
};

void write_part_header(std::ostream& out, const PartHeader& header);
void write_part_point(std::ostream& out, std::size_t point, const std::string& rows);
void write_part_end(std::ostream& out, std::size_t points);

/// Writes a complete part (header, every point, end line) to `path` atomically.
void write_part_file(const std::string& path, const PartHeader& header,
                     const std::map<std::size_t, std::string>& points);

/// Reads a part. A journal cut off by a kill may end in a partial line: with `allow_truncated`
/// that line is ignored, otherwise it is an error. PartError naming the file and line.
Part read_part(const std::string& path, bool allow_truncated = false);

/// Every point's text in point order, once PartError has not been thrown: the parts share one
/// identity and shard count, each shard appears exactly once and complete, every point once.
std::vector<std::string> join_parts(const std::vector<Part>& parts);

/// The CSV an unsharded sweep writes: the header in the identity, then the points' rows.
std::string merge_sweep_parts(const std::vector<Part>& parts);

} // namespace hrcsim::lab
