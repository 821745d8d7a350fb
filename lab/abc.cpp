#include "lab/abc.hpp"

#include "common/format.hpp"
#include "common/parallel.hpp"
#include "lab/cluster.hpp"
#include "lab/unit_farm.hpp"
#include "lab/limits.hpp"
#include "lab/streams.hpp"
#include "sim/random.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace hrcsim::lab {

namespace {

// The sampler's own draws take a side round, and proposal a of generation t simulates
// replication t * 2^32 + a, so each proposal's study has fresh streams (lab/streams.hpp).
constexpr std::uint64_t sampler_round = streams::abc_sampler_round;
constexpr std::uint64_t generation_stride = streams::abc_generation_stride;
// A proposal outside the prior's box is redrawn (a new parent and a new step), from the same
// stream, up to this many times; the population then almost surely lies mostly outside the box,
// and the last draw is clamped.
constexpr int max_redraws = 1000;

double uniform(sim::Rng& rng) { return boost::random::uniform_01<double>()(rng); }

} // namespace

// Each parameter's prior (uniform ones too: their log density is the box's).
std::vector<stats::BoundedPrior> priors_of(const std::vector<AbcParameter>& ps) {
  std::vector<stats::BoundedPrior> out;
  for (const auto& p : ps)
    out.emplace_back(p.shape, p.lower, p.upper);
  return out;
}

std::vector<double> draw_prior(const std::vector<AbcParameter>& ps, const std::vector<stats::BoundedPrior>& priors,
                               sim::Rng& rng) {
  std::vector<double> theta;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const AbcParameter& p = ps[k];
    if (p.shape.kind != stats::PriorShape::Kind::uniform) {
      // One uniform per parameter, as for a uniform prior: the stream's use does not depend on
      // the shapes.
      theta.push_back(priors[k].quantile(uniform(rng)));
    } else if (p.integer) {
      const double lo = std::ceil(p.lower), hi = std::floor(p.upper);
      theta.push_back(std::min(hi, lo + std::floor(uniform(rng) * (hi - lo + 1))));
    } else {
      theta.push_back(p.lower + uniform(rng) * (p.upper - p.lower));
    }
  }
  return theta;
}

