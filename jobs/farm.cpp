#include "jobs/farm.hpp"

#include "common/atomic_file.hpp"
#include "lab/cluster.hpp"
#include "lab/unit_farm.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace hrcsim::lab {

namespace {

// Finished units as they arrive, from any thread (farm_units holds its lock around keep): each
// task's units gathered until all are in, then its text assembled, journalled, kept, and handed
// on in task order; progress counted in units.
class Keeper {
public:
  Keeper(const FarmOptions& o, const FarmWork& work, FarmRun& run, const std::vector<std::size_t>& wanted,
         const JobControl& control)
      : work_(work), run_(run), wanted_(wanted), control_(control), journal_(o.journal, run.header) {}

  void keep(std::size_t task, std::size_t unit, std::string text) {
    std::vector<std::string>& units = open_[task];
    units.resize(work_.units_per_task);
    units[unit] = std::move(text);
    ++units_done_;
    if (++arrived_[task] == work_.units_per_task) {
      std::string whole = work_.assemble ? work_.assemble(task, std::move(units)) : std::move(units.front());
      open_.erase(task);
      arrived_.erase(task);
      journal_.append(task, whole, run_.texts);
      run_.texts.emplace(task, std::move(whole));
      release_in_order();
    }
    report();
  }

  /// What the journal held: counted, and handed on in order as far as it reaches.
  void resumed() {
    units_done_ = run_.texts.size() * work_.units_per_task;
    release_in_order();
    if (!run_.texts.empty())
      report();
  }

private:
  void release_in_order() {
    for (; next_ < wanted_.size(); ++next_) {
      const auto it = run_.texts.find(wanted_[next_]);
      if (it == run_.texts.end())
        return;
      if (work_.in_order)
        work_.in_order(it->first, it->second);
    }
  }
  void report() const {
    if (control_.progress)
      control_.progress(units_done_, wanted_.size() * work_.units_per_task);
  }

  const FarmWork& work_;
  FarmRun& run_;
  const std::vector<std::size_t>& wanted_;
  const JobControl& control_;
  JournalWriter journal_;
  std::map<std::size_t, std::vector<std::string>> open_; // tasks with units still to come
  std::map<std::size_t, std::size_t> arrived_;
  std::size_t units_done_ = 0, next_ = 0;
};

} // namespace

std::map<std::size_t, std::string> read_journal(const std::string& path, bool resume, const PartHeader& header,
                                                const JobControl& control, const std::string& job) {
  if (path.empty() || !std::filesystem::exists(path))
    return {};
  if (!resume) {
    if (control.warning)
      control.warning(path + ": discarding the journal of an earlier run (--resume would continue it)");
    return {};
  }
  Part earlier = read_part(path, /*allow_truncated=*/true);
  if (earlier.header.identity != header.identity || earlier.header.shard != header.shard ||
      earlier.header.points_total != header.points_total)
    throw PartError(path + ": the journal belongs to a different " + job + " or shard; delete it or run without --resume");
  return std::move(earlier.rows);
}

void JournalWriter::append(std::size_t task, const std::string& text, const std::map<std::size_t, std::string>& kept) {
  if (path_.empty())
    return;
  if (!out_.is_open()) {
    std::ostringstream s;
    write_part_header(s, header_);
    for (const auto& [done, done_text] : kept)
      write_part_point(s, done, done_text);
    write_file_atomically(path_, s.str());
    out_.open(path_, std::ios::binary | std::ios::app);
  }
  write_part_point(out_, task, text);
  out_.flush();
}

Interrupted interrupted_run(std::size_t kept, std::size_t wanted, const std::string& units, const std::string& journal,
                            const std::string& out, const std::string& without_journal) {
  std::string message = "interrupted: kept the " + std::to_string(kept) + " of " + std::to_string(wanted) + " " +
                        units + " finished";
  if (journal.empty())
    return Interrupted(message + without_journal);
  return Interrupted(message + " in " + journal + (out.empty() ? "" : " (" + out + " is not written)") +
                     "; --resume continues");
}

FarmRun run_farm(const FarmOptions& o, const FarmWork& work, const JobControl& control) {
  if (work.units_per_task == 0)
    throw std::logic_error("run_farm: a task has at least one unit");
  FarmRun run;
  run.header = PartHeader{o.identity, o.shard, o.tasks};
  const std::size_t per_task = work.units_per_task;
  // A unit's id names its task and unit outright (task x units + unit), so a worker rank needs
  // nothing but the id.
  const auto compute = [&](std::size_t id) { return work.compute(id / per_task, id % per_task); };
  if (Cluster::world().distributed() && Cluster::world().rank() != 0) {
    farm_units({}, o.threads, compute, {});
    run.worker = true;
    return run;
  }
  const std::vector<std::size_t> wanted = o.shard.points(o.tasks);
  run.wanted = wanted.size();
  run.texts = read_journal(o.journal, o.resume, run.header, control, o.job);
  run.resumed = run.texts.size();
  std::vector<std::size_t> to_run;
  for (std::size_t task : wanted)
    if (!run.texts.count(task))
      to_run.push_back(task);
  Keeper keeper(o, work, run, wanted, control);
  keeper.resumed();
  std::vector<std::size_t> units;
  units.reserve(to_run.size() * per_task);
  for (std::size_t task : to_run)
    for (std::size_t u = 0; u < per_task; ++u)
      units.push_back(task * per_task + u);
  farm_units(
      units, o.threads, compute,
      [&](std::size_t id, std::string text) { keeper.keep(id / per_task, id % per_task, std::move(text)); },
      control.cancel);
  run.complete = run.texts.size() == run.wanted;
  return run;
}

FarmRun run_farm(const FarmOptions& o, const std::function<std::string(std::size_t)>& compute,
                 const JobControl& control) {
  FarmWork work;
  work.compute = [&compute](std::size_t task, std::size_t) { return compute(task); };
  return run_farm(o, work, control);
}

} // namespace hrcsim::lab
