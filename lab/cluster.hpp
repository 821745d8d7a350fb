// The MPI world hrcsim runs in: one process unless built with HRCSIM_MPI and started by mpirun
// with several ranks. Rank 0 farms tasks out to the other ranks one at a time as each asks for
// more (dynamic load balancing: a slow point never holds up the rest) and is the only rank that
// writes files, so the output is the single-process output byte for byte.
#pragma once

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// A task that failed on another rank: its message and the exit code its error maps to.
class RemoteError : public std::runtime_error {
public:
  RemoteError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

private:
  int code_;
};

/// Doubles as text that reads back bit for bit (hexadecimal floating point, space separated):
/// what a worker sends rank 0 and what rank 0 broadcasts, so every rank computes on the same bits.
std::string exact_numbers_text(const std::vector<double>& values);
/// The first `count` doubles of exact_numbers_text's text.
std::vector<double> parse_exact_numbers(const std::string& text, std::size_t count);

class Cluster {
public:
  /// The process's world (size 1 without MPI).
  static Cluster& world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  /// Whether this build can run distributed at all (HRCSIM_MPI).
  static bool built_with_mpi();

  /// Rank 0 hands each of `tasks` to a worker rank and calls `on_result(task, text)` as results
  /// arrive (any order); workers call `compute(task)` for every task they are sent and return
  /// when told to stop. If a task throws, rank 0 stops handing out work, lets every worker
  /// finish, and throws RemoteError("rank R: ...") with the task's exit code. Collective: every
  /// rank must call it.
  void farm(const std::vector<std::size_t>& tasks,
            const std::function<std::string(std::size_t)>& compute,
            const std::function<void(std::size_t, const std::string&)>& on_result);

  /// Rank 0's `text` on every rank (collective: every rank must call it). Without MPI, nothing.
  void broadcast(std::string& text);

private:
  Cluster();
  int rank_ = 0;
  int size_ = 1;
};

} // namespace hrcsim::lab