namespace {

bool any_shaped(const std::vector<AbcParameter>& ps) {
  return std::any_of(ps.begin(), ps.end(),
                     [](const AbcParameter& p) { return p.shape.kind != stats::PriorShape::Kind::uniform; });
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

// A component's covariance made ready to draw from and to evaluate: a tiny ridge keeps it
// positive definite, and an integer parameter gets a quarter step more, so its lattice neighbours
// stay reachable.
void set_component(Kernel& kernel, std::size_t i, Eigen::MatrixXd cov, const std::vector<AbcParameter>& ps,
                   double scale) {
  const auto d = cov.rows();
  cov *= scale;
  for (Eigen::Index c = 0; c < d; ++c) {
    const auto& p = ps[static_cast<std::size_t>(c)];
    cov(c, c) += 1e-10 * (p.upper - p.lower) * (p.upper - p.lower) + (p.integer ? 0.25 : 0.0);
  }
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(cov).matrixL();
  kernel.factor[i] = L;
  kernel.inverse[i] = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
  kernel.log_norm[i] = -L.diagonal().array().log().sum();
}

// A kernel component's density at squared Mahalanobis distance q (on its own covariance), up to
// (2 pi)^(-d/2): the normal itself, or with a defensive share the mixture of it and the same
// normal widened by `widen` (covariance times widen), whose heavier reach bounds the weight of
// a proposal in the thin tail of the narrow one (Hesterberg 1995's defensive mixture).
struct ComponentShape {
  double defensive = 0, widen = 1;
  double density(double log_norm, double q, std::size_t dims) const {
    if (defensive == 0)
      return std::exp(log_norm - 0.5 * q);
    return (1 - defensive) * std::exp(log_norm - 0.5 * q) +
           defensive * std::exp(log_norm - 0.5 * static_cast<double>(dims) * std::log(widen) - 0.5 * q / widen);
  }
};

Kernel sized_kernel(std::size_t n) {
  Kernel kernel;
  kernel.factor.resize(n);
  kernel.inverse.resize(n);
  kernel.log_norm.resize(n);
  return kernel;
}

// One covariance (the population's weighted covariance times `scale`) shared by every component.
Kernel global_kernel(const Population& pop, const std::vector<AbcParameter>& ps, double scale,
                     double kernel_scale) {
  const auto d = static_cast<Eigen::Index>(ps.size());
  const WeightedMoments moments = weighted_moments(pop.particles, pop.weights);
  Eigen::MatrixXd cov(d, d);
  for (Eigen::Index a = 0; a < d; ++a)
    for (Eigen::Index b = 0; b < d; ++b)
      cov(a, b) = scale * moments.covariance[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
  const std::size_t n = pop.particles.size();
  Kernel kernel = sized_kernel(1);
  set_component(kernel, 0, cov, ps, kernel_scale);
  return {std::vector<Eigen::MatrixXd>(n, kernel.factor[0]), std::vector<Eigen::MatrixXd>(n, kernel.inverse[0]),
          std::vector<double>(n, kernel.log_norm[0])};
}

Kernel olcm_kernel(const Population& pop, const std::vector<AbcParameter>& ps, double tolerance,
                   double kernel_scale, int threads) {
  const auto d = static_cast<Eigen::Index>(ps.size());
  std::vector<std::size_t> within;
  double total = 0;
  for (std::size_t k = 0; k < pop.particles.size(); ++k)
    if (pop.distances[k] <= tolerance) {
      within.push_back(k);
      total += pop.weights[k];
    }
  const std::size_t n = pop.particles.size();
  Kernel kernel = sized_kernel(n);
  parallel_for(n, threads, [&](std::size_t i) {
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    Eigen::VectorXd x(d);
    for (std::size_t k : within) {
      for (Eigen::Index c = 0; c < d; ++c)
        x(c) = pop.particles[k][static_cast<std::size_t>(c)] - pop.particles[i][static_cast<std::size_t>(c)];
      cov.noalias() += (pop.weights[k] / total) * x * x.transpose();
    }
    set_component(kernel, i, std::move(cov), ps, kernel_scale);
    return true;
  });
  return kernel;
}

struct Proposal {
  std::size_t model = 0;
  std::vector<double> theta;
  double distance = 0;
  int attempts = 1; ///< kernel draws until one fell inside the prior's support
};

// A proposal as exact text (its model, parameters, distance and attempts), for the MPI batch.
std::string proposal_text(const Proposal& p) {
  std::vector<double> values{static_cast<double>(p.model)};
  values.insert(values.end(), p.theta.begin(), p.theta.end());
  values.push_back(p.distance);
  values.push_back(static_cast<double>(p.attempts));
  return exact_numbers_text(values);
}

Proposal parse_proposal(const std::string& text, std::size_t dims) {
  const std::vector<double> values = parse_exact_numbers(text, dims + 3);
  Proposal p;
  p.model = static_cast<std::size_t>(values.front());
  p.theta.assign(values.begin() + 1, values.end() - 2);
  p.distance = values[values.size() - 2];
  p.attempts = static_cast<int>(values.back());
  return p;
}

// One generation's proposal density, kept for recycling: the prior (generation 0, or a
// population too small for a kernel), or the kernel mixture cut to the support, normalised by
// its mass inside (estimated from the draws each proposal took: the mean number of attempts
// estimates one over that mass, attempts being geometric). Components are stored flat, the
// inverse Cholesky factors as their lower triangles, for a fast evaluation at many points.
class ProposalDensity {
public:
  // The prior as the proposal.
  ProposalDensity(const std::vector<stats::BoundedPrior>& priors) : priors_(&priors) {}

  // The kernel mixture of `reduced` (weights summing to 1) with `kernel`, of which a share
  // `inside` of the draws fell inside the support.
  ProposalDensity(const std::vector<stats::BoundedPrior>& priors, const Population& reduced, const Kernel& kernel,
                  double inside, ComponentShape shape)
      : priors_(&priors), from_prior_(false), d_(reduced.particles.front().size()), shape_(shape) {
    const std::size_t n = reduced.particles.size();
    for (std::size_t j = 0; j < n; ++j) {
      centers_.insert(centers_.end(), reduced.particles[j].begin(), reduced.particles[j].end());
      for (std::size_t r = 0; r < d_; ++r)
        for (std::size_t c = 0; c <= r; ++c)
          inverse_.push_back(kernel.inverse[j](static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)));
      // The component's weight with its normalising constant folded in: w_j det(L_j)^-1
      // (2 pi)^(-d/2) / inside.
      log_scale_.push_back(std::log(reduced.weights[j]) + kernel.log_norm[j] -
                           0.5 * static_cast<double>(d_) * std::log(2 * std::numbers::pi) - std::log(inside));
    }
  }

  double operator()(const std::vector<double>& theta) const {
    if (from_prior_)
      return std::exp(log_prior(theta));
    const std::size_t n = log_scale_.size(), tri = d_ * (d_ + 1) / 2;
    std::vector<double> x(d_);
    double density = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double* centre = &centers_[j * d_];
      const double* inverse = &inverse_[j * tri];
      for (std::size_t k = 0; k < d_; ++k)
        x[k] = theta[k] - centre[k];
      double q = 0;
      for (std::size_t r = 0; r < d_; ++r) {
        double y = 0;
        for (std::size_t c = 0; c <= r; ++c)
          y += inverse[c] * x[c];
        inverse += r + 1;
        q += y * y;
      }
      density += shape_.density(log_scale_[j], q, d_);
    }
    return density;
  }

  double log_prior(const std::vector<double>& theta) const {
    double lp = 0;
    for (std::size_t k = 0; k < theta.size(); ++k)
      lp += (*priors_)[k].log_density(theta[k]);
    return lp;
  }

private:
  const std::vector<stats::BoundedPrior>* priors_;
  bool from_prior_ = true;
  std::size_t d_ = 0;
  ComponentShape shape_;
  std::vector<double> centers_, inverse_, log_scale_;
};

// A complete generation as recycling needs it: what it accepted, how many it simulated, and the
// density it proposed from.
struct RecycledGeneration {
  Population accepted;
  std::uint64_t simulations = 0;
  ProposalDensity proposal;
};

// The recycled population: every accepted particle within `tolerance`, weighted by its prior
// density over sum_t (n_t / N) q_t(theta), the mixture of every generation's proposal density
// by its share of the N simulations (deterministic for any thread count: each particle's sum runs
// in generation and component order).
void recycle_into(AbcResult& result, const std::vector<RecycledGeneration>& generations, double tolerance,
                  int threads) {
  std::vector<std::vector<double>> particles;
  std::vector<double> distances;
  result.recycled_per_generation.assign(generations.size(), 0);
  double total = 0;
  for (std::size_t t = 0; t < generations.size(); ++t) {
    const Population& pop = generations[t].accepted;
    total += static_cast<double>(generations[t].simulations);
    for (std::size_t i = 0; i < pop.particles.size(); ++i)
      if (pop.distances[i] <= tolerance) {
        particles.push_back(pop.particles[i]);
        distances.push_back(pop.distances[i]);
        ++result.recycled_per_generation[t];
      }
  }
  std::vector<double> w(particles.size());
  parallel_for(particles.size(), threads, [&](std::size_t i) {
    double mixture = 0;
    for (const auto& g : generations)
      mixture += static_cast<double>(g.simulations) / total * g.proposal(particles[i]);
    w[i] = std::exp(generations.front().proposal.log_prior(particles[i])) / mixture;
    return true;
  });
  const double sum = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w)
    x /= sum;
  result.particles = std::move(particles);
  result.distances = std::move(distances);
  result.weights = std::move(w);
  result.models.assign(result.particles.size(), 0);
}

} // namespace

