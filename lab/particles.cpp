#include "lab/particles.hpp"

#include "common/format.hpp"
#include "common/sha256.hpp"
#include "common/text_file.hpp"
#include "lab/abc.hpp"
#include "lab/calibration.hpp"
#include "lab/job.hpp"
#include "lab/posterior_verdict.hpp"
#include "lab/streams.hpp"
#include "sim/random.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>

namespace hrcsim::lab {

namespace {
// Draws from a posterior take a side round apart from the studies' and the sampler's.
constexpr std::uint64_t posterior_draw_round = streams::posterior_draw_round;

// The verdict of the posterior.json beside particles.csv, checked to be of these particles; or
// the weights' own when there is no such file (or it predates diagnostics).
void judge(ParticleSet& set, const std::string& bytes) {
  PosteriorProvenance& p = set.provenance;
  p.file = set.source;
  p.sha256 = sha256_hex(bytes);
  p.particles = set.weights.size();
  p.ess = effective_sample_size(set.weights);
  const std::string summary_path =
      (std::filesystem::path(set.source).parent_path() / "posterior.json").string();
  std::error_code ec;
  if (std::filesystem::is_regular_file(summary_path, ec)) {
    std::string problem;
    const auto text = read_text_file(summary_path, "posterior summary", problem);
    if (!text)
      throw stats::DataError(summary_path + ": " + problem);
    nlohmann::json summary;
    try {
      summary = nlohmann::json::parse(*text);
    } catch (const nlohmann::json::parse_error& e) {
      throw stats::DataError(summary_path + ": not JSON (" + std::string(e.what()) + ")");
    }
    if (summary.is_object() && summary.contains("diagnostics")) {
      const nlohmann::json& d = summary["diagnostics"];
      try {
        const auto particles = d.at("particles").get<std::size_t>();
        const double ess = d.at("ess").get<double>();
        // The sampler's ESS is of these weights to rounding (format_number keeps 15 digits).
        if (particles != p.particles || std::abs(ess - p.ess) > 1e-6 * p.ess)
          throw stats::DataError(summary_path + " describes other particles than " + set.source + " (" +
                                 std::to_string(particles) + " particles, ESS " + format_rounded(ess, 6) +
                                 "; the file has " + std::to_string(p.particles) + ", ESS " +
                                 format_rounded(p.ess, 6) + "): write both with one hrcsim posterior --out");
        p.converged = d.at("converged").get<bool>();
        p.reasons = d.at("reasons").get<std::vector<std::string>>();
        p.final_tolerance = d.at("final_tolerance").is_null() ? std::numeric_limits<double>::infinity()
                                                              : d.at("final_tolerance").get<double>();
      } catch (const nlohmann::json::exception& e) {
        throw stats::DataError(summary_path + ": diagnostics: expected hrcsim posterior's fields (" +
                               std::string(e.what()) + ")");
      }
      p.judged_from = "posterior.json";
      return;
    }
  }
  const PosteriorVerdict v = judge_weights(set.weights);
  p.converged = v.converged;
  p.reasons = v.reasons;
  p.final_tolerance = std::numeric_limits<double>::quiet_NaN();
  p.judged_from = "weights only";
}
} // namespace

nlohmann::json PosteriorProvenance::to_json(std::size_t draws) const {
  return {{"file", file},
          {"sha256", sha256},
          {"particles", particles},
          {"ess", ess},
          {"final_tolerance", std::isfinite(final_tolerance) ? nlohmann::json(final_tolerance) : nlohmann::json(nullptr)},
          {"converged", converged},
          {"reasons", reasons},
          {"judged_from", judged_from},
          {"draws", draws}};
}

std::string PosteriorProvenance::in_words(std::size_t draws) const {
  std::string s = "posterior " + file + " (sha256 " + sha256.substr(0, 12) + "), " +
                  std::to_string(particles) + " particles, ESS " + format_rounded(ess, 4);
  if (std::isfinite(final_tolerance))
    s += ", final tolerance " + format_rounded(final_tolerance, 4);
  if (converged) {
    s += ", converged";
  } else {
    s += ", NOT converged (" + reasons_text(reasons) + ")";
  }
  if (judged_from != "posterior.json")
    s += " [judged from the weights only: no posterior.json beside it]";
  return s + "; " + std::to_string(draws) + " draws";
}

void require_converged(const ParticleSet& set, bool allow_unconverged) {
  const PosteriorProvenance& p = set.provenance;
  if (p.converged || allow_unconverged)
    return;
  throw OptionError(p.file + ": the posterior did not converge (" + reasons_text(p.reasons) +
                    (p.judged_from == "posterior.json" ? "" : "; judged from the weights only") +
                    "): rerun hrcsim posterior with a larger --max-simulations, or pass "
                    "--allow-unconverged to use it anyway");
}

ParticleSet read_particles(const std::string& path, const Scenario& scenario) {
  std::string problem;
  const std::optional<std::string> bytes = read_text_file(path, "particles file", problem);
  if (!bytes)
    throw stats::DataError(path + ": " + problem);
  const stats::CsvFile csv = stats::parse_csv(*bytes, path);
  ParticleSet set;
  set.source = path;
  const auto column = [&](const std::string& name) -> std::ptrdiff_t {
    const auto it = std::find(csv.header.begin(), csv.header.end(), name);
    return it == csv.header.end() ? -1 : it - csv.header.begin();
  };
  const std::ptrdiff_t weight = column("weight"), distance = column("distance");
  if (weight < 0 || distance < 0)
    throw stats::DataError(path + ": expected the columns of hrcsim posterior's particles.csv "
                           "(the free paths, then weight and distance); '" +
                           std::string(weight < 0 ? "weight" : "distance") + "' is missing");
  std::vector<std::size_t> parameter_columns;
  for (std::size_t c = 0; c < csv.header.size(); ++c)
    // `model` (posterior --compare-models) names each particle's model; its fixed value is
    // already in the parameter columns, so the draws are the model-averaged posterior.
    if (static_cast<std::ptrdiff_t>(c) != weight && static_cast<std::ptrdiff_t>(c) != distance &&
        csv.header[c] != "model") {
      const std::string& name = csv.header[c];
      const nlohmann::json* value = name.empty() ? nullptr : sim::numeric_value(scenario, name);
      if (!value)
        throw ScenarioError(path + ": column '" + name + "' is not a numeric value of the scenario " +
                            scenario.source + " (particles of another scenario?)");
      set.paths.push_back(name);
      set.integer.push_back(value->is_number_integer());
      parameter_columns.push_back(c);
    }
  if (set.paths.empty())
    throw stats::DataError(path + ": no parameter column before weight and distance");
  if (csv.rows.empty())
    throw stats::DataError(path + ": no particles");
  const auto number = [&](std::size_t row, std::size_t c) {
    const std::string text(csv.rows[row][c]);
    std::size_t used = 0;
    double x = std::numeric_limits<double>::quiet_NaN();
    try {
      x = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || text.empty() || !std::isfinite(x))
      throw stats::DataError(path + ":" + std::to_string(csv.lines[row]) + ": column '" + csv.header[c] +
                             "': expected a finite number, got '" + text + "'");
    return x;
  };
  double total = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    std::vector<double> v;
    for (std::size_t c : parameter_columns)
      v.push_back(number(r, c));
    const double w = number(r, static_cast<std::size_t>(weight));
    if (w < 0)
      throw stats::DataError(path + ":" + std::to_string(csv.lines[r]) + ": weight " + format_number(w) +
                             " is negative");
    set.values.push_back(v);
    set.weights.push_back(w);
    total += w;
  }
  if (!(total > 0))
    throw stats::DataError(path + ": every weight is zero");
  for (double& w : set.weights)
    w /= total;
  judge(set, *bytes);
  return set;
}

