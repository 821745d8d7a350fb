#include "jobs/certificate.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/parallel.hpp"
#include "jobs/farm.hpp"
#include "jobs/parts.hpp"
#include "lab/cluster.hpp"
#include "lab/abc.hpp"
#include "lab/calibration.hpp"
#include "lab/limits.hpp"
#include "lab/streams.hpp"
#include "sim/scenario.hpp"
#include "stats/descriptive.hpp"
#include "stats/rank_ecdf.hpp"

#include <Eigen/Dense>
#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <optional>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Table study j is replication 2^61 + j, truth i's study 2^61 + 2^48 + i; their parameter
// draws come from the same replications' streams at a side round (lab/streams.hpp: the table
// shares its studies with the posterior predictive draws of replicate, never compared with it).
constexpr std::uint64_t table_replication = streams::certificate_table_first;
constexpr std::uint64_t truth_offset = streams::certificate_truth_first - streams::certificate_table_first;
constexpr std::uint64_t draw_round = streams::certificate_draw_round;

// The posterior intervals reported per truth: central 50, 80, 90 and 95 % and the median.
constexpr double reported_quantiles[] = {0.025, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 0.975};
constexpr const char* reported_names[] = {"q025", "q05", "q10", "q25", "q50", "q75", "q90", "q95", "q975"};

struct Draws {
  std::vector<double> theta;   // n x d, row-major
  std::vector<double> figures; // n x m
};

// The certificate's studies, each at its own draw from the prior: the table's `table` studies,
// then the truths' (table study j is replication table_replication + j, truth i's
// table_replication + truth_offset + i), on lab::run_farm: blocks of studies are its tasks, each
// study a unit, so a block is journalled whole and the threads or ranks share the studies.
struct Studies {
  Draws table, truths;
};

constexpr std::size_t studies_per_block = 1024;

// What the certificate's numbers rest on, as its options make it.
struct CertifyProblem {
  CalibrationProblem problem;
  std::string targets_path;
  std::vector<AbcParameter> ps;
  std::uint64_t seed = 0;
  std::size_t table = 0, total = 0; // table studies; table + truths
  std::size_t blocks() const { return (total + studies_per_block - 1) / studies_per_block; }
  std::size_t studies_in(std::size_t block) const { return std::min(studies_per_block, total - block * studies_per_block); }
};

void check_certify_options(const CertifyOptions& o); // below, beside the report it guards

CertifyProblem certify_problem(const CertifyOptions& o) {
  check_certify_options(o);
  CertifyProblem c;
  c.problem = posterior_problem(o.posterior, c.targets_path);
  c.ps = abc_parameters(c.problem);
  check_abc_options(c.ps, AbcOptions{});
  c.seed = sim::scenario_from_json(c.problem.scenario, c.problem.source, c.problem.overrides, c.problem.base_dir)
               .study.seed;
  c.table = static_cast<std::size_t>(o.table);
  c.total = c.table + static_cast<std::size_t>(o.truths);
  return c;
}

// Everything a certificate's options name that its bytes depend on (not threads, out, resume or
// shard): what a shard's part carries, so that merge redoes the analysis from the same request.
template <typename Options, typename Visit> void visit_request(Options& o, Visit&& visit) {
  visit("scenario_file", o.posterior.scenario_file);
  visit("overrides", o.posterior.overrides);
  visit("targets_file", o.posterior.targets_file);
  visit("free", o.posterior.free);
  visit("priors_file", o.posterior.priors_file);
  visit("leave_out", o.posterior.leave_out);
  visit("truths", o.truths);
  visit("table", o.table);
  visit("accept", o.accept);
  visit("adjust", o.adjust);
}

// Everything the studies depend on: journals and parts of another problem are refused.
nlohmann::json studies_identity(const CertifyProblem& c, const CertifyOptions& o) {
  nlohmann::json identity = problem_fingerprint(c.problem);
  identity["command"] = "posterior --certify";
  identity["seed"] = c.seed;
  identity["table"] = o.table;
  identity["truths"] = o.truths;
  return identity;
}