WeightedMoments weighted_moments(const std::vector<std::vector<double>>& particles,
                                 const std::vector<double>& weights) {
  WeightedMoments m;
  const std::size_t d = particles.empty() ? 0 : particles.front().size();
  m.mean.assign(d, 0.0);
  for (std::size_t i = 0; i < particles.size(); ++i)
    for (std::size_t k = 0; k < d; ++k)
      m.mean[k] += weights[i] * particles[i][k];
  m.covariance.assign(d, std::vector<double>(d, 0.0));
  std::vector<double> x(d);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    for (std::size_t k = 0; k < d; ++k)
      x[k] = particles[i][k] - m.mean[k];
    for (std::size_t a = 0; a < d; ++a)
      for (std::size_t b = 0; b < d; ++b)
        m.covariance[a][b] += weights[i] * x[a] * x[b];
  }
  return m;
}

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
  check_count(limits::particles, o.particles);
  if (!(o.kernel_scale > 0 && o.kernel_scale <= 100))
    throw OptionError("--kernel-scale: expected a number in (0, 100], got " + format_number(o.kernel_scale));
  if (!(o.target_tolerance >= 0 && std::isfinite(o.target_tolerance)))
    throw OptionError("--target-tolerance: expected a finite number >= 0, got " + format_number(o.target_tolerance));
  if (!(o.defensive >= 0 && o.defensive < 1))
    throw OptionError("--defensive: expected a share in [0, 1), got " + format_number(o.defensive));
  if (!(o.defensive_widen > 1 && std::isfinite(o.defensive_widen)))
    throw OptionError("defensive_widen: expected a finite number above 1, got " + format_number(o.defensive_widen));
  if (!(o.min_acceptance >= 0 && o.min_acceptance < 1))
    throw OptionError("--min-acceptance: expected a number in [0, 1), got " + format_number(o.min_acceptance));
  if (!(o.quantile > 0 && o.quantile < 1))
    throw OptionError("quantile: expected a number in (0, 1)");
  if (o.max_simulations < static_cast<std::uint64_t>(o.particles))
    throw OptionError("--max-simulations: expected at least --particles (" + std::to_string(o.particles) + ")");
  if (ps.empty())
    throw OptionError("--free: at least one unknown is needed");
  for (const auto& p : ps) {
    if (!(p.lower < p.upper) || !std::isfinite(p.lower) || !std::isfinite(p.upper))
      throw OptionError("--free " + p.name + ": expected finite bounds lower < upper");
    if (p.integer && p.shape.kind != stats::PriorShape::Kind::uniform)
      throw OptionError(p.name + ": an integer unknown takes a uniform prior only");
    try {
      stats::BoundedPrior(p.shape, p.lower, p.upper);
    } catch (const std::invalid_argument& e) {
      throw OptionError(p.name + ": " + e.what());
    }
  }
  thread_count(o.threads);
}

