// One runner for a job made of many independent tasks (a plan's simulated studies; each task's
// result a text): this process's threads or, under mpirun, the MPI ranks; one shard of the tasks
// (`--shard K/N`); a journal of finished tasks that a killed or interrupted run resumes from;
// progress and cancellation through JobControl. The caller gets every finished task's text by
// task index, so what it writes from them is the same bytes for any thread count, rank count,
// shard split or interruption.
#pragma once

#include "lab/job.hpp"
#include "jobs/parts.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct FarmOptions {
  /// Everything a task's text depends on: a journal with another identity or shard is refused.
  nlohmann::json identity;
  std::size_t tasks = 0;
  Shard shard;         ///< the tasks this run computes (1/1: all)
  std::string journal; ///< the journal's path; empty: none (nothing survives an interrupt)
  bool resume = false; ///< keep the journal's tasks; otherwise an existing journal is replaced
  int threads = 1;     ///< per process (an MPI rank computes one unit at a time)
  std::string job = "run"; ///< what a foreign journal's message calls the run ("sweep")
  /// false: a task's text is dropped once FarmWork::in_order has had it, so FarmRun::texts ends
  /// empty (for a job whose texts are large and read once: a table of studies).
  bool keep_texts = true;
};

struct FarmRun {
  PartHeader header;                       ///< identity, shard, task count: a part file's header
  std::map<std::size_t, std::string> texts; ///< every finished task of the shard, by index (with keep_texts)
  std::size_t kept = 0;                    ///< finished tasks of the shard (resumed ones included)
  std::size_t wanted = 0;                  ///< tasks in the shard
  std::size_t resumed = 0;                 ///< of them, read back from the journal
  bool complete = false;                   ///< every task of the shard finished
  bool worker = false;                     ///< an MPI worker rank: it computed for rank 0, holds nothing
};

/// The tasks the journal at `path` holds for a run with `header`: none without a journal; none,
/// with a warning that it will be replaced, without `resume`; PartError "PATH: the journal belongs
/// to a different JOB or shard; ..." when its identity, shard or task count differ (`job` names
/// the job in that message: "sweep", "run"). A line cut by a kill is ignored.
std::map<std::size_t, std::string> read_journal(const std::string& path, bool resume, const PartHeader& header,
                                                const JobControl& control, const std::string& job);

/// A journal written as tasks finish. Opened with the first one, rewritten whole with the header
/// and the tasks already kept (dropping a line a kill cut), so a run that fails validation or
/// finishes nothing leaves an earlier journal alone; then appended to, one flushed line a task.
/// An empty path writes nothing.
class JournalWriter {
public:
  JournalWriter(std::string path, PartHeader header) : path_(std::move(path)), header_(std::move(header)) {}
  void append(std::size_t task, const std::string& text, const std::map<std::size_t, std::string>& kept);
  /// Opens it now (rewritten with the header and `kept`), unless it is open already.
  void open(const std::map<std::size_t, std::string>& kept);

private:
  std::string path_;
  PartHeader header_;
  std::ofstream out_;
};

/// What a job stopped part-way throws: "interrupted: kept the KEPT of WANTED UNITS finished",
/// then " in JOURNAL (OUT is not written); --resume continues" (the parenthesis only when `out` is
/// named), or `without_journal` when there is no journal.
Interrupted interrupted_run(std::size_t kept, std::size_t wanted, const std::string& units, const std::string& journal,
                            const std::string& out, const std::string& without_journal = "");

/// What a farm computes. A task may be made of units (a sweep point's replications), each
/// computed on its own on any thread or rank, so a few long tasks still keep every core busy; the
/// task's text is assembled from its units' texts once all of them are in.
struct FarmWork {
  std::size_t units_per_task = 1;
  /// Optional: task t's own number of units (at least 1), for tasks of uneven size (the last
  /// block of a table of studies); units_per_task is then not read.
  std::function<std::size_t(std::size_t task)> units_in;
  /// Unit `unit` of task `task`. It must depend only on the two indices and what the identity
  /// names: its text is what a rank sends back.
  std::function<std::string(std::size_t task, std::size_t unit)> compute;
  /// The task's text (what the journal and FarmRun::texts hold) from its units' texts, in unit
  /// order; called once per task, under the farm's lock. Empty: the one unit's text.
  std::function<std::string(std::size_t task, std::vector<std::string>&& units)> assemble;
  /// Optional: each task of the shard in task order, as soon as it and every task before it is
  /// kept (the journal's first), under the farm's lock: what streams output in task order.
  std::function<void(std::size_t task, const std::string& text)> in_order;
};

/// Runs every task of the shard not already in the journal, its units on lab::farm_units (the
/// threads, or the ranks under mpirun). Progress counts units (a resumed task counts all of its
/// own); a set JobControl::cancel starts no further unit, and the run stops after the ones under
/// way (complete = false; the journal holds every finished task, a task with units missing is
/// computed again on --resume). Throws PartError for a journal of another run, and whatever
/// compute or assemble throws (under MPI, RemoteError naming the rank).
FarmRun run_farm(const FarmOptions& options, const FarmWork& work, const JobControl& control);

/// A farm of one-unit tasks: compute(task) is the task's text.
FarmRun run_farm(const FarmOptions& options, const std::function<std::string(std::size_t)>& compute,
                 const JobControl& control);

} // namespace hrcsim::lab