// Block `block`'s text (its studies' unknowns and figures, each study's d + m numbers in turn)
// into the draws: the table's, then the truths'.
void add_block(Studies& out, const CertifyProblem& c, std::size_t block, const std::string& text) {
  const std::size_t d = c.ps.size(), m = c.problem.targets.size();
  const std::size_t first = block * studies_per_block, size = c.studies_in(block);
  const std::vector<double> values = parse_exact_numbers(text, size * (d + m));
  for (std::size_t u = 0; u < size; ++u) {
    Draws& draws = first + u < c.table ? out.table : out.truths;
    const auto study = values.begin() + static_cast<std::ptrdiff_t>(u * (d + m));
    draws.theta.insert(draws.theta.end(), study, study + static_cast<std::ptrdiff_t>(d));
    draws.figures.insert(draws.figures.end(), study + static_cast<std::ptrdiff_t>(d),
                         study + static_cast<std::ptrdiff_t>(d + m));
  }
}

// How the studies ended: all at hand, a shard written to its part file, or an MPI worker's share
// computed for rank 0.
enum class StudiesDone { all, part_written, worker };

StudiesDone simulate_studies(const CertifyProblem& c, const CertifyOptions& o, int threads,
                             const std::string& journal, const JobControl& control, Studies& out) {
  const std::size_t d = c.ps.size(), m = c.problem.targets.size();
  const std::vector<stats::BoundedPrior> priors = priors_of(c.ps);
  FarmWork work;
  work.units_in = [&](std::size_t block) { return c.studies_in(block); };
  work.compute = [&](std::size_t block, std::size_t unit) {
    const std::size_t i = block * studies_per_block + unit;
    const std::uint64_t replication =
        i < c.table ? table_replication + i : table_replication + truth_offset + (i - c.table);
    sim::Rng rng = sim::make_stream(c.seed, replication, 0, draw_round);
    std::vector<double> values = draw_prior(c.ps, priors, rng);
    const std::vector<double> figures = targets_per_replication(c.problem, values, c.seed, 1, replication).front();
    values.insert(values.end(), figures.begin(), figures.end());
    return exact_numbers_text(values);
  };
  work.assemble = [](std::size_t, std::vector<std::string>&& units) {
    std::string text;
    for (const auto& u : units)
      text += u;
    return text;
  };
  const bool sharded = !o.shard.empty();
  for (Draws* draws : {&out.table, &out.truths}) {
    const std::size_t n = draws == &out.table ? c.table : c.total - c.table;
    draws->theta.reserve(sharded ? 0 : n * d);
    draws->figures.reserve(sharded ? 0 : n * m);
  }
  // Each block read into the draws as it comes in order, and its text dropped: the table is
  // held once, as numbers. A shard keeps the texts for its part file instead.
  if (!sharded)
    work.in_order = [&](std::size_t block, const std::string& text) { add_block(out, c, block, text); };
  FarmOptions farm{studies_identity(c, o), c.blocks(), shard_option(o.shard, o.posterior.out_dir), journal,
                   o.posterior.resume, threads, "certificate"};
  if (sharded)
    farm.identity["request"] = certificate_request(o);
  farm.keep_texts = sharded;
  const FarmRun run = run_farm(farm, work, control);
  if (run.worker)
    return StudiesDone::worker;
  if (!run.complete)
    throw interrupted_run(run.kept, run.wanted, "blocks of studies", journal, o.posterior.out_dir);
  if (!sharded)
    return StudiesDone::all;
  write_part_file(o.posterior.out_dir, run.header, run.texts);
  return StudiesDone::part_written;
}

// One truth's posterior: its accept nearest table studies, per unknown the truth's rank among
// their values (ties, on an integer lattice, broken at random) and the reported quantiles.
struct TruthPosterior {
  double tolerance = 0;                  // the accept-th nearest distance
  std::vector<int> ranks;                // per unknown, in 0..accept
  std::vector<std::vector<double>> quantiles; // per unknown, at reported_quantiles
};

