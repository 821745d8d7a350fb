#include "lab/cluster.hpp"

#include <cstdio>
#include <cstdlib>

namespace hrcsim::lab {

namespace {
Cluster::BackendFactory& backend_factory() {
  static Cluster::BackendFactory factory = nullptr;
  return factory;
}
} // namespace

bool Cluster::install_backend(BackendFactory factory) {
  backend_factory() = factory;
  return true;
}

Cluster::Cluster() {
  if (backend_factory() != nullptr) {
    backend_ = backend_factory()();
    rank_ = backend_->rank();
    size_ = backend_->size();
  }
}

bool Cluster::built_with_mpi() { return backend_factory() != nullptr; }

void Cluster::farm(const std::vector<std::size_t>& tasks,
                   const std::function<std::string(std::size_t)>& compute,
                   const std::function<void(std::size_t, const std::string&)>& on_result) {
  if (backend_) {
    backend_->farm(tasks, compute, on_result);
    return;
  }
  for (std::size_t t : tasks)
    on_result(t, compute(t));
}

void Cluster::broadcast(std::string& text) {
  if (backend_)
    backend_->broadcast(text);
}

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
