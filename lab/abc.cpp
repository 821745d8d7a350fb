#include "lab/abc.hpp"

#include "common/format.hpp"
#include "common/parallel.hpp"
#include "sim/random.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hrcsim::lab {

namespace {

// Streams of the sampler itself (proposals), apart from every study stream: studies use rounds
// 0..R of their counter, so a round this large is never a study's.
constexpr std::uint64_t sampler_round = std::uint64_t{1} << 62;
// Proposal a of generation t simulates replication t * 2^32 + a: unique, so each proposal's
// study has fresh random streams.
constexpr std::uint64_t generation_stride = std::uint64_t{1} << 32;
// A proposal outside the prior's box is redrawn, from the same stream, up to this many times;
// the kernel then almost surely lies mostly outside the box, and the last draw is clamped.
constexpr int max_redraws = 1000;

double uniform(sim::Rng& rng) { return boost::random::uniform_01<double>()(rng); }

std::vector<double> draw_prior(const std::vector<AbcParameter>& ps, sim::Rng& rng) {
  std::vector<double> theta;
  for (const auto& p : ps) {
    if (p.integer) {
      const double lo = std::ceil(p.lower), hi = std::floor(p.upper);
      theta.push_back(std::min(hi, lo + std::floor(uniform(rng) * (hi - lo + 1))));
    } else {
      theta.push_back(p.lower + uniform(rng) * (p.upper - p.lower));
    }
  }
  return theta;
}

bool inside(const std::vector<AbcParameter>& ps, const std::vector<double>& theta) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (theta[i] < ps[i].lower || theta[i] > ps[i].upper)
      return false;
  return true;
}

struct Population {
  std::vector<std::vector<double>> particles;
  std::vector<double> weights, distances;
};

// The perturbation kernel around particle i: a normal with the optimal local covariance matrix
// (OLCM) of Filippi, Barnes, Cornebise & Stumpf (2013), Sigma_i = sum over the previous particles
// k whose distance is within the new tolerance of w_k (theta_k - theta_i)(theta_k - theta_i)^T
// (weights renormalised over those k). It shrinks with the region the next generation accepts,
// so the acceptance rate stays far higher in several dimensions than with one global
// covariance. A tiny ridge keeps it positive definite; an integer parameter gets a quarter step
// more, so its lattice neighbours stay reachable.
struct Kernel {
  std::vector<Eigen::MatrixXd> factor;  ///< Cholesky factor L_i of Sigma_i
  std::vector<Eigen::MatrixXd> inverse; ///< L_i^-1
  std::vector<double> log_norm;         ///< -log det L_i (the density's constant, up to (2 pi)^-d/2)
};

// Factor and inverse of one covariance, shared by every component.
Kernel global_kernel(const Population& pop, const std::vector<AbcParameter>& ps, double scale) {
  const auto d = static_cast<Eigen::Index>(ps.size());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (std::size_t i = 0; i < pop.particles.size(); ++i)
    for (Eigen::Index k = 0; k < d; ++k)
      mean(k) += pop.weights[i] * pop.particles[i][static_cast<std::size_t>(k)];
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
  Eigen::VectorXd x(d);
  for (std::size_t i = 0; i < pop.particles.size(); ++i) {
    for (Eigen::Index k = 0; k < d; ++k)
      x(k) = pop.particles[i][static_cast<std::size_t>(k)] - mean(k);
    cov.noalias() += pop.weights[i] * x * x.transpose();
  }
  cov *= scale;
  for (Eigen::Index c = 0; c < d; ++c) {
    const auto& p = ps[static_cast<std::size_t>(c)];
    cov(c, c) += 1e-10 * (p.upper - p.lower) * (p.upper - p.lower) + (p.integer ? 0.25 : 0.0);
  }
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(cov).matrixL();
  const Eigen::MatrixXd inverse = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
  const double log_norm = -L.diagonal().array().log().sum();
  const std::size_t n = pop.particles.size();
  return {std::vector<Eigen::MatrixXd>(n, L), std::vector<Eigen::MatrixXd>(n, inverse),
          std::vector<double>(n, log_norm)};
}