// Beaumont, Zhang & Balding (2002)'s local-linear regression adjustment of one unknown's draws:
// on the logit of its support (so the adjusted draws stay inside), regress the draws on their
// studies' scaled figures minus the truth's, weighted by the Epanechnikov kernel of the distance,
// and subtract the fitted slope times each study's offset. False (draws untouched) when the
// offsets do not span the figures' space.
bool regression_adjust(std::vector<double>& values, const std::vector<double>& weights,
                       const Eigen::MatrixXd& offsets, double lower, double upper) {
  const auto k = static_cast<Eigen::Index>(values.size());
  const double span = upper - lower;
  const auto logit = [&](double v) {
    const double u = std::clamp((v - lower) / span, 1e-9, 1 - 1e-9);
    return std::log(u / (1 - u));
  };
  Eigen::MatrixXd design(k, offsets.cols() + 1);
  Eigen::VectorXd target(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const double root = std::sqrt(weights[static_cast<std::size_t>(j)]);
    design(j, 0) = root;
    design.row(j).tail(offsets.cols()) = root * offsets.row(j);
    target(j) = root * logit(values[static_cast<std::size_t>(j)]);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < design.cols())
    return false;
  const Eigen::VectorXd slope = qr.solve(target).tail(offsets.cols());
  for (Eigen::Index j = 0; j < k; ++j) {
    const double x = logit(values[static_cast<std::size_t>(j)]) - offsets.row(j).dot(slope);
    values[static_cast<std::size_t>(j)] = lower + span / (1 + std::exp(-x));
  }
  return true;
}

TruthPosterior posterior_of_truth(const Draws& table, const Draws& truths, std::size_t truth,
                                  const std::vector<double>& scales, const std::vector<AbcParameter>& ps,
                                  int accept, bool adjust, std::uint64_t seed) {
  const std::size_t d = ps.size(), m = scales.size(), n = table.figures.size() / m;
  const double* s = truths.figures.data() + truth * m;
  std::vector<std::pair<double, std::size_t>> distance(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double* t = table.figures.data() + j * m;
    double sum = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const double r = (t[k] - s[k]) / scales[k];
      sum += r * r;
    }
    distance[j] = {sum, j}; // squared: the order is the same
  }
  const auto kept = static_cast<std::ptrdiff_t>(accept);
  // Ties in distance break by table index, so the set kept is one set whatever the threads.
  std::nth_element(distance.begin(), distance.begin() + kept - 1, distance.end());
  std::sort(distance.begin(), distance.begin() + kept);
  TruthPosterior p;
  p.tolerance = std::sqrt(distance[static_cast<std::size_t>(kept - 1)].first);
  const auto nearest = [&](std::ptrdiff_t a) { return distance[static_cast<std::size_t>(a)].second; };
  std::vector<double> weights(static_cast<std::size_t>(accept), 1.0);
  Eigen::MatrixXd offsets;
  if (adjust) {
    offsets.resize(kept, static_cast<Eigen::Index>(m));
    for (std::ptrdiff_t a = 0; a < kept; ++a) {
      const double* t = table.figures.data() + nearest(a) * m;
      for (std::size_t k = 0; k < m; ++k)
        offsets(a, static_cast<Eigen::Index>(k)) = (t[k] - s[k]) / scales[k];
      const double x = p.tolerance > 0 ? std::sqrt(distance[static_cast<std::size_t>(a)].first) / p.tolerance : 0.0;
      weights[static_cast<std::size_t>(a)] = std::max(0.0, 1 - x * x);
    }
  }
  // Every accepted study at the one largest distance (a tolerance of 0 among them) leaves the
  // kernel no weight anywhere: weigh them alike.
  if (std::accumulate(weights.begin(), weights.end(), 0.0) <= 0)
    std::fill(weights.begin(), weights.end(), 1.0);
  const double total_weight = std::accumulate(weights.begin(), weights.end(), 0.0);
  sim::Rng rng = sim::make_stream(seed, table_replication + truth_offset + truth, 1, draw_round);
  for (std::size_t k = 0; k < d; ++k) {
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(accept));
    for (std::ptrdiff_t a = 0; a < kept; ++a)
      values.push_back(table.theta[nearest(a) * d + k]);
    const double v = truths.theta[truth * d + k];
    const double u = boost::random::uniform_01<double>()(rng);
    std::vector<double> q;
    if (adjust && !ps[k].integer && regression_adjust(values, weights, offsets, ps[k].lower, ps[k].upper)) {
      // The truth's place in the weighted draws (a PIT value; ties share their weight at
      // random), binned into the accept + 1 ranks.
      double below = 0, equal = 0;
      for (std::size_t a = 0; a < values.size(); ++a) {
        if (values[a] < v)
          below += weights[a];
        else if (values[a] == v)
          equal += weights[a];
      }
      const double pit = (below + u * equal) / total_weight;
      p.ranks.push_back(std::min(accept, static_cast<int>(pit * (accept + 1))));
      for (double level : reported_quantiles)
        q.push_back(weighted_quantile(values, weights, level));
    } else {
      std::sort(values.begin(), values.end());
      const auto below = std::lower_bound(values.begin(), values.end(), v) - values.begin();
      const auto equal = std::upper_bound(values.begin(), values.end(), v) - values.begin() - below;
      const auto extra = std::min<std::ptrdiff_t>(equal, static_cast<std::ptrdiff_t>(u * static_cast<double>(equal + 1)));
      p.ranks.push_back(static_cast<int>(below + extra));
      for (double level : reported_quantiles)
        q.push_back(stats::sorted_quantile(values, level));
    }
    p.quantiles.push_back(std::move(q));
  }
  return p;
}

