// Approximate Bayesian computation by sequential Monte Carlo (ABC-SMC, or ABC population Monte
// Carlo): Beaumont, Cornuet, Marin & Robert (2009), "Adaptive approximate Bayesian computation",
// Biometrika 96:983-990, with the multivariate kernel of Filippi, Barnes, Cornebise & Stumpf (2013)
// (Gaussian, twice the weighted covariance of the previous population) and a tolerance schedule
// that adapts to the population (the previous generation's weighted distance quantile; Del Moral,
// Doucet & Jasra 2012 and Drovandi & Pettitt 2011 adapt it likewise). Priors on boxes: uniform,
// or truncated normal or log-normal (stats/bounded_prior.hpp). Optionally the result recycles
// every generation's accepted particles (AbcOptions::recycle), weighted as multiple importance
// sampling weighs draws from several proposals.
//
// Deterministic at any thread count: proposal a of generation t draws from its own stream, and
// proposals are accepted in index order until the population is full, so the result depends on
// the seed and the simulator only, never on how many proposals ran at once.
#pragma once

#include "lab/job.hpp"
#include "sim/random.hpp"
#include "stats/bounded_prior.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// One unknown with a prior on [lower, upper]: uniform (on the integers in it when `integer`),
/// or a normal or log-normal truncated to it (not for integers).
struct AbcParameter {
  std::string name;
  double lower = 0, upper = 1;
  bool integer = false;
  stats::PriorShape shape{}; ///< uniform unless set
};

/// The perturbation kernel: a normal around the chosen particle with
enum class AbcKernel {
  /// the optimal local covariance of the particles within the new tolerance (Filippi et al.
  /// 2013): the default, the most efficient on the paper's eight unknowns (README);
  olcm,
  /// the population's weighted covariance times Silverman's factor squared,
  /// (4 / (d + 2))^(2 / (d + 4)) ESS^(-2 / (d + 4)) (pyABC's default bandwidth);
  silverman,
  /// twice the weighted covariance (Beaumont et al. 2009).
  beaumont
};

struct AbcOptions {
  int particles = 1000;
  AbcKernel kernel = AbcKernel::olcm;
  /// Every kernel component's covariance is multiplied by this. Below 1 the proposals stay
  /// closer to their parents: the acceptance rate rises and the tolerance falls faster per
  /// simulation, at the price of more uneven weights (README, "Fewer studies").
  double kernel_scale = 1;
  /// The share of proposals drawn from their component widened by `defensive_widen` (covariance
  /// times it): a defensive mixture (Hesterberg 1995), which bounds the weight of a proposal in
  /// the thin tail of a narrow kernel. 0: none (and no extra random draw).
  double defensive = 0;
  double defensive_widen = 4;
  /// Stop after a generation whose acceptance rate (accepted / simulated) falls below this.
  double min_acceptance = 0.02;
  /// The tolerance to reach: the generation whose adaptive tolerance would fall to or below it
  /// runs at this tolerance exactly and is the last (pyABC's minimum epsilon, with the last step
  /// shortened to land on it); 0: no target.
  double target_tolerance = 0;
  /// Stop when this many simulations are spent (the last complete generation is the result).
  std::uint64_t max_simulations = 400000;
  int max_generations = 50;
  /// The next tolerance is this weighted quantile of the current population's distances.
  double quantile = 0.5;
  /// Model choice: a proposal keeps its parent's model with this probability, else it moves to
  /// one of the others uniformly (Toni et al. 2009's model kernel).
  double model_stay = 0.7;
  /// Recycle every generation's simulations: the result is not the last population alone but
  /// every particle any generation accepted whose distance is within the final tolerance, each
  /// weighted by its prior density over the mixture of all generations' proposal densities, each
  /// generation weighed by its share of the simulations (the balance heuristic of multiple
  /// importance sampling, Veach & Guibas 1995 and Owen & Zhou 2000, with which adaptive multiple
  /// importance sampling recycles its past draws, Cornuet, Marin, Mira & Robert 2012). The
  /// sampler itself is unchanged; only the final population grows. One model only.
  bool recycle = false;
  std::uint64_t seed = 1;
  int threads = 0; ///< 0: all cores
};

/// A model of ABC model choice (Toni, Welch, Strelkowa, Ipsen & Stumpf 2009, "Approximate
/// Bayesian computation scheme for parameter inference and model selection in dynamical
/// systems", J. R. Soc. Interface 6:187-202): the parameters it holds fixed and its prior
/// probability. The models share one parameter vector; a model's free parameters keep their
/// priors.
struct AbcModel {
  std::string name;
  /// One entry per parameter: NaN where the model leaves it free, else the value it holds it at.
  std::vector<double> fixed;
  double prior = 1; ///< relative prior probability (normalised over the models)
};

/// The distance between the data and one simulation at `theta`. `simulation` is unique to the
/// proposal (use it to key the simulation's random streams).
using AbcSimulator = std::function<double(const std::vector<double>& theta, std::uint64_t simulation)>;
/// The same for model choice: `model` indexes the models (theta holds its fixed values).
using AbcModelSimulator =
    std::function<double(std::size_t model, const std::vector<double>& theta, std::uint64_t simulation)>;

struct AbcGeneration {
  int index = 0;
  double tolerance = 0;      ///< +inf for generation 0 (the prior)
  double acceptance_rate = 0;
  std::uint64_t simulations = 0; ///< in this generation
  double ess = 0;            ///< effective sample size 1 / sum(w^2)
  std::vector<double> model_probabilities; ///< per model: its particles' total weight
};