void refuse_overridden_draws(const ParticleSet& set, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const std::string path = o.substr(0, o.find('='));
    if (std::find(set.paths.begin(), set.paths.end(), path) != set.paths.end())
      throw OptionError("--set " + o + " conflicts with --posterior " + set.source + ", which draws " +
                        path + ": drop the --set, or make a posterior with " + path + " fixed");
  }
}

std::vector<std::string> overrides_of_draws(const ParticleSet& set, const std::vector<std::string>& overrides) {
  std::vector<std::string> out;
  for (const auto& o : overrides)
    if (std::find(set.paths.begin(), set.paths.end(), o.substr(0, o.find('='))) != set.paths.end())
      out.push_back(o);
  return out;
}

std::string shipped_posterior_file() { return shipped_file("data/posterior/particles.csv"); }

std::string answer_posterior_file(const std::string& posterior, bool point, const std::string& scenario_file) {
  if (!posterior.empty())
    return posterior;
  return !point && is_shipped_paper_scenario(scenario_file) ? shipped_posterior_file() : std::string();
}

AnswerPosterior answer_posterior(const std::string& posterior, bool point, const std::string& scenario_file,
                                 const Scenario& scenario, const std::vector<std::string>& overrides,
                                 bool allow_unconverged) {
  if (point && !posterior.empty())
    throw OptionError("--point and --posterior both given: --point answers at the scenario's values, "
                      "--posterior over the posterior's draws; give one");
  const std::string file = answer_posterior_file(posterior, point, scenario_file);
  const bool by_default = posterior.empty() && !file.empty();
  AnswerPosterior out;
  if (file.empty())
    return out;
  auto particles = std::make_shared<const ParticleSet>(read_particles(file, scenario));
  if (by_default)
    out.held_overrides = overrides_of_draws(*particles, overrides);
  else
    refuse_overridden_draws(*particles, overrides);
  require_converged(*particles, allow_unconverged);
  out.particles = std::move(particles);
  return out;
}