std::size_t quantile_index(double p) {
  for (std::size_t i = 0; i < std::size(reported_quantiles); ++i)
    if (std::abs(reported_quantiles[i] - p) < 1e-12)
      return i;
  throw std::logic_error("certificate: quantile " + format_number(p) + " not reported");
}

// The verdict on one unknown, in words. The simultaneous band is the test (one test for all the
// ranks, at 95 %); the coverage rows say which way a failure goes: intervals too narrow
// (overconfident), too wide (conservative), or shifted (the truth sits low or high).
struct Verdict {
  bool calibrated = false;
  std::string words;
};

Verdict verdict_of(const nlohmann::json& coverage, const stats::RankEcdf& e, double width_share) {
  const auto at = [&](double level) -> const nlohmann::json& {
    for (const auto& c : coverage)
      if (std::abs(c["level"].get<double>() - level) < 1e-12)
        return c;
    throw std::logic_error("certificate: no coverage row at " + format_number(level));
  };
  const auto holds = [&](const nlohmann::json& c) {
    return "the " + format_printf("%.0f", 100 * c["level"].get<double>()) + " % interval holds " +
           format_printf("%.1f", 100 * c["share"].get<double>()) + " % of truths (Wilson 95 %: " +
           format_printf("%.1f", 100 * c["low"].get<double>()) + "-" +
           format_printf("%.1f", 100 * c["high"].get<double>()) + ")";
  };
  // Any level whose Wilson interval excludes it says which way; else the band decides.
  std::string direction;
  for (double level : {0.9, 0.5, 0.8, 0.95}) {
    const auto& c = at(level);
    if (c["high"].get<double>() < level)
      direction = "overconfident (intervals too narrow): " + holds(c);
    else if (c["low"].get<double>() > level)
      direction = "conservative (intervals wider than needed; safe, not sharp): " + holds(c);
    if (!direction.empty())
      break;
  }
  const std::string band = e.inside ? "the ranks stay inside their simultaneous 95 % band"
                                    : "the ranks leave their simultaneous 95 % band";
  Verdict verdict;
  std::string& v = verdict.words;
  verdict.calibrated = direction.empty() && e.inside;
  if (!direction.empty())
    v = direction + "; " + band;
  else if (verdict.calibrated)
    v = "calibrated: " + band + " and every interval's coverage is within Wilson 95 % of its level; " + holds(at(0.9));
  else
    v = "miscalibrated: " + band + " although every interval's coverage is within Wilson 95 % of its level (the truth sits " +
        (e.mean_fraction < 0.5 ? "low" : "high") + " in its posterior: the posterior leans " +
        (e.mean_fraction < 0.5 ? "high" : "low") + ")";
  if (width_share > 0.8)
    v += "; barely informed by the figures (the 90 % interval keeps " + format_printf("%.0f", 100 * width_share) +
         " % of the prior's width), so calibration says little";
  return verdict;
}

