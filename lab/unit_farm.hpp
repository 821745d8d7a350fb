// The one place that decides where independent units of work run: this process's threads or,
// under mpirun, the worker ranks (rank 0 hands units out one at a time as each rank asks). Every
// job made of many independent simulations runs its units through here: jobs/farm.hpp adds
// shards, a journal and --resume for the jobs that have them; the ABC sampler farms each batch of
// proposals. A unit's result is text (what a rank sends back), so a caller that combines results
// in unit order gets the same bytes on any thread or rank count.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct UnitFarmRun {
  bool complete = false; ///< every unit was kept (false: stopped by `cancel`, or a worker rank)
  bool worker = false;   ///< an MPI worker rank: it computed units for rank 0 and kept none
};

/// Computes compute(unit) for each of `units` and hands each result to keep(unit, text), under
/// one lock, in the order they finish. Without MPI, on `threads` threads; a set `cancel` starts no
/// further unit (those under way are kept). Under mpirun every rank must call it: rank 0 hands
/// `units` out and keeps, the workers compute and return `worker` (their `units` are ignored);
/// `cancel` is not read, and a unit that throws on a rank throws RemoteError on rank 0.
UnitFarmRun farm_units(const std::vector<std::size_t>& units, int threads,
                       const std::function<std::string(std::size_t)>& compute,
                       const std::function<void(std::size_t, std::string)>& keep,
                       const std::atomic<bool>* cancel = nullptr);

/// Every unit 0..count-1's text, by unit, on every rank (under mpirun rank 0 broadcasts them, so
/// each rank goes on in lockstep with the same bits). Without MPI, a set `cancel` leaves the units
/// not started empty and `complete` false.
struct UnitBatch {
  std::vector<std::string> texts;
  bool complete = false;
};
UnitBatch farm_batch(std::size_t count, int threads, const std::function<std::string(std::size_t)>& compute,
                     const std::atomic<bool>* cancel = nullptr);

/// make()'s text on every rank: under mpirun rank 0 makes it and broadcasts it, so the workers go
/// on from what rank 0 found (a fit, before farming its profiles); a failure on rank 0 is thrown
/// there and, as RemoteError with its exit code, on every worker. Without MPI, make().
std::string made_on_rank_0(const std::function<std::string()>& make);

} // namespace hrcsim::lab