namespace {

// One model's share of a population, on the model's free coordinates: what its kernel is built
// from and what its proposals perturb.
struct ModelShare {
  std::vector<std::size_t> free;         ///< the model's free coordinates
  std::vector<AbcParameter> parameters;  ///< their priors
  std::vector<std::size_t> members;      ///< the population's particles of this model
  double mass = 0;                       ///< their total weight: P(model) in the population
  Population reduced;                    ///< members on the free coordinates, weights / mass
  std::vector<double> cumulative;        ///< of the reduced weights
  Kernel kernel;
  bool from_prior = true;                ///< too few members: proposals come from the prior
  double log_prior = 0;                  ///< log of the uniform prior density on the free box
};

ModelShare model_share(const std::vector<AbcParameter>& ps, const AbcModel& model) {
  ModelShare share;
  for (std::size_t k = 0; k < ps.size(); ++k)
    if (std::isnan(model.fixed[k])) {
      share.free.push_back(k);
      share.parameters.push_back(ps[k]);
      const auto& p = ps[k];
      share.log_prior -= std::log(p.integer ? std::floor(p.upper) - std::ceil(p.lower) + 1 : p.upper - p.lower);
    }
  return share;
}

} // namespace

std::size_t highest_density_particle(const std::vector<std::vector<double>>& particles,
                                     const std::vector<double>& weights) {
  const std::size_t n = particles.size();
  if (n == 0)
    throw std::invalid_argument("highest_density_particle: no particle");
  const auto d = static_cast<Eigen::Index>(particles[0].size());
  const WeightedMoments moments = weighted_moments(particles, weights);
  const double dims = static_cast<double>(d);
  const double factor = std::pow(4 / (dims + 2), 2 / (dims + 4)) *
                        std::pow(effective_sample_size(weights), -2 / (dims + 4));
  Eigen::MatrixXd cov(d, d);
  for (Eigen::Index a = 0; a < d; ++a)
    for (Eigen::Index b = 0; b < d; ++b)
      cov(a, b) = factor * moments.covariance[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] +
                  (a == b ? 1e-300 : 0.0);
  const Eigen::LDLT<Eigen::MatrixXd> solver(cov);
  std::size_t best = 0;
  double best_density = -1;
  for (std::size_t i = 0; i < n; ++i) {
    double density = 0;
    for (std::size_t j = 0; j < n; ++j) {
      Eigen::VectorXd x(d);
      for (Eigen::Index k = 0; k < d; ++k)
        x(k) = particles[i][static_cast<std::size_t>(k)] - particles[j][static_cast<std::size_t>(k)];
      density += weights[j] * std::exp(-0.5 * x.dot(solver.solve(x)));
    }
    if (density > best_density) {
      best_density = density;
      best = i;
    }
  }
  return best;
}

double weighted_share_se(const std::vector<double>& w, const std::vector<bool>& member) {
  double p = 0;
  for (std::size_t i = 0; i < w.size(); ++i)
    p += member[i] ? w[i] : 0.0;
  double v = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double x = (member[i] ? 1.0 : 0.0) - p;
    v += w[i] * w[i] * x * x;
  }
  return std::sqrt(v);
}

namespace {

// OptionError for no model, a model whose `fixed` has the wrong length or a non-positive prior,
// a model kernel out of range, or recycling with model choice; else the models' prior total.
double checked_models(const std::vector<AbcParameter>& ps, const std::vector<AbcModel>& models, const AbcOptions& o) {
  if (models.empty())
    throw OptionError("model choice: at least one model is needed");
  double total = 0;
  for (const auto& m : models) {
    if (m.fixed.size() != ps.size())
      throw OptionError("model " + m.name + ": one fixed value (or NaN) per parameter expected");
    if (!(m.prior > 0) || !std::isfinite(m.prior))
      throw OptionError("model " + m.name + ": expected a positive prior probability");
    total += m.prior;
  }
  if (models.size() > 1 && !(o.model_stay > 0 && o.model_stay < 1))
    throw OptionError("model_stay: expected a number in (0, 1)");
  if (models.size() > 1 && o.recycle)
    throw OptionError("--recycle: recycling pools one model's generations; not with model choice");
  return total;
}

// One ABC-SMC run's setting, and the steps of a generation: the kernels built from the
// population before it, one proposal, the proposals simulated until the population is full, and
// the new population's importance weights.
class Sampler {
public:
  Sampler(const std::vector<AbcParameter>& parameters, const std::vector<AbcModel>& candidates,
          const AbcModelSimulator& simulate, const AbcOptions& options, const JobControl& job_control,
          double total_prior)
      : ps(parameters), models(candidates), simulator(simulate), o(options), control(job_control),
        prior_total(total_prior), threads(thread_count(options.threads)),
        shape{options.defensive, options.defensive_widen}, cluster(Cluster::world()),
        n(static_cast<std::size_t>(options.particles)), d(parameters.size()), model_count(candidates.size()),
        choice(model_count > 1), shaped(any_shaped(parameters)), priors(priors_of(parameters)) {
    for (const auto& m : candidates)
      model_cumulative.push_back((model_cumulative.empty() ? 0.0 : model_cumulative.back()) + m.prior / total_prior);
  }

