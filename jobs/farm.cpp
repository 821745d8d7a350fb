#include "jobs/farm.hpp"

#include "common/atomic_file.hpp"
#include "lab/cluster.hpp"
#include "lab/unit_farm.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace hrcsim::lab {

namespace {

// Every unit of every task numbered in one sequence (task 0's units first), so a unit's number
// names its task and unit outright and a worker rank needs nothing but the number.
class UnitNumbering {
public:
  UnitNumbering(const FarmWork& work, std::size_t tasks) : first_{0} {
    if (!work.units_in && work.units_per_task == 0)
      throw std::logic_error("run_farm: a task has at least one unit");
    for (std::size_t t = 0; t < tasks; ++t) {
      const std::size_t units = work.units_in ? work.units_in(t) : work.units_per_task;
      if (units == 0)
        throw std::logic_error("run_farm: a task has at least one unit");
      first_.push_back(first_.back() + units);
    }
  }
  std::size_t units_in(std::size_t task) const { return first_[task + 1] - first_[task]; }
  std::size_t first_unit(std::size_t task) const { return first_[task]; }
  std::pair<std::size_t, std::size_t> task_and_unit(std::size_t id) const {
    const auto task = static_cast<std::size_t>(std::upper_bound(first_.begin(), first_.end(), id) - first_.begin()) - 1;
    return {task, id - first_[task]};
  }

private:
  std::vector<std::size_t> first_; // task t's units are first_[t] .. first_[t + 1] - 1
};

// Finished units as they arrive, from any thread (farm_units holds its lock around keep): each
// task's units gathered until all are in, then its text assembled, journalled, kept, and handed
// on in task order; progress counted in units.
class Keeper {
public:
  Keeper(const FarmOptions& o, const FarmWork& work, const UnitNumbering& numbering, FarmRun& run,
         const std::vector<std::size_t>& wanted, const JobControl& control)
      : work_(work), numbering_(numbering), run_(run), wanted_(wanted), control_(control),
        journal_(o.journal, run.header), keep_texts_(o.keep_texts) {
    for (std::size_t task : wanted)
      units_wanted_ += numbering.units_in(task);
  }

  void keep(std::size_t task, std::size_t unit, std::string text) {
    std::vector<std::string>& units = open_[task];
    units.resize(numbering_.units_in(task));
    units[unit] = std::move(text);
    ++units_done_;
    if (++arrived_[task] == units.size()) {
      std::string whole = work_.assemble ? work_.assemble(task, std::move(units)) : std::move(units.front());
      open_.erase(task);
      arrived_.erase(task);
      journal_.append(task, whole, run_.texts);
      run_.texts.emplace(task, std::move(whole));
      ++run_.kept;
      release_in_order();
    }
    report();
  }

  /// What the journal held: counted, and handed on in order as far as it reaches.
  void resumed() {
    for (const auto& [task, text] : run_.texts)
      units_done_ += numbering_.units_in(task);
    run_.kept = run_.texts.size();
    if (!keep_texts_ && !run_.texts.empty())
      journal_.open(run_.texts); // before their texts are dropped: the journal keeps them
    release_in_order();
    if (run_.kept > 0)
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
      if (!keep_texts_)
        run_.texts.erase(it);
    }
  }
  void report() const {
    if (control_.progress)
      control_.progress(units_done_, units_wanted_);
  }

  const FarmWork& work_;
  const UnitNumbering& numbering_;
  FarmRun& run_;
  const std::vector<std::size_t>& wanted_;
  const JobControl& control_;
  JournalWriter journal_;
  std::map<std::size_t, std::vector<std::string>> open_; // tasks with units still to come
  std::map<std::size_t, std::size_t> arrived_;
  std::size_t units_done_ = 0, units_wanted_ = 0, next_ = 0;
  bool keep_texts_;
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

void JournalWriter::open(const std::map<std::size_t, std::string>& kept) {
  if (path_.empty() || out_.is_open())
    return;
  std::ostringstream s;
  write_part_header(s, header_);
  for (const auto& [done, done_text] : kept)
    write_part_point(s, done, done_text);
  write_file_atomically(path_, s.str());
  out_.open(path_, std::ios::binary | std::ios::app);
}

void JournalWriter::append(std::size_t task, const std::string& text, const std::map<std::size_t, std::string>& kept) {
  if (path_.empty())
    return;
  open(kept);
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
  const UnitNumbering numbering(work, o.tasks);
  FarmRun run;
  run.header = PartHeader{o.identity, o.shard, o.tasks};
  const auto compute = [&](std::size_t id) {
    const auto [task, unit] = numbering.task_and_unit(id);
    return work.compute(task, unit);
  };
  if (Cluster::world().distributed() && Cluster::world().rank() != 0) {
    farm_units({}, o.threads, compute, {});
    run.worker = true;
    return run;
  }
  const std::vector<std::size_t> wanted = o.shard.points(o.tasks);
  run.wanted = wanted.size();
  std::vector<std::size_t> units; // of the tasks the journal does not hold
  std::optional<Keeper> keeper;
  try {
    run.texts = read_journal(o.journal, o.resume, run.header, control, o.job);
    run.resumed = run.texts.size();
    for (std::size_t task : wanted)
      if (!run.texts.count(task))
        for (std::size_t u = 0; u < numbering.units_in(task); ++u)
          units.push_back(numbering.first_unit(task) + u);
    keeper.emplace(o, work, numbering, run, wanted, control);
    keeper->resumed(); // may drop the journal's texts (keep_texts = false): `units` is made first
  } catch (...) {
    // Under mpirun the workers already wait for units: a farm of none lets them go, so a
    // foreign journal ends the job with its message rather than leaving it hanging.
    if (Cluster::world().distributed())
      farm_units({}, o.threads, compute, {});
    throw;
  }
  farm_units(
      units, o.threads, compute,
      [&](std::size_t id, std::string text) {
        const auto [task, unit] = numbering.task_and_unit(id);
        keeper->keep(task, unit, std::move(text));
      },
      control.cancel);
  run.complete = run.kept == run.wanted;
  return run;
}

FarmRun run_farm(const FarmOptions& o, const std::function<std::string(std::size_t)>& compute,
                 const JobControl& control) {
  FarmWork work;
  work.compute = [&compute](std::size_t task, std::size_t) { return compute(task); };
  return run_farm(o, work, control);
}

} // namespace hrcsim::lab
