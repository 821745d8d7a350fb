#include "lab/unit_farm.hpp"

#include "common/parallel.hpp"
#include "lab/cluster.hpp"
#include "lab/job.hpp"

#include <exception>
#include <mutex>
#include <numeric>

namespace hrcsim::lab {

UnitFarmRun farm_units(const std::vector<std::size_t>& units, int threads,
                       const std::function<std::string(std::size_t)>& compute,
                       const std::function<void(std::size_t, std::string)>& keep, const std::atomic<bool>* cancel) {
  UnitFarmRun run;
  Cluster& cluster = Cluster::world();
  if (cluster.distributed()) {
    if (cluster.rank() != 0) {
      cluster.farm({}, compute, {});
      run.worker = true;
      return run;
    }
    cluster.farm(units, compute, [&](std::size_t unit, const std::string& text) { keep(unit, text); });
    run.complete = true;
    return run;
  }
  const auto cancelled = [cancel] { return cancel && cancel->load(); };
  std::mutex mutex;
  std::size_t kept = 0;
  parallel_for(units.size(), threads, [&](std::size_t i) {
    if (cancelled())
      return false;
    std::string text = compute(units[i]);
    std::lock_guard<std::mutex> lock(mutex);
    keep(units[i], std::move(text));
    ++kept;
    return !cancelled();
  });
  run.complete = kept == units.size();
  return run;
}

namespace {

// A batch as one text for the broadcast: each unit's length, a colon, its text (texts may hold
// any byte).
std::string joined(const std::vector<std::string>& texts) {
  std::string all;
  for (const auto& t : texts)
    all += std::to_string(t.size()) + ':' + t;
  return all;
}

std::vector<std::string> split(const std::string& all, std::size_t count) {
  std::vector<std::string> texts;
  std::size_t at = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t colon = all.find(':', at);
    const std::size_t size = std::stoul(all.substr(at, colon - at));
    texts.push_back(all.substr(colon + 1, size));
    at = colon + 1 + size;
  }
  return texts;
}

// A failure as the broadcast carries it, "!CODE MESSAGE", and thrown again on the ranks that
// receive it (as RemoteError with that exit code).
std::string failure_text(int code, const std::string& what) { return "!" + std::to_string(code) + " " + what; }

void throw_if_failure(const std::string& text) {
  if (text.empty() || text[0] != '!')
    return;
  const auto space = text.find(' ');
  throw RemoteError(std::stoi(text.substr(1, space - 1)), text.substr(space + 1));
}

} // namespace

UnitBatch farm_batch(std::size_t count, int threads, const std::function<std::string(std::size_t)>& compute,
                     const std::atomic<bool>* cancel) {
  UnitBatch batch;
  batch.texts.resize(count);
  std::vector<std::size_t> units(count);
  std::iota(units.begin(), units.end(), std::size_t{0});
  const auto keep = [&](std::size_t unit, std::string text) { batch.texts[unit] = std::move(text); };
  Cluster& cluster = Cluster::world();
  if (!cluster.distributed()) {
    batch.complete = farm_units(units, threads, compute, keep, cancel).complete;
    return batch;
  }
  std::string all;
  try {
    if (!farm_units(units, threads, compute, keep).worker)
      all = joined(batch.texts);
  } catch (const RemoteError& e) {
    all = failure_text(e.code(), e.what());
  }
  cluster.broadcast(all);
  throw_if_failure(all);
  batch.texts = split(all, count);
  batch.complete = true;
  return batch;
}

std::string made_on_rank_0(const std::function<std::string()>& make) {
  Cluster& cluster = Cluster::world();
  if (!cluster.distributed())
    return make();
  std::string text;
  std::exception_ptr failure;
  if (cluster.rank() == 0) {
    try {
      text = "=" + make();
    } catch (const std::exception& e) {
      failure = std::current_exception();
      text = failure_text(exit_code_of(e), std::string("rank 0: ") + e.what());
    }
  }
  cluster.broadcast(text);
  if (failure)
    std::rethrow_exception(failure);
  throw_if_failure(text);
  return text.substr(1);
}

} // namespace hrcsim::lab