  // The population a generation perturbs: its particles, their models, each model's share with
  // its kernel, and the cumulative weights a parent is picked from.
  struct Parents {
    const Population& current;
    const std::vector<std::size_t>& models;
    const std::vector<ModelShare>& shares;
    std::vector<double> cumulative;
  };

  // A generation's simulations: the accepted particles (weights still to come), their models,
  // the proposals simulated and the draws they took to fall inside the support.
  struct Simulated {
    Population next;
    std::vector<std::size_t> models;
    std::uint64_t simulated = 0, attempts = 0;
    bool budget_spent = false; ///< the budget ran out before the population was full
  };

  bool cancelled() const { return control.cancel && control.cancel->load(); }

  // Per model, its share of `current` and the kernel that perturbs it for the new `tolerance`.
  std::vector<ModelShare> shares(const Population& current, const std::vector<std::size_t>& current_models,
                                 double tolerance) const {
    std::vector<ModelShare> out;
    for (std::size_t m = 0; m < model_count; ++m) {
      ModelShare share = model_share(ps, models[m]);
      if (!choice) { // one model: its share is the population itself
        share.reduced = current;
        share.members.resize(current.particles.size());
        std::iota(share.members.begin(), share.members.end(), std::size_t{0});
        share.mass = 1;
      } else {
        for (std::size_t i = 0; i < n; ++i)
          if (current_models[i] == m) {
            share.members.push_back(i);
            share.mass += current.weights[i];
          }
        for (std::size_t i : share.members) {
          std::vector<double> x;
          for (std::size_t k : share.free)
            x.push_back(current.particles[i][k]);
          share.reduced.particles.push_back(std::move(x));
          share.reduced.weights.push_back(current.weights[i] / share.mass);
          share.reduced.distances.push_back(current.distances[i]);
        }
      }
      share.from_prior = share.free.empty() || share.members.size() < share.free.size() + 1;
      if (!share.from_prior) {
        const double dims = static_cast<double>(share.free.size());
        const double ess = effective_sample_size(share.reduced.weights);
        // OLCM needs enough members within the new tolerance to span the model's free
        // coordinates; a model with fewer falls back to all its members (twice their
        // covariance, as Beaumont et al.): a covariance of one or two points would propose on
        // a line, with densities (and so weights) out of all proportion to the rest.
        const auto within = static_cast<std::size_t>(
            std::count_if(share.reduced.distances.begin(), share.reduced.distances.end(),
                          [&](double x) { return x <= tolerance; }));
        switch (within > share.free.size() ? o.kernel : AbcKernel::beaumont) {
        case AbcKernel::olcm:
          share.kernel = olcm_kernel(share.reduced, share.parameters, tolerance, o.kernel_scale, threads);
          break;
        case AbcKernel::beaumont:
          share.kernel = global_kernel(share.reduced, share.parameters, 2.0, o.kernel_scale);
          break;
        case AbcKernel::silverman:
          share.kernel = global_kernel(share.reduced, share.parameters,
                                       std::pow(4 / (dims + 2), 2 / (dims + 4)) * std::pow(ess, -2 / (dims + 4)),
                                       o.kernel_scale);
          break;
        }
        share.cumulative.resize(share.reduced.weights.size());
        std::partial_sum(share.reduced.weights.begin(), share.reduced.weights.end(), share.cumulative.begin());
      }
      out.push_back(std::move(share));
    }
    return out;
  }

  // Proposal a of generation t: a prior draw (t = 0) or a perturbed particle, and its distance.
  Proposal propose(int t, std::uint64_t a, const Parents& parents) const {
    sim::Rng rng = sim::make_stream(o.seed, a, static_cast<std::uint64_t>(t), sampler_round);
    Proposal p;
    if (t == 0) {
      p.model = choice ? pick(model_cumulative, uniform(rng)) : 0;
      p.theta = draw_prior(ps, priors, rng);
      hold(p.model, p.theta);
    } else {
      if (choice) { // the parent's model, moved by the model kernel
        p.model = parents.models[pick(parents.cumulative, uniform(rng) * parents.cumulative.back())];
        if (uniform(rng) >= o.model_stay) {
          // One of the other models, uniformly: index the models with the parent's left out.
          const std::size_t other = std::min(
              static_cast<std::size_t>(uniform(rng) * static_cast<double>(model_count - 1)), model_count - 2);
          p.model = other >= p.model ? other + 1 : other;
        }
      }
      const ModelShare& share = parents.shares[p.model];
      if (share.from_prior) {
        p.theta = draw_prior(ps, priors, rng);
      } else {
        boost::random::normal_distribution<double> normal;
        const std::size_t dm = share.free.size();
        for (int attempt = 0;; ++attempt) {
          // A new parent on every attempt (Toni et al. 2009, step S2.1): the proposal is then
          // the kernel mixture restricted to the box, whose normalising constant is one number
          // for all proposals, so the weights stay right. Redrawing around the same parent
          // would weigh each parent by 1 / (its kernel's mass inside the box), overweighting
          // the particles next to a bound.
          const std::size_t j = pick(share.cumulative, uniform(rng) * share.cumulative.back());
          // The defensive share's draws come from the widened component (no draw without one,
          // so the streams of a sampler without it are what they always were).
          const double stretch = o.defensive > 0 && uniform(rng) < o.defensive ? std::sqrt(o.defensive_widen) : 1.0;
          Eigen::VectorXd z(static_cast<Eigen::Index>(dm));
          for (std::size_t k = 0; k < dm; ++k)
            z(static_cast<Eigen::Index>(k)) = normal(rng);
          const Eigen::VectorXd step = stretch * (share.kernel.factor[j] * z);
          p.theta = parents.current.particles[share.members[j]];
          for (std::size_t k = 0; k < dm; ++k) {
            const std::size_t c = share.free[k];
            p.theta[c] += step(static_cast<Eigen::Index>(k));
            if (ps[c].integer)
              p.theta[c] = std::round(p.theta[c]); // the integer lattice
          }
          if (inside(ps, p.theta)) {
            p.attempts = attempt + 1;
            break;
          }
          if (attempt == max_redraws) {
            p.attempts = attempt + 1;
            for (std::size_t k = 0; k < d; ++k)
              p.theta[k] = std::clamp(p.theta[k], ps[k].lower, ps[k].upper);
            break;
          }
        }
      }
      hold(p.model, p.theta);
    }
    p.distance = simulator(p.model, p.theta, static_cast<std::uint64_t>(t) * generation_stride + a);
    return p;
  }