void check_certify_options(const CertifyOptions& o) {
  if (o.truths < limits::certify.lo || o.truths > limits::certify.hi)
    throw OptionError("--certify: truths must be in " + std::to_string(limits::certify.lo) + ".." +
                      std::to_string(limits::certify.hi) + ", got " + std::to_string(o.truths));
  if (o.accept < 10)
    throw OptionError("--accept: at least 10 posterior draws per truth, got " + std::to_string(o.accept));
  if (o.table < 10 * static_cast<std::uint64_t>(o.accept) || o.table > streams::max_table)
    throw OptionError("--table: " + std::to_string(o.table) + " studies; expected 10 x --accept (" +
                      std::to_string(10 * o.accept) + ") to " + std::to_string(streams::max_table));
  if (!o.posterior.null_model.empty())
    throw OptionError("--certify: not with --null-model (the certificate is of one model's posterior)");
}

// ranks.csv: every truth's rank and reported quantiles per unknown, and its tolerance.
std::string ranks_csv(const std::vector<AbcParameter>& ps, const Draws& truths,
                      const std::vector<TruthPosterior>& posteriors) {
  const std::size_t d = ps.size();
  std::ostringstream ranks;
  ranks << "truth,path,value,rank";
  for (const char* q : reported_names)
    ranks << ',' << q;
  ranks << ",tolerance\n";
  for (std::size_t i = 0; i < posteriors.size(); ++i)
    for (std::size_t k = 0; k < d; ++k) {
      ranks << i + 1 << ',' << ps[k].name << ',' << format_number(truths.theta[i * d + k]) << ','
            << posteriors[i].ranks[k];
      for (double q : posteriors[i].quantiles[k])
        ranks << ',' << format_number(q);
      ranks << ',' << format_number(posteriors[i].tolerance) << '\n';
    }
  return ranks.str();
}

// One unknown's rank ECDF (its rows into ecdf), its coverage at each level (into coverage_csv),
// how much the figures narrow it, and the verdict on all three.
struct UnknownSummary {
  nlohmann::json json;
  bool calibrated = false;
};

UnknownSummary summarize_unknown(std::size_t k, const std::vector<AbcParameter>& ps, const Draws& truths,
                                 const std::vector<TruthPosterior>& posteriors, const stats::BoundedPrior& prior,
                                 int accept, std::ostream& ecdf, std::ostream& coverage_csv) {
  const std::size_t d = ps.size(), n_truths = posteriors.size();
  std::vector<int> rk;
  for (const auto& p : posteriors)
    rk.push_back(p.ranks[k]);
  const stats::RankEcdf e = stats::rank_ecdf(rk, accept);
  for (std::size_t z = 0; z < e.z.size(); ++z)
    ecdf << ps[k].name << ',' << format_number(e.z[z]) << ',' << format_number(e.difference[z]) << ','
         << format_number(e.lower[z]) << ',' << format_number(e.upper[z]) << '\n';
  nlohmann::json cover = nlohmann::json::array();
  for (double level : certify_levels) {
    const std::size_t lo = quantile_index((1 - level) / 2), hi = quantile_index((1 + level) / 2);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < n_truths; ++i) {
      const double v = truths.theta[i * d + k];
      inside += v >= posteriors[i].quantiles[k][lo] && v <= posteriors[i].quantiles[k][hi] ? 1 : 0;
    }
    const auto [low, high] = stats::wilson_interval(static_cast<double>(inside), static_cast<double>(n_truths));
    const double share = static_cast<double>(inside) / static_cast<double>(n_truths);
    cover.push_back({{"level", level}, {"inside", inside}, {"of", n_truths}, {"share", share},
                     {"low", low}, {"high", high}});
    coverage_csv << ps[k].name << ',' << format_number(level) << ',' << inside << ',' << n_truths << ','
                 << format_number(share) << ',' << format_number(low) << ',' << format_number(high) << '\n';
  }
  // How much the figures narrow the unknown: the posterior's 90 % width over the prior's.
  std::vector<double> widths;
  const double prior_width = prior.q95() - prior.q05();
  for (const auto& p : posteriors)
    widths.push_back((p.quantiles[k][quantile_index(0.95)] - p.quantiles[k][quantile_index(0.05)]) / prior_width);
  std::sort(widths.begin(), widths.end());
  const double width_share = stats::sorted_quantile(widths, 0.5);
  const Verdict verdict = verdict_of(cover, e, width_share);
  return {{{"path", ps[k].name},
           {"prior", prior.in_words()},
           {"coverage", cover},
           {"ranks_inside_band", e.inside},
           {"band_gamma", e.gamma},
           {"mean_rank_fraction", e.mean_fraction},
           {"width_share_90", width_share},
           {"verdict", verdict.words}},
          verdict.calibrated};
}

