#include "lab/cluster.hpp"

#include "lab/job.hpp"

#ifdef HRCSIM_MPI
#include <boost/mpi.hpp>
#include <boost/mpi/collectives/broadcast.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/utility.hpp>
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <utility>

namespace hrcsim::lab {

#ifdef HRCSIM_MPI
namespace {
namespace mpi = boost::mpi;
enum Tag : int { ready = 1, result = 2, failure = 3, task = 4, stop = 5 };
// MPI_Init and MPI_Finalize around the whole process, the first time the world is asked for.
mpi::environment& environment() {
  static mpi::environment env;
  return env;
}
} // namespace

Cluster::Cluster() {
  environment();
  mpi::communicator comm;
  rank_ = comm.rank();
  size_ = comm.size();
}

bool Cluster::built_with_mpi() { return true; }

void Cluster::farm(const std::vector<std::size_t>& tasks,
                   const std::function<std::string(std::size_t)>& compute,
                   const std::function<void(std::size_t, const std::string&)>& on_result) {
  mpi::communicator comm;
  if (rank_ != 0) {
    comm.send(0, ready, 0);
    while (true) {
      const mpi::status s = comm.probe(0, mpi::any_tag);
      if (s.tag() == stop) {
        comm.recv(0, stop);
        return;
      }
      std::size_t t = 0;
      comm.recv(0, task, t);
      try {
        comm.send(0, result, std::make_pair(t, compute(t)));
      } catch (const std::exception& e) {
        comm.send(0, failure, std::make_pair(exit_code_of(e), std::string(e.what())));
      }
    }
  }
  std::size_t next = 0;
  int working = size_ - 1;
  std::string error;
  int error_code = 0;
  while (working > 0) {
    // Polled with a short sleep: MPI's blocking probe spins, which on a small machine would take
    // a core from the workers for a coordinator that is idle almost all the time.
    boost::optional<mpi::status> pending;
    while (!(pending = comm.iprobe(mpi::any_source, mpi::any_tag)))
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    const mpi::status s = *pending;
    const int from = s.source();
    if (s.tag() == result) {
      std::pair<std::size_t, std::string> r;
      comm.recv(from, result, r);
      if (error.empty())
        on_result(r.first, r.second);
    } else if (s.tag() == failure) {
      std::pair<int, std::string> f;
      comm.recv(from, failure, f);
      if (error.empty()) {
        error_code = f.first;
        error = "rank " + std::to_string(from) + ": " + f.second;
      }
    } else {
      int ignored = 0;
      comm.recv(from, ready, ignored);
    }
    if (error.empty() && next < tasks.size()) {
      comm.send(from, task, tasks[next++]);
    } else {
      comm.send(from, stop);
      --working;
    }
  }
  if (!error.empty())
    throw RemoteError(error_code, error);
}

void Cluster::broadcast(std::string& text) {
  mpi::communicator comm;
  mpi::broadcast(comm, text, 0);
}
#else
Cluster::Cluster() = default;
bool Cluster::built_with_mpi() { return false; }
void Cluster::farm(const std::vector<std::size_t>& tasks,
                   const std::function<std::string(std::size_t)>& compute,
                   const std::function<void(std::size_t, const std::string&)>& on_result) {
  for (std::size_t t : tasks)
    on_result(t, compute(t));
}
void Cluster::broadcast(std::string&) {}
#endif

std::string exact_numbers_text(const std::vector<double>& values) {
  std::string text;
  char number[40];
  for (double v : values) {
    std::snprintf(number, sizeof number, "%a ", v);
    text += number;
  }
  return text;
}

std::vector<double> parse_exact_numbers(const std::string& text, std::size_t count) {
  std::vector<double> values;
  const char* at = text.c_str();
  char* end = nullptr;
  for (std::size_t i = 0; i < count; ++i) {
    values.push_back(std::strtod(at, &end));
    at = end;
  }
  return values;
}

Cluster& Cluster::world() {
  static Cluster cluster;
  return cluster;
}

} // namespace hrcsim::lab
