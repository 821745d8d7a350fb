#include "lab/farm.hpp"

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

std::map<std::size_t, std::string> resumed_tasks(const FarmOptions& o, const PartHeader& header,
                                                 const JobControl& control) {
  if (o.journal.empty() || !std::filesystem::exists(o.journal))
    return {};
  if (!o.resume) {
    if (control.warning)
      control.warning(o.journal + ": discarding the journal of an earlier run (" + o.option_word +
                      " would continue it)");
    return {};
  }
  Part earlier = read_part(o.journal, /*allow_truncated=*/true);
  if (earlier.header.identity != header.identity || earlier.header.shard != header.shard ||
      earlier.header.points_total != header.points_total)
    throw PartError(o.journal + ": the journal belongs to a different run or shard; delete it or run without " +
                    o.option_word);
  return std::move(earlier.rows);
}

// Finished tasks as they arrive: appended to the journal (opened with the first one, so a run
// that fails validation or finishes nothing leaves the old journal alone), counted for progress.
class Keeper {
public:
  Keeper(const FarmOptions& o, FarmRun& run, const JobControl& control)
      : o_(o), run_(run), control_(control) {}

  void keep(std::size_t task, std::string text) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!o_.journal.empty()) {
      if (!journal_.is_open()) {
        std::ostringstream s;
        write_part_header(s, run_.header);
        for (const auto& [done, done_text] : run_.texts)
          write_part_point(s, done, done_text);
        write_file_atomically(o_.journal, s.str());
        journal_.open(o_.journal, std::ios::binary | std::ios::app);
      }
      write_part_point(journal_, task, text);
      journal_.flush();
    }
    run_.texts.emplace(task, std::move(text));
    if (control_.progress)
      control_.progress(run_.texts.size(), run_.wanted);
  }

private:
  const FarmOptions& o_;
  FarmRun& run_;
  const JobControl& control_;
  std::mutex mutex_;
  std::ofstream journal_;
};

} // namespace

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
  run.texts = resumed_tasks(o, run.header, control);
  run.resumed = run.texts.size();
  std::vector<std::size_t> left;
  for (std::size_t task : wanted)
    if (!run.texts.count(task))
      left.push_back(task);
  if (control.progress && run.resumed > 0) // what the journal holds, before the first new task
    control.progress(run.texts.size(), run.wanted);
  Keeper keeper(o, run, control);
  const auto cancelled = [&] { return control.cancel && control.cancel->load(); };
  if (cluster.distributed()) {
    cluster.farm(left, compute, [&](std::size_t task, const std::string& text) { keeper.keep(task, text); });
  } else {
    parallel_for(left.size(), o.threads, [&](std::size_t i) {
      if (cancelled())
        return false;
      keeper.keep(left[i], compute(left[i]));
      return !cancelled();
    });
  }
  run.complete = run.texts.size() == run.wanted;
  return run;
}

} // namespace hrcsim::lab