  // Generation t's proposals in batches run in parallel (or farmed to MPI ranks), scanned in
  // index order until n are accepted within `tolerance`; `spent` simulations came before it.
  Simulated simulate(int t, double tolerance, std::uint64_t spent, const Parents& parents) const {
    Simulated out;
    // How many proposals run at once changes only the work past the last one accepted, never
    // the result (proposals are scanned in index order).
    const std::size_t batch = std::max<std::size_t>(
        64, static_cast<std::size_t>(cluster.distributed() ? cluster.size() - 1 : threads) * 16);
    while (out.next.particles.size() < n) {
      if (cancelled())
        throw Interrupted("interrupted in generation " + std::to_string(t) + "; nothing was written");
      const std::uint64_t remaining = o.max_simulations - spent - out.simulated;
      if (remaining == 0) {
        out.budget_spent = true;
        break;
      }
      const std::size_t size = static_cast<std::size_t>(std::min<std::uint64_t>(batch, remaining));
      const std::uint64_t first = out.simulated;
      // Under mpirun every rank gets the whole batch, so each keeps the same population.
      const UnitBatch farmed = farm_batch(
          size, threads, [&](std::size_t i) { return proposal_text(propose(t, first + i, parents)); }, control.cancel);
      if (cancelled() || !farmed.complete)
        throw Interrupted("interrupted in generation " + std::to_string(t) + "; nothing was written");
      std::vector<Proposal> proposals;
      for (const auto& text : farmed.texts)
        proposals.push_back(parse_proposal(text, d));
      for (std::size_t i = 0; i < size && out.next.particles.size() < n; ++i) {
        ++out.simulated;
        out.attempts += static_cast<std::uint64_t>(proposals[i].attempts);
        if (proposals[i].distance <= tolerance) {
          out.next.particles.push_back(std::move(proposals[i].theta));
          out.next.distances.push_back(proposals[i].distance);
          out.models.push_back(proposals[i].model);
        }
      }
      if (control.progress && cluster.rank() == 0)
        control.progress(static_cast<std::size_t>(spent + out.simulated),
                         static_cast<std::size_t>(o.max_simulations));
    }
    return out;
  }

  // Importance weights of a generation after the first: prior over proposal density. With one
  // model the proposal is the kernel mixture (the prior is constant on the box when uniform);
  // with several, the prior of (model, theta) over the model kernel's mass times the model's own
  // kernel mixture (or its prior, when the ratio is the model's weight alone). Normalised.
  std::vector<double> weights(const Population& next, const std::vector<std::size_t>& next_models,
                              const std::vector<ModelShare>& shares) const {
    // Per model, once (with model choice): the prior density of its free box over the kernel's
    // (2 pi)^(-d/2) constant, so models of different dimension compare, and the model's prior
    // over the model kernel's mass sum_m' P(m') K(m | m').
    std::vector<double> model_density(model_count, 1.0), model_weight(model_count, 1.0);
    for (std::size_t m = 0; choice && m < model_count; ++m) {
      double kernel_mass = 0;
      for (std::size_t from = 0; from < model_count; ++from)
        kernel_mass += shares[from].mass *
                       (from == m ? o.model_stay : (1 - o.model_stay) / static_cast<double>(model_count - 1));
      model_density[m] = std::exp(shares[m].log_prior +
                                  0.5 * static_cast<double>(shares[m].free.size()) * std::log(2 * std::numbers::pi));
      model_weight[m] = (models[m].prior / prior_total) / kernel_mass;
    }
    std::vector<double> w(n);
    parallel_for(n, threads, [&](std::size_t i) {
      const std::size_t m = next_models[i];
      const ModelShare& share = shares[m];
      if (share.from_prior) {
        w[i] = model_weight[m]; // the proposal is the prior: the density ratio is constant on the box
      } else {
        double mixture = 0;
        const std::size_t dm = share.free.size();
        Eigen::VectorXd x(static_cast<Eigen::Index>(dm));
        for (std::size_t j = 0; j < share.members.size(); ++j) {
          for (std::size_t k = 0; k < dm; ++k)
            x(static_cast<Eigen::Index>(k)) = next.particles[i][share.free[k]] - share.reduced.particles[j][k];
          const double q = (share.kernel.inverse[j].triangularView<Eigen::Lower>() * x).squaredNorm();
          mixture += share.reduced.weights[j] * shape.density(share.kernel.log_norm[j], q, dm);
        }
        double density = choice ? model_density[m] : 1.0;
        if (shaped) {
          double log_prior = 0;
          for (std::size_t k = 0; k < dm; ++k)
            log_prior += priors[share.free[k]].log_density(next.particles[i][share.free[k]]);
          density = std::exp(log_prior + (choice ? 0.5 * static_cast<double>(dm) * std::log(2 * std::numbers::pi) : 0.0));
        }
        w[i] = choice ? density / mixture * model_weight[m] : density / mixture;
      }
      return true;
    });
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    for (double& x : w)
      x /= total;
    return w;
  }

