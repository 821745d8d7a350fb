#include "jobs/farm.hpp"

#include "common/atomic_file.hpp"
#include "common/parallel.hpp"
#include "lab/cluster.hpp"

#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

namespace hrcsim::lab {

namespace {

// Finished tasks as they arrive, from any thread: journalled, kept, counted for progress.
class Keeper {
public:
  Keeper(const FarmOptions& o, FarmRun& run, const JobControl& control)
      : run_(run), control_(control), journal_(o.journal, run.header) {}

  void keep(std::size_t task, std::string text) {
    std::lock_guard<std::mutex> lock(mutex_);
    journal_.append(task, text, run_.texts);
    run_.texts.emplace(task, std::move(text));
    if (control_.progress)
      control_.progress(run_.texts.size(), run_.wanted);
  }

private:
  FarmRun& run_;
  const JobControl& control_;
  std::mutex mutex_;
  JournalWriter journal_;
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

FarmRun run_farm(const FarmOptions& o, const std::function<std::string(std::size_t)>& compute,
                 const JobControl& control) {
  FarmRun run;
  run.header = PartHeader{o.identity, o.shard, o.tasks};
  Cluster& cluster = Cluster::world();
  if (cluster.distributed() && cluster.rank() != 0) {
    cluster.farm({}, compute, {});
    run.worker = true;
    return run;
  }
  const std::vector<std::size_t> wanted = o.shard.points(o.tasks);
  run.wanted = wanted.size();
  run.texts = read_journal(o.journal, o.resume, run.header, control, "run");
  run.resumed = run.texts.size();
  std::vector<std::size_t> to_run;
  for (std::size_t task : wanted)
    if (!run.texts.count(task))
      to_run.push_back(task);
  if (control.progress && run.resumed > 0) // what the journal holds, before the first new task
    control.progress(run.texts.size(), run.wanted);
  Keeper keeper(o, run, control);
  const auto cancelled = [&] { return control.cancel && control.cancel->load(); };
  if (cluster.distributed()) {
    cluster.farm(to_run, compute, [&](std::size_t task, const std::string& text) { keeper.keep(task, text); });
  } else {
    parallel_for(to_run.size(), o.threads, [&](std::size_t i) {
      if (cancelled())
        return false;
      keeper.keep(to_run[i], compute(to_run[i]));
      return !cancelled();
    });
  }
  run.complete = run.texts.size() == run.wanted;
  return run;
}

} // namespace hrcsim::lab