// certificate.json: how the certificate was made, its tolerances' spread, each unknown's summary
// and where its inputs came from.
nlohmann::json certificate_report(const CertifyOptions& o, const std::vector<TruthPosterior>& posteriors,
                                  nlohmann::json unknowns, bool all_calibrated, std::uint64_t seed,
                                  const CalibrationProblem& problem, const std::string& targets_path) {
  const std::size_t n_truths = posteriors.size();
  std::vector<double> tolerances;
  for (const auto& p : posteriors)
    tolerances.push_back(p.tolerance);
  std::sort(tolerances.begin(), tolerances.end());
  return {
      {"method",
       "simulation-based calibration (Talts et al. 2018) of rejection ABC on one reference table: each "
       "truth is a prior draw with one simulated study; its posterior is the --accept table studies "
       "nearest its figures in the posterior's distance; ranks against the uniform with the "
       "simultaneous 95 % ECDF band of Saeilynoja, Buerkner & Vehtari (2022); coverage of the central "
       "intervals with Wilson 95 % intervals" +
           std::string(o.adjust ? "; each truth's draws regression-adjusted (Beaumont, Zhang & Balding 2002: "
                                  "local-linear on the logit of the support, Epanechnikov weights) and "
                                  "ranked by their weighted share below the truth"
                                : "")},
      {"regression_adjusted", o.adjust},
      {"truths", n_truths},
      {"table", o.table},
      {"accept", o.accept},
      {"acceptance_rate", static_cast<double>(o.accept) / static_cast<double>(o.table)},
      {"tolerance", {{"q10", stats::sorted_quantile(tolerances, 0.1)},
                     {"median", stats::sorted_quantile(tolerances, 0.5)},
                     {"q90", stats::sorted_quantile(tolerances, 0.9)},
                     {"meaning", "each truth's accept-th nearest distance; an ABC posterior is the "
                                 "exact one only as this goes to 0: compare posterior.json's tolerance"}}},
      {"unknowns", unknowns},
      {"all_calibrated", all_calibrated},
      {"distance", "sqrt(sum(((simulated - truth's figure) / scale)^2)) over the targets; scales 1 pp per "
                   "percentage, 5 s for the mean time"},
      {"seed", seed},
      {"scenario_file", problem.source},
      {"targets_file", targets_path},
      {"priors_file", problem.priors_file},
      {"hrcsim", provenance()}};
}

} // namespace