ParticleSet without_held_paths(const ParticleSet& set, const std::vector<std::string>& held) {
  std::vector<bool> keep(set.paths.size(), true);
  for (const auto& h : held)
    for (std::size_t k = 0; k < set.paths.size(); ++k)
      if (set.paths[k] == h.substr(0, h.find('=')))
        keep[k] = false;
  ParticleSet out = set;
  out.paths.clear();
  out.integer.clear();
  for (std::size_t k = 0; k < set.paths.size(); ++k)
    if (keep[k]) {
      out.paths.push_back(set.paths[k]);
      out.integer.push_back(set.integer[k]);
    }
  for (std::size_t i = 0; i < set.values.size(); ++i) {
    out.values[i].clear();
    for (std::size_t k = 0; k < set.paths.size(); ++k)
      if (keep[k])
        out.values[i].push_back(set.values[i][k]);
  }
  return out;
}

std::vector<std::string> held_draws(const ParticleSet& set, const std::vector<std::string>& held) {
  std::vector<std::string> out;
  for (const auto& path : held)
    if (std::find(set.paths.begin(), set.paths.end(), path) != set.paths.end())
      out.push_back(path);
  return out;
}

std::vector<std::string> draw_overrides(const ParticleSet& set, std::uint64_t seed, std::uint64_t draw) {
  sim::Rng rng = sim::make_stream(seed, draw, 0, posterior_draw_round);
  const double u = boost::random::uniform_01<double>()(rng);
  double cumulative = 0;
  std::size_t chosen = set.weights.size() - 1;
  for (std::size_t i = 0; i < set.weights.size(); ++i) {
    cumulative += set.weights[i];
    if (u < cumulative) {
      chosen = i;
      break;
    }
  }
  std::vector<std::string> overrides;
  for (std::size_t k = 0; k < set.paths.size(); ++k)
    overrides.push_back(value_override(set.paths[k], set.values[chosen][k], set.integer[k]));
  return overrides;
}

} // namespace hrcsim::lab