Kernel olcm_kernel(const Population& pop, const std::vector<AbcParameter>& ps, double tolerance,
                   int threads) {
  const auto d = static_cast<Eigen::Index>(ps.size());
  std::vector<std::size_t> within;
  double total = 0;
  for (std::size_t k = 0; k < pop.particles.size(); ++k)
    if (pop.distances[k] <= tolerance) {
      within.push_back(k);
      total += pop.weights[k];
    }
  Kernel kernel;
  const std::size_t n = pop.particles.size();
  kernel.factor.resize(n);
  kernel.inverse.resize(n);
  kernel.log_norm.resize(n);
  parallel_for(n, threads, [&](std::size_t i) {
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    Eigen::VectorXd x(d);
    for (std::size_t k : within) {
      for (Eigen::Index c = 0; c < d; ++c)
        x(c) = pop.particles[k][static_cast<std::size_t>(c)] - pop.particles[i][static_cast<std::size_t>(c)];
      cov.noalias() += (pop.weights[k] / total) * x * x.transpose();
    }
    for (Eigen::Index c = 0; c < d; ++c) {
      const auto& p = ps[static_cast<std::size_t>(c)];
      cov(c, c) += 1e-10 * (p.upper - p.lower) * (p.upper - p.lower) + (p.integer ? 0.25 : 0.0);
    }
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(cov).matrixL();
    kernel.factor[i] = L;
    kernel.inverse[i] = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
    kernel.log_norm[i] = -L.diagonal().array().log().sum();
    return true;
  });
  return kernel;
}

struct Proposal {
  std::vector<double> theta;
  double distance = 0;
};

} // namespace

double effective_sample_size(const std::vector<double>& w) {
  double s = 0;
  for (double x : w)
    s += x * x;
  return s > 0 ? 1.0 / s : 0.0;
}

double weighted_quantile(std::vector<double> values, std::vector<double> weights, double q) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return values[a] < values[b] || (values[a] == values[b] && a < b);
  });
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  double cumulative = 0;
  for (std::size_t i : order) {
    cumulative += weights[i];
    if (cumulative >= q * total * (1 - 1e-12))
      return values[i];
  }
  return values[order.back()];
}

void check_abc_options(const std::vector<AbcParameter>& ps, const AbcOptions& o) {
  check_option_range("particles", o.particles, 10, 10000000);
  if (!(o.min_acceptance >= 0 && o.min_acceptance < 1))
    throw OptionError("--min-acceptance: expected a number in [0, 1), got " + format_number(o.min_acceptance));
  if (!(o.quantile > 0 && o.quantile < 1))
    throw OptionError("quantile: expected a number in (0, 1)");
  if (o.max_simulations < static_cast<std::uint64_t>(o.particles))
    throw OptionError("--max-simulations: expected at least --particles (" + std::to_string(o.particles) + ")");
  if (ps.empty())
    throw OptionError("--free: at least one unknown is needed");
  for (const auto& p : ps)
    if (!(p.lower < p.upper) || !std::isfinite(p.lower) || !std::isfinite(p.upper))
      throw OptionError("--free " + p.name + ": expected finite bounds lower < upper");
  thread_count(o.threads);
}