struct AbcResult {
  std::vector<std::vector<double>> particles; ///< the last complete generation
  std::vector<double> weights;                ///< normalised to sum 1
  std::vector<double> distances;
  std::vector<std::size_t> models;            ///< per particle: its model (0 without model choice)
  std::vector<AbcGeneration> generations;
  std::uint64_t simulations = 0; ///< in all
  std::string stopped;           ///< why the sampler stopped, in words
  bool budget_exhausted = false; ///< stopped by --max-simulations (not by its own rules)
  /// With AbcOptions::recycle: per generation (index = generation), how many of the result's
  /// particles it accepted; empty without.
  std::vector<std::size_t> recycled_per_generation;
};

/// A finished generation as a checkpoint keeps it: all the sampler needs to continue after it
/// with the bytes of an uninterrupted run (each proposal draws from its own stream, so no random
/// generator's state is kept). Its record (acceptance rate, ESS, model probabilities) follows
/// from these, and is computed again as for a simulated generation.
struct AbcCheckpoint {
  int index = 0;
  double tolerance = 0;          ///< +inf for generation 0
  std::uint64_t simulations = 0; ///< in this generation
  std::vector<std::vector<double>> particles;
  std::vector<double> weights, distances;
  std::vector<std::size_t> models;
  std::uint64_t attempts = 0; ///< the draws its proposals took to fall inside the priors' support
};

/// Resuming an interrupted run: the generations it finished, replayed in order instead of
/// simulated (OptionError if one does not follow from the ones before it as this sampler would
/// make it: a journal of another sampler or build), and where each newly finished generation
/// goes.
struct AbcCheckpoints {
  std::vector<AbcCheckpoint> finished;
  std::function<void(const AbcCheckpoint&)> save;
};

/// Each parameter's prior as a density (uniform ones too: their log density is the box's).
std::vector<stats::BoundedPrior> priors_of(const std::vector<AbcParameter>& parameters);

/// One draw from the parameters' priors, one uniform of `rng` per parameter (inverse CDF; an
/// integer parameter uniform on its integers): the draw of ABC-SMC's generation 0. `priors` are
/// priors_of(parameters), built once.
std::vector<double> draw_prior(const std::vector<AbcParameter>& parameters,
                               const std::vector<stats::BoundedPrior>& priors, sim::Rng& rng);

/// OptionError for fewer than 10 particles, an empty or reversed bound, no parameter, or options
/// out of range (what abc_smc checks before any simulation).
void check_abc_options(const std::vector<AbcParameter>& parameters, const AbcOptions& options);

/// Runs ABC-SMC. Throws Interrupted if `control.cancel` is set; OptionError for fewer than 10
/// particles, an empty or reversed bound, or options out of range. `on_generation` is called as
/// each generation completes (for a progress line), replayed ones too; `checkpoints` resumes an
/// interrupted run and keeps each finished generation.
AbcResult abc_smc(const std::vector<AbcParameter>& parameters, const AbcSimulator& simulator,
                  const AbcOptions& options, const JobControl& control = {},
                  const std::function<void(const AbcGeneration&)>& on_generation = {},
                  const AbcCheckpoints& checkpoints = {});

/// ABC-SMC over models and their parameters jointly (Toni et al. 2009): a proposal draws a model
/// from the previous population's model probabilities, moves it by the model kernel, then
/// perturbs a particle of that model on the model's free parameters with that model's kernel (or
/// draws from the prior when the model has fewer particles than free parameters + 1, so a model
/// that died out can come back). Importance weights are prior(model, theta) over the proposal
/// density, so each model's total weight estimates its posterior probability. OptionError also
/// for no model, a model whose `fixed` has the wrong length, or a non-positive prior.
AbcResult abc_smc(const std::vector<AbcParameter>& parameters, const std::vector<AbcModel>& models,
                  const AbcModelSimulator& simulator, const AbcOptions& options,
                  const JobControl& control = {},
                  const std::function<void(const AbcGeneration&)>& on_generation = {},
                  const AbcCheckpoints& checkpoints = {});

/// The Monte Carlo standard error of a self-normalised importance-sampling estimate of the
/// probability of the particles for which `member` is true: sqrt(sum w_i^2 (1{member_i} - p)^2).
double weighted_share_se(const std::vector<double>& weights, const std::vector<bool>& member);

/// The weighted mean and covariance (sum w (x - mean)(x - mean)^T) of particles whose weights
/// sum to 1.
struct WeightedMoments {
  std::vector<double> mean;
  std::vector<std::vector<double>> covariance;
};
WeightedMoments weighted_moments(const std::vector<std::vector<double>>& particles,
                                 const std::vector<double>& weights);

/// The particle at which a weighted Gaussian kernel density estimate of the population is
/// highest: the posterior's highest-density point among its particles. The kernel's covariance
/// is the population's weighted covariance times Silverman's factor squared,
/// (4 / (d + 2))^(2 / (d + 4)) ESS^(-2 / (d + 4)) (Silverman 1986, eq. 4.14). Ties go to the
/// lower index. O(n^2 d^2).
std::size_t highest_density_particle(const std::vector<std::vector<double>>& particles,
                                     const std::vector<double>& weights);

/// 1 / sum(w^2) of weights that sum to 1.
double effective_sample_size(const std::vector<double>& weights);

/// The weighted q-quantile of `values` (the smallest value whose cumulative weight reaches q).
double weighted_quantile(std::vector<double> values, std::vector<double> weights, double q);

} // namespace hrcsim::lab
