// The MPI backend of lab::Cluster (Boost.MPI over Open MPI). Linked only into hrcsim-mpi: its
// static initialiser installs the backend, so the same libraries run distributed under mpirun.
#include "lab/cluster.hpp"

#include "lab/job.hpp"

#include <boost/mpi.hpp>
#include <boost/mpi/collectives/broadcast.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/utility.hpp>

#include <chrono>
#include <thread>
#include <utility>

namespace hrcsim::lab {

namespace {

namespace mpi = boost::mpi;
enum Tag : int { ready = 1, result = 2, failure = 3, task = 4, stop = 5 };

// MPI_Init the first time the world is asked for; MPI_Finalize at exit, after the world (which
// was constructed after this) is gone.
mpi::environment& environment() {
  static mpi::environment env;
  return env;
}

class MpiBackend final : public Cluster::Backend {
public:
  MpiBackend() : rank_(comm_.rank()), size_(comm_.size()) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void farm(const std::vector<std::size_t>& tasks,
            const std::function<std::string(std::size_t)>& compute,
            const std::function<void(std::size_t, const std::string&)>& on_result) override {
    if (rank_ != 0)
      work(compute);
    else
      coordinate(tasks, on_result);
  }

  void broadcast(std::string& text) override { mpi::broadcast(comm_, text, 0); }

private:
  // A worker asks for a task, computes it, sends the result (or its failure) back, until told
  // to stop.
  void work(const std::function<std::string(std::size_t)>& compute) {
    comm_.send(0, ready, 0);
    while (true) {
      const mpi::status s = comm_.probe(0, mpi::any_tag);
      if (s.tag() == stop) {
        comm_.recv(0, stop);
        return;
      }
      std::size_t t = 0;
      comm_.recv(0, task, t);
      try {
        comm_.send(0, result, std::make_pair(t, compute(t)));
      } catch (const std::exception& e) {
        comm_.send(0, failure, std::make_pair(exit_code_of(e), std::string(e.what())));
      }
    }
  }

  void coordinate(const std::vector<std::size_t>& tasks,
                  const std::function<void(std::size_t, const std::string&)>& on_result) {
    std::size_t next = 0;
    int working = size_ - 1;
    std::string error;
    int error_code = 0;
    while (working > 0) {
      // Polled with a short sleep: MPI's blocking probe spins, which on a small machine would
      // take a core from the workers for a coordinator that is idle almost all the time.
      boost::optional<mpi::status> pending;
      while (!(pending = comm_.iprobe(mpi::any_source, mpi::any_tag)))
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      const mpi::status s = *pending;
      const int from = s.source();
      if (s.tag() == result) {
        std::pair<std::size_t, std::string> r;
        comm_.recv(from, result, r);
        if (error.empty())
          on_result(r.first, r.second);
      } else if (s.tag() == failure) {
        std::pair<int, std::string> f;
        comm_.recv(from, failure, f);
        if (error.empty()) {
          error_code = f.first;
          error = "rank " + std::to_string(from) + ": " + f.second;
        }
      } else {
        int ignored = 0;
        comm_.recv(from, ready, ignored);
      }
      if (error.empty() && next < tasks.size()) {
        comm_.send(from, task, tasks[next++]);
      } else {
        comm_.send(from, stop);
        --working;
      }
    }
    if (!error.empty())
      throw RemoteError(error_code, error);
  }

  mpi::environment& environment_ = environment(); // first: MPI is up before the communicator
  mpi::communicator comm_;
  int rank_;
  int size_;
};

std::unique_ptr<Cluster::Backend> make_mpi_backend() { return std::make_unique<MpiBackend>(); }

[[maybe_unused]] const bool installed = Cluster::install_backend(&make_mpi_backend);

} // namespace

} // namespace hrcsim::lab