AbcResult abc_smc(const std::vector<AbcParameter>& ps, const AbcSimulator& simulator,
                  const AbcOptions& o, const JobControl& control,
                  const std::function<void(const AbcGeneration&)>& on_generation) {
  check_abc_options(ps, o);
  const int threads = thread_count(o.threads);
  const auto n = static_cast<std::size_t>(o.particles);
  const auto d = ps.size();
  const auto cancelled = [&] { return control.cancel && control.cancel->load(); };

  AbcResult result;
  Population current;
  double tolerance = std::numeric_limits<double>::infinity();
  for (int t = 0; t < o.max_generations; ++t) {
    if (t > 0)
      tolerance = std::min(tolerance, weighted_quantile(current.distances, current.weights, o.quantile));
    Kernel kernel;
    std::vector<double> cumulative;
    if (t > 0) {
      const double dims = static_cast<double>(d);
      const double ess = effective_sample_size(current.weights);
      switch (o.kernel) {
      case AbcKernel::olcm:
        kernel = olcm_kernel(current, ps, tolerance, threads);
        break;
      case AbcKernel::beaumont:
        kernel = global_kernel(current, ps, 2.0);
        break;
      case AbcKernel::silverman:
        kernel = global_kernel(current, ps,
                               std::pow(4 / (dims + 2), 2 / (dims + 4)) * std::pow(ess, -2 / (dims + 4)));
        break;
      }
      cumulative.resize(n);
      std::partial_sum(current.weights.begin(), current.weights.end(), cumulative.begin());
    }
    // Proposal a of this generation: a prior draw (t = 0) or a perturbed particle.
    const auto propose = [&](std::uint64_t a) {
      sim::Rng rng = sim::make_stream(o.seed, a, static_cast<std::uint64_t>(t), sampler_round);
      Proposal p;
      if (t == 0) {
        p.theta = draw_prior(ps, rng);
      } else {
        const double u = uniform(rng) * cumulative.back();
        const auto j = static_cast<std::size_t>(
            std::min<std::ptrdiff_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(),
                                     static_cast<std::ptrdiff_t>(n - 1)));
        boost::random::normal_distribution<double> normal;
        for (int attempt = 0;; ++attempt) {
          Eigen::VectorXd z(static_cast<Eigen::Index>(d));
          for (std::size_t k = 0; k < d; ++k)
            z(static_cast<Eigen::Index>(k)) = normal(rng);
          const Eigen::VectorXd step = kernel.factor[j] * z;
          p.theta = current.particles[j];
          for (std::size_t k = 0; k < d; ++k) {
            p.theta[k] += step(static_cast<Eigen::Index>(k));
            if (ps[k].integer)
              p.theta[k] = std::round(p.theta[k]); // the integer lattice
          }
          if (inside(ps, p.theta))
            break;
          if (attempt == max_redraws) {
            for (std::size_t k = 0; k < d; ++k)
              p.theta[k] = std::clamp(p.theta[k], ps[k].lower, ps[k].upper);
            break;
          }
        }
      }
      p.distance = simulator(p.theta, static_cast<std::uint64_t>(t) * generation_stride + a);
      return p;
    };

    // Proposals in batches run in parallel, scanned in index order until n are accepted.
    Population next;
    std::uint64_t simulated = 0;
    bool budget_spent = false;
    const std::size_t batch = std::max<std::size_t>(64, static_cast<std::size_t>(threads) * 16);
    while (next.particles.size() < n) {
      if (cancelled())
        throw Interrupted("interrupted in generation " + std::to_string(t) + "; nothing was written");
      const std::uint64_t remaining = o.max_simulations - result.simulations - simulated;
      if (remaining == 0) {
        budget_spent = true;
        break;
      }
      const std::size_t size = static_cast<std::size_t>(std::min<std::uint64_t>(batch, remaining));
      std::vector<Proposal> proposals(size);
      const std::uint64_t first = simulated;
      parallel_for(size, threads, [&](std::size_t i) {
        if (cancelled())
          return false;
        proposals[i] = propose(first + i);
        return true;
      });
      if (cancelled())
        throw Interrupted("interrupted in generation " + std::to_string(t) + "; nothing was written");
      for (std::size_t i = 0; i < size && next.particles.size() < n; ++i) {
        ++simulated;
        if (proposals[i].distance <= tolerance) {
          next.particles.push_back(std::move(proposals[i].theta));
          next.distances.push_back(proposals[i].distance);
        }
      }
      if (control.progress)
        control.progress(static_cast<std::size_t>(result.simulations + simulated),
                         static_cast<std::size_t>(o.max_simulations));
    }
    if (budget_spent) {
      result.stopped = "the simulation budget (--max-simulations " + std::to_string(o.max_simulations) +
                       ") ran out in generation " + std::to_string(t) +
                       "; the result is generation " + std::to_string(t - 1);
      break;
    }
    result.simulations += simulated;

    // Importance weights: prior (uniform: constant on the box) over the kernel mixture.
    next.weights.assign(n, 1.0 / static_cast<double>(n));
    if (t > 0) {
      std::vector<double> w(n);
      parallel_for(n, threads, [&](std::size_t i) {
        double mixture = 0;
        Eigen::VectorXd x(static_cast<Eigen::Index>(d));
        for (std::size_t j = 0; j < n; ++j) {
          for (std::size_t k = 0; k < d; ++k)
            x(static_cast<Eigen::Index>(k)) = next.particles[i][k] - current.particles[j][k];
          const double q = (kernel.inverse[j].triangularView<Eigen::Lower>() * x).squaredNorm();
          mixture += current.weights[j] * std::exp(kernel.log_norm[j] - 0.5 * q);
        }
        w[i] = 1.0 / mixture;
        return true;
      });
      const double total = std::accumulate(w.begin(), w.end(), 0.0);
      for (std::size_t i = 0; i < n; ++i)
        next.weights[i] = w[i] / total;
    }
    AbcGeneration g;
    g.index = t;
    g.tolerance = tolerance;
    g.acceptance_rate = static_cast<double>(n) / static_cast<double>(simulated);
    g.simulations = simulated;
    g.ess = effective_sample_size(next.weights);
    result.generations.push_back(g);
    current = std::move(next);
    if (on_generation)
      on_generation(g);
    if (t > 0 && g.acceptance_rate < o.min_acceptance) {
      result.stopped = "the acceptance rate " + format_rounded(g.acceptance_rate, 3) +
                       " fell below --min-acceptance " + format_number(o.min_acceptance) +
                       " in generation " + std::to_string(t);
      break;
    }
    if (t + 1 == o.max_generations)
      result.stopped = "the generation limit (" + std::to_string(o.max_generations) + ") was reached";
  }
  if (current.particles.empty())
    throw OptionError("--max-simulations: the budget ran out before the first generation was complete");
  result.particles = std::move(current.particles);
  result.weights = std::move(current.weights);
  result.distances = std::move(current.distances);
  return result;
}

} // namespace hrcsim::lab
