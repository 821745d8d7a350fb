#include "lab/particles.hpp"

#include "common/format.hpp"
#include "lab/calibration.hpp"
#include "sim/random.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hrcsim::lab {

namespace {
// Draws from a posterior use streams apart from the studies' (rounds 0..R) and the sampler's.
constexpr std::uint64_t posterior_draw_round = (std::uint64_t{1} << 62) + 1;
} // namespace

ParticleSet read_particles(const std::string& path, const Scenario& scenario) {
  const stats::CsvFile csv = stats::read_csv(path);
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
  return set;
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
