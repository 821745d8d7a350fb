// `hrcsim srange`: the studentized range distribution as a calculator (cdf and upper tail,
// quantile, or a table of critical values), replacing printed Tukey tables and ptukey/qtukey.
#include "app/context.hpp"
#include "common/format.hpp"
#include "app/validators.hpp"

#include "stats/error.hpp"
#include "stats/studentized_range.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

namespace hrcsim::app {

namespace {

struct SrangeOptions {
  std::optional<double> q;
  std::optional<double> p;
  double k = 0;
  std::string df_text;
  bool table = false;
  double alpha = 0.05;
  bool json = false;
};

double parse_df(const std::string& text) {
  if (text == "inf" || text == "Inf" || text == "infinity")
    return std::numeric_limits<double>::infinity();
  std::size_t used = 0;
  double df = 0;
  try {
    df = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(df > 0))
    throw stats::DataError("--df: expected a number > 0 or inf, got " + text);
  return df;
}

// Critical values q(1 - alpha; k, df) for k = 2..20 and the df rows of the classic tables.
void print_table(const SrangeOptions& o, Context& ctx) {
  const std::vector<double> dfs = stats::classic_table_dfs();
  const int k_min = 2, k_max = 20;
  const auto values = stats::critical_values(o.alpha, k_min, k_max, dfs);
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t r = 0; r < dfs.size(); ++r)
      for (int k = k_min; k <= k_max; ++k)
        rows.push_back({{"k", k},
                        {"df", std::isinf(dfs[r]) ? nlohmann::json("inf") : nlohmann::json(dfs[r])},
                        {"q", values[static_cast<std::size_t>(k - k_min)][r]}});
    ctx.out << nlohmann::json{{"alpha", o.alpha}, {"critical_values", rows}}.dump(2) << '\n';
    return;
  }
  ctx.out << "Studentized range critical values q(" << 1 - o.alpha << "; k, df)\n";
  char cell[32];
  ctx.out << "   df";
  for (int k = k_min; k <= k_max; ++k) {
    std::snprintf(cell, sizeof cell, " %7d", k);
    ctx.out << cell;
  }
  ctx.out << '\n';
  for (std::size_t r = 0; r < dfs.size(); ++r) {
    std::snprintf(cell, sizeof cell, "%5s", std::isinf(dfs[r]) ? "inf" : format_number(dfs[r]).c_str());
    ctx.out << cell;
    for (int k = k_min; k <= k_max; ++k) {
      std::snprintf(cell, sizeof cell, " %7.3f", values[static_cast<std::size_t>(k - k_min)][r]);
      ctx.out << cell;
    }
    ctx.out << '\n';
  }
}

void srange(const SrangeOptions& o, Context& ctx) {
  const int modes = (o.q ? 1 : 0) + (o.p ? 1 : 0) + (o.table ? 1 : 0);
  if (modes != 1)
    throw stats::DataError("srange: give exactly one of --q, --p or --table");
  if (o.table)
    return print_table(o, ctx);
  if (o.k < 2)
    throw stats::DataError("--k: expected the number of means, >= 2");
  if (o.df_text.empty())
    throw stats::DataError("--df: required with --q or --p (a number > 0 or inf)");
  const double df = parse_df(o.df_text);
  const stats::StudentizedRange dist(o.k, df);
  const nlohmann::json df_json = std::isinf(df) ? nlohmann::json("inf") : nlohmann::json(df);
  if (o.q) {
    if (std::isnan(*o.q))
      throw stats::DataError("--q: expected a number, got NaN");
    const double c = stats::cdf(dist, *o.q), s = stats::sf(dist, *o.q);
    if (o.json)
      ctx.out << nlohmann::json{{"q", *o.q}, {"k", o.k}, {"df", df_json}, {"cdf", c}, {"sf", s}}.dump()
              << '\n';
    else
      ctx.out << "P(Q <= " << format_number(*o.q) << "; k=" << format_number(o.k)
              << ", df=" << o.df_text << ") = " << format_number(c) << "\nP(Q > "
              << format_number(*o.q) << ") = " << format_number(s) << '\n';
    return;
  }
  if (!(*o.p >= 0 && *o.p <= 1))
    throw stats::DataError("--p: expected a probability in [0, 1], got " + format_number(*o.p));
  const double q = stats::quantile(dist, *o.p);
  if (o.json)
    ctx.out << nlohmann::json{{"p", *o.p}, {"k", o.k}, {"df", df_json}, {"quantile", q}}.dump() << '\n';
  else
    ctx.out << "q such that P(Q <= q; k=" << format_number(o.k) << ", df=" << o.df_text
            << ") = " << format_number(*o.p) << ": " << format_number(q) << '\n';
}

} // namespace

void add_srange_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<SrangeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "srange", "Studentized range distribution: cdf and upper tail, quantile, critical values");
  cmd->footer("Examples:\n  hrcsim srange --q 3.5 --k 3 --df 20\n  hrcsim srange --p 0.95 --k 3 --df inf --json\n  hrcsim srange --table --alpha 0.01");
  cmd->add_option("--q", o->q, "Evaluate P(Q <= q) and P(Q > q)");
  cmd->add_option("--p", o->p, "Find the quantile with P(Q <= q) = p");
  cmd->add_option("--k", o->k, "Number of means (a whole number >= 2)")->check(integer_at_least(2));
  cmd->add_option("--df", o->df_text, "Error degrees of freedom (> 0, or inf)");
  cmd->add_flag("--table", o->table, "Print critical values for k = 2..20 and the usual df");
  cmd->add_option("--alpha", o->alpha, "Upper-tail probability for --table")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o, &ctx] { srange(*o, ctx); });
}

} // namespace hrcsim::app
