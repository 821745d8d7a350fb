// `hrcsim scenario`: what a scenario resolves to, key by key, with where each value came from;
// `--keys`: every key with its unit, default, valid values and meaning (`--markdown`: the key
// tables of scenarios/README.md, which are generated from this output).
#include "app/context.hpp"
#include "app/scenario_options.hpp"
#include "lab/job.hpp"
#include "sim/scenario.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <memory>
#include <ostream>

namespace hrcsim::app {

namespace {

struct ScenarioCommandOptions {
  ScenarioOptions scenario;
  bool keys = false;
  bool markdown = false;
  bool json = false;
};

std::string group_of(const std::string& path) { return path.substr(0, path.find('.')); }

void print_markdown(std::ostream& out, const std::vector<sim::ScenarioKeyDoc>& docs) {
  std::string group;
  for (const auto& d : docs) {
    if (group_of(d.path) != group) {
      out << (group.empty() ? "" : "\n") << "### " << group_of(d.path) << "\n"
          << "| key | meaning | unit | default | valid | source |\n|---|---|---|---|---|---|\n";
      group = group_of(d.path);
    }
    out << "| `" << d.path << "` | " << d.meaning << " | " << d.unit << " | " << d.default_value
        << " | " << d.valid << " | " << d.source << " |\n";
  }
}

void print_keys(const ScenarioCommandOptions& o, Context& ctx) {
  const auto docs = sim::scenario_key_docs();
  if (o.json) {
    nlohmann::json keys = nlohmann::json::array();
    for (const auto& d : docs)
      keys.push_back({{"key", d.path}, {"unit", d.unit}, {"default", d.default_value},
                      {"valid", d.valid}, {"meaning", d.meaning}, {"source", d.source}});
    ctx.out << keys.dump(2) << '\n';
  } else if (o.markdown) {
    print_markdown(ctx.out, docs);
  } else {
    for (const auto& d : docs)
      ctx.out << d.path << " (" << (d.unit == "-" ? "no unit" : d.unit) << "; default "
              << d.default_value << "; valid " << d.valid << ")\n    " << d.meaning << "\n";
  }
}

void print_resolved(const ScenarioCommandOptions& o, Context& ctx) {
  const std::string file = o.scenario.file();
  const auto keys =
      sim::resolve_with_origins(file, o.scenario.overrides(), lab::default_scenario_base());
  const sim::Scenario scenario = o.scenario.load(ctx.err); // its base and warnings
  if (o.json) {
    nlohmann::json out = {{"scenario_file", scenario.source}, {"scenario_base", scenario.base}};
    for (const auto& k : keys)
      out["keys"].push_back({{"key", k.path}, {"value", k.value}, {"from", k.origin}});
    ctx.out << out.dump(2) << '\n';
    return;
  }
  ctx.out << "scenario " << scenario.source << "\nbase: " << scenario.base << "\n\n";
  std::size_t key_width = 3, value_width = 5;
  for (const auto& k : keys) {
    key_width = std::max(key_width, k.path.size());
    value_width = std::max(value_width, k.value.dump().size());
  }
  const auto row = [&](const std::string& key, const std::string& value, const std::string& from) {
    ctx.out << key << std::string(key_width + 2 - key.size(), ' ') << value
            << std::string(value_width + 2 - std::min(value.size(), value_width), ' ') << from << '\n';
  };
  row("key", "value", "from");
  for (const auto& k : keys)
    row(k.path, k.value.dump(), k.origin);
}

} // namespace

void add_scenario_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<ScenarioCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scenario", "Print the resolved scenario, each key with where its value came from");
  cmd->footer("Examples:\n  hrcsim scenario --scenario my.json --set timing.interval=60\n"
              "  hrcsim scenario --keys\n"
              "Columns: key, value, from (the file that set it, --set, default or derived).");
  options->scenario.add_to(*cmd);
  cmd->add_flag("--keys", options->keys,
                "List every key with its unit, default, valid values and meaning instead");
  cmd->add_flag("--markdown", options->markdown,
                "With --keys: the key tables of scenarios/README.md (generated from this)");
  cmd->add_flag("--json", options->json, "JSON instead of text");
  cmd->callback([options, &ctx] {
    if (options->keys)
      print_keys(*options, ctx);
    else
      print_resolved(*options, ctx);
  });
}

} // namespace hrcsim::app