  // Generation t as an interrupted run's checkpoint holds it, checked to follow from the
  // generations before it (the same tolerance, sizes and budget as this sampler's).
  Simulated replayed(const AbcCheckpoint& c, int t, double tolerance, std::uint64_t spent) const {
    if (c.index != t || !(c.tolerance == tolerance) || c.particles.size() != n ||
        c.weights.size() != n || c.distances.size() != n || c.models.size() != n ||
        c.simulations > o.max_simulations - spent)
      throw OptionError("--resume: generation " + std::to_string(t) +
                        " of the journal does not follow from the generations before it (tolerance " +
                        format_number(c.tolerance) + ", this sampler's " + format_number(tolerance) +
                        "); it was made by another sampler: remove it or run without --resume");
    Simulated out;
    out.next.particles = c.particles;
    out.next.distances = c.distances;
    out.models = c.models;
    out.simulated = c.simulations;
    out.attempts = c.attempts;
    return out;
  }

  // Generation t's record, its population weighted.
  AbcGeneration generation(int t, double tolerance, const Simulated& made) const {
    AbcGeneration g;
    g.index = t;
    g.tolerance = tolerance;
    g.acceptance_rate = static_cast<double>(n) / static_cast<double>(made.simulated);
    g.simulations = made.simulated;
    g.ess = effective_sample_size(made.next.weights);
    g.model_probabilities.assign(model_count, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      g.model_probabilities[made.models[i]] += made.next.weights[i];
    return g;
  }

  // What recycling keeps of generation t: its population (weighted), its simulations and the
  // density it proposed from (the prior for generation 0 or a model too small for a kernel).
  RecycledGeneration recycled(int t, const Simulated& made, const std::vector<ModelShare>& shares) const {
    const ModelShare* share = t > 0 && !shares[0].from_prior ? &shares[0] : nullptr;
    return {made.next, made.simulated,
            share ? ProposalDensity(priors, share->reduced, share->kernel,
                                    static_cast<double>(made.simulated) / static_cast<double>(made.attempts), shape)
                  : ProposalDensity(priors)};
  }

  // Why the sampler stops after generation g, in words; empty: it goes on.
  std::string stop_reason(const AbcGeneration& g, bool at_target) const {
    const std::string in = " in generation " + std::to_string(g.index);
    if (at_target)
      return "the tolerance reached --target-tolerance " + format_number(o.target_tolerance) + in;
    // With a target not reached, say so: the run asked for a tolerance it does not have.
    const std::string short_of_target =
        o.target_tolerance > 0 ? ", before the tolerance reached --target-tolerance " + format_number(o.target_tolerance) +
                                     " (it is " + format_rounded(g.tolerance, 4) + "; a lower --min-acceptance goes on)"
                               : "";
    if (g.index > 0 && g.acceptance_rate < o.min_acceptance)
      return "the acceptance rate " + format_rounded(g.acceptance_rate, 3) + " fell below --min-acceptance " +
             format_number(o.min_acceptance) + in + short_of_target;
    if (g.index + 1 == o.max_generations)
      return "the generation limit (" + std::to_string(o.max_generations) + ") was reached" + short_of_target;
    return "";
  }

  static std::size_t pick(const std::vector<double>& cumulative, double u) {
    return static_cast<std::size_t>(
        std::min<std::ptrdiff_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(),
                                 static_cast<std::ptrdiff_t>(cumulative.size() - 1)));
  }

  // The fixed values of model m written into theta.
  void hold(std::size_t m, std::vector<double>& theta) const {
    for (std::size_t k = 0; k < d; ++k)
      if (!std::isnan(models[m].fixed[k]))
        theta[k] = models[m].fixed[k];
  }

