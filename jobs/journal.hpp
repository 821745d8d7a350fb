// The journal of a resumable job: what it has finished, one JSON line per finished stage, so a
// run killed or stopped with Ctrl-C continues with --resume where it stopped, with the bytes of
// an uninterrupted run. The first line is a fingerprint of everything the results depend on; a
// journal with another fingerprint is refused, never mixed in.
//   {"fingerprint": {...}}
//   {"stage": "<name>", "result": {...}, "hrcsim": "<the build that made it>"}
// A last line cut off by a kill is dropped (and anything after it). The journal of an --out
// folder DIR is DIR.journal beside it, so an interrupted run leaves no folder that looks done.
#pragma once

#include "lab/job.hpp"
#include "jobs/parts.hpp" // PartError

#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <string>

namespace hrcsim::lab {

/// DIR.journal beside the folder `out_dir` (a trailing slash is no part of the name); empty for
/// an empty `out_dir`.
std::string journal_path_of(const std::string& out_dir);

/// The text of an earlier run's journal at `path` when `resume` is set and it exists; else ""
/// (after a warning through `control` when one exists that is discarded: a run without --resume
/// starts again).
std::string earlier_journal_text(const std::string& path, bool resume, const JobControl& control);

class Journal {
public:
  /// `earlier`: the text of the journal to continue (earlier_journal_text's, which a distributed
  /// run broadcasts from rank 0). PartError if its fingerprint is not `fingerprint`; `what`
  /// names the job in that message ("validation", "posterior"). `path` empty: nothing is
  /// written (a worker rank, a caller without --out).
  Journal(std::string path, nlohmann::json fingerprint, const std::string& earlier, const std::string& what);

  /// The finished stage's line ({stage, result, hrcsim}), or nullptr.
  const nlohmann::json* finished(const std::string& stage) const;
  /// Whether it holds any finished stage (continued or recorded): what --resume would keep.
  bool holds_stages() const { return !done_.empty(); }

  /// Appends a finished stage (the first record rewrites the file atomically with the
  /// fingerprint and every stage the earlier journal held; each record is flushed at once).
  void record(const std::string& stage, const nlohmann::json& result);

  /// Notes that `stage` was taken from the journal; resumed() lists those an other build made
  /// (a run resumed on the same build gives the bytes of an uninterrupted one, so those are not
  /// listed): [{stage, hrcsim}].
  void mark_resumed(const std::string& stage);
  nlohmann::json resumed() const { return resumed_; }

  /// Deletes the journal: the job's outputs are written.
  void remove();

private:
  std::string path_;
  nlohmann::json fingerprint_;
  std::map<std::string, nlohmann::json> done_;
  std::ofstream out_;
  nlohmann::json resumed_ = nlohmann::json::array();
};

} // namespace hrcsim::lab
