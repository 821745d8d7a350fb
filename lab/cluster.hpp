// The MPI world hrcsim runs in: one process, unless the program is `hrcsim-mpi` (the same
// libraries with lab/cluster_mpi.cpp linked in) started by mpirun with several ranks. Rank 0
// farms tasks out to the other ranks one at a time as each asks for more (dynamic load
// balancing: a slow point never holds up the rest) and is the only rank that writes files, so
// the output is the single-process output byte for byte.
// The MPI backend is chosen at link time, not compile time, so the MPI program reuses every
// object of the plain build and building it compiles two files.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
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
  /// Whether this program can run distributed at all (an MPI backend is linked in).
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

  /// What a distributed world does; Cluster without one runs every task in this process.
  class Backend {
  public:
    virtual ~Backend() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    virtual void farm(const std::vector<std::size_t>& tasks,
                      const std::function<std::string(std::size_t)>& compute,
                      const std::function<void(std::size_t, const std::string&)>& on_result) = 0;
    virtual void broadcast(std::string& text) = 0;
  };
  using BackendFactory = std::unique_ptr<Backend> (*)();
  /// Called by a backend's translation unit during static initialisation; the factory runs the
  /// first time world() is asked for (so MPI starts only in a program that uses the world).
  /// Returns true, for use as a static initialiser.
  static bool install_backend(BackendFactory factory);

private:
  Cluster();
  std::unique_ptr<Backend> backend_;
  int rank_ = 0;
  int size_ = 1;
};

} // namespace hrcsim::lab