  const std::vector<AbcParameter>& ps;
  const std::vector<AbcModel>& models;
  const AbcModelSimulator& simulator;
  const AbcOptions& o;
  const JobControl& control;
  const double prior_total;
  const int threads;
  const ComponentShape shape;
  Cluster& cluster;
  const std::size_t n, d, model_count;
  const bool choice;
  // With every prior uniform the prior density is constant on each model's box and drops out of
  // the weights (the arithmetic of uniform runs stays what it always was).
  const bool shaped;
  const std::vector<stats::BoundedPrior> priors;
  std::vector<double> model_cumulative;
};

} // namespace

AbcResult abc_smc(const std::vector<AbcParameter>& ps, const AbcSimulator& simulator,
                  const AbcOptions& o, const JobControl& control,
                  const std::function<void(const AbcGeneration&)>& on_generation, const AbcCheckpoints& checkpoints) {
  const AbcModel all_free{"", std::vector<double>(ps.size(), std::numeric_limits<double>::quiet_NaN()), 1};
  return abc_smc(
      ps, {all_free},
      [&simulator](std::size_t, const std::vector<double>& theta, std::uint64_t simulation) {
        return simulator(theta, simulation);
      },
      o, control, on_generation, checkpoints);
}

AbcResult abc_smc(const std::vector<AbcParameter>& ps, const std::vector<AbcModel>& models,
                  const AbcModelSimulator& simulator, const AbcOptions& o, const JobControl& control,
                  const std::function<void(const AbcGeneration&)>& on_generation, const AbcCheckpoints& checkpoints) {
  check_abc_options(ps, o);
  const double prior_total = checked_models(ps, models, o);
  const Sampler sampler(ps, models, simulator, o, control, prior_total);
  const std::size_t n = sampler.n;

  AbcResult result;
  std::vector<RecycledGeneration> recycled;
  Population current;
  std::vector<std::size_t> current_models;
  double tolerance = std::numeric_limits<double>::infinity();
  for (int t = 0; t < o.max_generations; ++t) {
    // With a target, the tolerance stops at it: the generation whose quantile would fall below
    // the target runs at the target itself (and is the last), so the result is the posterior at
    // the tolerance asked for, not at whatever lower one the schedule happened to step to.
    bool at_target = false;
    if (t > 0) {
      tolerance = std::min(tolerance, weighted_quantile(current.distances, current.weights, o.quantile));
      if (o.target_tolerance > 0 && tolerance <= o.target_tolerance) {
        tolerance = o.target_tolerance;
        at_target = true;
      }
    }
    const std::vector<ModelShare> shares =
        t > 0 ? sampler.shares(current, current_models, tolerance) : std::vector<ModelShare>{};
    Sampler::Parents parents{current, current_models, shares, {}};
    if (t > 0) {
      parents.cumulative.resize(current.weights.size());
      std::partial_sum(current.weights.begin(), current.weights.end(), parents.cumulative.begin());
    }
    // A generation an interrupted run finished is taken as it was; everything after this point
    // (weights aside) follows from it as from a simulated one.
    const AbcCheckpoint* replay =
        static_cast<std::size_t>(t) < checkpoints.finished.size() ? &checkpoints.finished[static_cast<std::size_t>(t)] : nullptr;
    Sampler::Simulated made = replay ? sampler.replayed(*replay, t, tolerance, result.simulations)
                                     : sampler.simulate(t, tolerance, result.simulations, parents);
    if (made.budget_spent) {
      result.budget_exhausted = true;
      result.stopped = "the simulation budget (--max-simulations " + std::to_string(o.max_simulations) +
                       ") ran out in generation " + std::to_string(t) +
                       "; the result is generation " + std::to_string(t - 1);
      break;
    }
    result.simulations += made.simulated;
    Population& next = made.next;
    std::vector<std::size_t>& next_models = made.models;
    if (replay)
      next.weights = replay->weights;
    else if (t > 0)
      next.weights = sampler.weights(next, next_models, shares);
    else
      next.weights.assign(n, 1.0 / static_cast<double>(n));

    const AbcGeneration g = sampler.generation(t, tolerance, made);
    result.generations.push_back(g);
    if (checkpoints.save && !replay)
      checkpoints.save({t, tolerance, made.simulated, next.particles, next.weights, next.distances, next_models,
                        made.attempts});
    if (o.recycle)
      recycled.push_back(sampler.recycled(t, made, shares));
    current = std::move(next);
    current_models = std::move(next_models);
    if (on_generation)
      on_generation(g);
    result.stopped = sampler.stop_reason(g, at_target);
    if (!result.stopped.empty())
      break;
  }
  if (current.particles.empty())
    throw OptionError("--max-simulations: the budget ran out before the first generation was complete");
  result.particles = std::move(current.particles);
  result.weights = std::move(current.weights);
  result.distances = std::move(current.distances);
  result.models = std::move(current_models);
  if (o.recycle && result.generations.size() > 1)
    recycle_into(result, recycled, result.generations.back().tolerance, sampler.threads);
  return result;
}

} // namespace hrcsim::lab