namespace {

// Each truth's posterior from the table, and the certificate's report and tables.
CertifyRun certify_from(const CertifyOptions& o, const CertifyProblem& c, const Studies& studies, int threads) {
  const std::size_t d = c.ps.size(), n_truths = static_cast<std::size_t>(o.truths);
  std::vector<double> scales;
  for (const auto& t : c.problem.targets)
    scales.push_back(t.scale);
  std::vector<TruthPosterior> posteriors(n_truths);
  parallel_for(n_truths, threads, [&](std::size_t i) {
    posteriors[i] = posterior_of_truth(studies.table, studies.truths, i, scales, c.ps, o.accept, o.adjust, c.seed);
    return true;
  });
  CertifyRun run;
  std::ostringstream ecdf, coverage_csv;
  ecdf << "path,z,difference,lower,upper\n";
  coverage_csv << "path,level,inside,of,share,low,high\n";
  const std::vector<stats::BoundedPrior> priors = priors_of(c.ps);
  nlohmann::json unknowns = nlohmann::json::array();
  bool all_calibrated = true;
  for (std::size_t k = 0; k < d; ++k) {
    const UnknownSummary summary =
        summarize_unknown(k, c.ps, studies.truths, posteriors, priors[k], o.accept, ecdf, coverage_csv);
    all_calibrated = all_calibrated && summary.calibrated;
    unknowns.push_back(summary.json);
  }
  run.report = certificate_report(o, posteriors, std::move(unknowns), all_calibrated, c.seed, c.problem,
                                  c.targets_path);
  run.ranks_csv = ranks_csv(c.ps, studies.truths, posteriors);
  run.ecdf_csv = ecdf.str();
  run.coverage_csv = coverage_csv.str();
  return run;
}

} // namespace

nlohmann::json certificate_request(const CertifyOptions& o) {
  nlohmann::json request = nlohmann::json::object();
  visit_request(o, [&](const char* name, const auto& value) { request[name] = value; });
  return request;
}

std::vector<std::pair<std::string, std::string>> certificate_files(const CertifyRun& run) {
  return {{"ranks.csv", run.ranks_csv},
          {"ecdf.csv", run.ecdf_csv},
          {"coverage.csv", run.coverage_csv},
          {"certificate.json", run.report.dump(2) + "\n"}};
}

CertifyRun run_certificate(const CertifyOptions& o, const JobControl& control) {
  const CertifyProblem c = certify_problem(o);
  const std::string& out_dir = o.posterior.out_dir;
  const bool sharded = !o.shard.empty();
  // Made and checked before the table's minutes; removed again if interrupted while empty.
  std::optional<OutputFolder> out_folder;
  if (!out_dir.empty() && !sharded)
    out_folder.emplace(out_dir, "certificate.json");
  if (sharded) {
    shard_option(o.shard, out_dir); // K/N parsed, and the part file's path required
    check_writable(out_dir);
  }
  const int threads = thread_count(o.posterior.abc.threads);
  // Each finished block of studies is journalled beside the folder (or the part), so a stopped
  // run resumes.
  const std::string journal = out_dir.empty() ? "" : out_dir + (sharded ? ".journal" : ".certificate.journal");
  Studies studies;
  StudiesDone done = StudiesDone::all;
  try {
    done = simulate_studies(c, o, threads, journal, control, studies);
  } catch (const Interrupted&) {
    if (out_folder)
      out_folder->discard();
    throw;
  }
  CertifyRun run;
  run.worker = done == StudiesDone::worker;
  run.part = done == StudiesDone::part_written;
  if (done != StudiesDone::all) {
    if (run.part && !journal.empty())
      std::filesystem::remove(journal);
    return run;
  }
  run = certify_from(o, c, studies, threads);
  if (!out_dir.empty())
    for (const auto& [name, text] : certificate_files(run))
      write_file_atomically(out_dir + "/" + name, text);
  if (!journal.empty())
    std::filesystem::remove(journal);
  return run;
}

CertifyRun merge_certificate_parts(const std::vector<Part>& parts) {
  CertifyOptions o;
  const nlohmann::json& request = parts.front().header.identity.at("request");
  visit_request(o, [&](const char* name, auto& value) { request.at(name).get_to(value); });
  const CertifyProblem c = certify_problem(o);
  nlohmann::json identity = studies_identity(c, o);
  identity["request"] = request;
  if (parts.front().header.identity != identity || parts.front().header.points_total != c.blocks())
    throw PartError(parts.front().source + ": the scenario, targets or priors file is no longer the one the shards "
                                           "read (the certificate it names has another identity); run the shards again");
  const std::vector<std::string> texts = join_parts(parts);
  Studies studies;
  for (std::size_t block = 0; block < texts.size(); ++block)
    add_block(studies, c, block, texts[block]);
  return certify_from(o, c, studies, thread_count(0));
}

} // namespace hrcsim::lab
