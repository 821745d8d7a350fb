#include "sim/scenario.hpp"

#include "common/format.hpp"
#include "common/suggest.hpp"
#include "common/text_file.hpp"
#include "common/utf8.hpp"
#include "sim/detail/key_prose.hpp"
#include "sim/error.hpp"
#include "sim/json_text.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

namespace hrcsim::sim {

using nlohmann::json;
using hrcsim::nearest;

std::string_view to_string(Model model) {
  switch (model) {
  case Model::timing:
    return "timing";
  case Model::sensor:
    return "sensor";
  case Model::adaptive:
    return "adaptive";
  }
  return "?";
}

std::optional<Model> parse_model(std::string_view name) {
  if (name == "timing")
    return Model::timing;
  if (name == "sensor")
    return Model::sensor;
  if (name == "adaptive")
    return Model::adaptive;
  return std::nullopt;
}

double population_mean_cube_s(const PopulationParams& p) {
  return p.cube_median_s * std::sqrt(1.0 + p.cube_cv * p.cube_cv) *
         std::sqrt(1.0 + p.subject_cv * p.subject_cv);
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// One entry of the scenario schema: where the value lives, what it may be, where it goes.
// The table below is the single source of truth for validation, defaults and key suggestions;
// scenarios/README.md documents the same keys (a test checks that none is missing there).
struct Field {
  enum class Kind { number, integer, string, models };
  std::string path;
  Kind kind;
  double min;      // inclusive lower bound (numbers, integers)
  double max;      // inclusive upper bound
  bool min_open;   // true: the value must be > min
  std::vector<std::string> choices; // for strings
  bool optional;   // may be absent and has no default (resolved later)
  std::function<void(Scenario&, const json&)> apply;
  std::function<json(const Scenario&)> read; // the value in force, for the resolved document
};

std::string describe(const Field& f) {
  switch (f.kind) {
  case Field::Kind::number:
  case Field::Kind::integer: {
    std::ostringstream s;
    s << (f.kind == Field::Kind::integer ? "an integer" : "a number");
    if (f.max == inf)
      s << (f.min_open ? " > " : " >= ") << f.min;
    else
      s << " in " << (f.min_open ? "(" : "[") << f.min << ", " << f.max << "]";
    return s.str();
  }
  case Field::Kind::string: {
    std::string s = "one of";
    for (const auto& c : f.choices)
      s += " \"" + c + "\"";
    return s;
  }
  case Field::Kind::models:
    return "a non-empty list of distinct models from \"timing\", \"sensor\", \"adaptive\"";
  }
  return "?";
}

template <class T> std::function<void(Scenario&, const json&)> set_number(T Scenario::*group,
                                                                         double T::*member) {
  return [group, member](Scenario& s, const json& v) { (s.*group).*member = v.get<double>(); };
}
template <class T> std::function<json(const Scenario&)> get_number(T Scenario::*group,
                                                                   double T::*member) {
  return [group, member](const Scenario& s) { return json((s.*group).*member); };
}
template <class T> std::function<void(Scenario&, const json&)> set_int(T Scenario::*group,
                                                                      int T::*member) {
  return [group, member](Scenario& s, const json& v) { (s.*group).*member = v.get<int>(); };
}
template <class T> std::function<json(const Scenario&)> get_int(T Scenario::*group,
                                                                int T::*member) {
  return [group, member](const Scenario& s) { return json((s.*group).*member); };
}

Field number(std::string path, double min, bool min_open, double max,
             std::function<void(Scenario&, const json&)> apply,
             std::function<json(const Scenario&)> get) {
  return Field{std::move(path), Field::Kind::number, min, max, min_open, {}, false,
               std::move(apply), std::move(get)};
}
Field positive(std::string path, std::function<void(Scenario&, const json&)> apply,
               std::function<json(const Scenario&)> get) {
  return number(std::move(path), 0, true, inf, std::move(apply), std::move(get));
}
Field non_negative(std::string path, std::function<void(Scenario&, const json&)> apply,
                   std::function<json(const Scenario&)> get) {
  return number(std::move(path), 0, false, inf, std::move(apply), std::move(get));
}
Field fraction(std::string path, std::function<void(Scenario&, const json&)> apply,
               std::function<json(const Scenario&)> get) {
  return number(std::move(path), 0, false, 1, std::move(apply), std::move(get));
}
Field integer(std::string path, double min, double max,
              std::function<void(Scenario&, const json&)> apply,
              std::function<json(const Scenario&)> get) {
  return Field{std::move(path), Field::Kind::integer, min, max, false, {}, false,
               std::move(apply), std::move(get)};
}

#define NUM(group, member) set_number(&Scenario::group, &decltype(Scenario::group)::member), \
                           get_number(&Scenario::group, &decltype(Scenario::group)::member)
#define INT(group, member) set_int(&Scenario::group, &decltype(Scenario::group)::member), \
                           get_int(&Scenario::group, &decltype(Scenario::group)::member)

// The Adaptive model's keys: the six prediction weights, the online correction, the population
// mean it starts from and its lead.
void add_adaptive_fields(std::vector<Field>& f) {
  auto weight = [&f](const char* name, double AdaptiveWeights::*member) {
    f.push_back(non_negative(
        std::string("adaptive.weights.") + name,
        [member](Scenario& s, const json& v) { s.adaptive.weights.*member = v.get<double>(); },
        [member](const Scenario& s) { return json(s.adaptive.weights.*member); }));
  };
  weight("alpha", &AdaptiveWeights::alpha);
  weight("beta", &AdaptiveWeights::beta);
  weight("gamma", &AdaptiveWeights::gamma);
  weight("delta", &AdaptiveWeights::delta);
  weight("epsilon", &AdaptiveWeights::epsilon);
  weight("theta", &AdaptiveWeights::theta);
  auto correction = [&f](const char* name, double AdaptiveCorrection::*member, double max) {
    f.push_back(number(
        std::string("adaptive.correction.") + name, 0, false, max,
        [member](Scenario& s, const json& v) {
          s.adaptive.correction.*member = v.get<double>();
        },
        [member](const Scenario& s) { return json(s.adaptive.correction.*member); }));
  };
  correction("small_error", &AdaptiveCorrection::small_error, inf);
  correction("large_error", &AdaptiveCorrection::large_error, inf);
  correction("rate_medium", &AdaptiveCorrection::rate_medium, 1);
  correction("rate_large", &AdaptiveCorrection::rate_large, 1);
  Field mean = positive("adaptive.population_mean_s", NUM(adaptive, population_mean_s));
  mean.optional = true;
  f.push_back(std::move(mean));
  f.push_back(non_negative("adaptive.lead_s", NUM(adaptive, lead_s)));
}

const std::vector<Field>& schema() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    f.push_back(integer("study.subjects", 1, 1e6, INT(study, subjects)));
    f.push_back(Field{"study.seed", Field::Kind::integer, 0, 18446744073709551615.0, false, {},
                      false,
                      [](Scenario& s, const json& v) { s.study.seed = v.get<std::uint64_t>(); },
                      [](const Scenario& s) { return json(s.study.seed); }});
    f.push_back(Field{"study.models", Field::Kind::models, 0, 0, false, {}, false,
                      [](Scenario& s, const json& v) {
                        s.study.models.clear();
                        for (const auto& m : v)
                          s.study.models.push_back(*parse_model(m.get<std::string>()));
                      },
                      [](const Scenario& s) {
                        json a = json::array();
                        for (Model m : s.study.models)
                          a.push_back(std::string(to_string(m)));
                        return a;
                      }});
    f.push_back(Field{"study.order", Field::Kind::string, 0, 0, false, {"random", "latin"}, false,
                      [](Scenario& s, const json& v) {
                        s.study.order = v.get<std::string>() == "latin" ? ModelOrder::latin : ModelOrder::random;
                      },
                      [](const Scenario& s) { return json(s.study.order == ModelOrder::latin ? "latin" : "random"); }});
    f.push_back(integer("task.cycles", 1, 1000, INT(task, cycles)));
    f.push_back(integer("task.cubes_per_cycle", 1, 10000, INT(task, cubes_per_cycle)));
    f.push_back(positive("population.cube_median_s", NUM(population, cube_median_s)));
    f.push_back(number("population.cube_cv", 0, false, 5, NUM(population, cube_cv)));
    f.push_back(number("population.subject_cv", 0, false, 5, NUM(population, subject_cv)));
    f.push_back(number("population.learning_exponent", 0, false, 2,
                       NUM(population, learning_exponent)));
    f.push_back(positive("human.take_s", NUM(human, take_s)));
    f.push_back(positive("human.attach_s", NUM(human, attach_s)));
    f.push_back(fraction("human.pick_fraction", NUM(human, pick_fraction)));
    f.push_back(number("human.proximity_slowdown", 0, false, 5, NUM(human, proximity_slowdown)));
    f.push_back(positive("robot.deliver_s", NUM(robot, deliver_s)));
    f.push_back(positive("robot.return_s", NUM(robot, return_s)));
    f.push_back(positive("robot.secondary_chunk_s", NUM(robot, secondary_chunk_s)));
    f.push_back(positive("timing.interval", NUM(timing, interval_s)));
    f.push_back(Field{"timing.anchor", Field::Kind::string, 0, 0, false,
                      {"task_start", "handover"}, false,
                      [](Scenario& s, const json& v) {
                        s.timing.anchor = v.get<std::string>() == "handover"
                                              ? TimingAnchor::handover
                                              : TimingAnchor::task_start;
                      },
                      [](const Scenario& s) {
                        return json(s.timing.anchor == TimingAnchor::handover ? "handover"
                                                                              : "task_start");
                      }});
    f.push_back(integer("sensor.trigger_pick", 1, 10000, INT(sensor, trigger_pick)));
    add_adaptive_fields(f);
    f.push_back(Field{"limits.max_events_per_round", Field::Kind::integer, 100, 1e15, false, {},
                      false,
                      [](Scenario& s, const json& v) {
                        s.limits.max_events_per_round = v.get<std::uint64_t>();
                      },
                      [](const Scenario& s) { return json(s.limits.max_events_per_round); }});
    f.push_back(positive("limits.horizon_s", NUM(limits, horizon_s)));
    return f;
  }();
  return fields;
}
#undef NUM
#undef INT

const Field* find_field(const std::string& path) {
  for (const auto& f : schema())
    if (f.path == path)
      return &f;
  return nullptr;
}

bool is_group(const std::string& path) {
  for (const auto& f : schema())
    if (f.path.size() > path.size() && f.path.compare(0, path.size(), path) == 0 &&
        f.path[path.size()] == '.')
      return true;
  return false;
}

std::string short_value(const json& v) {
  std::string s = v.dump();
  if (s.size() > 40)
    s = s.substr(0, 37) + "...";
  return s;
}

[[noreturn]] void fail(const std::string& source, const std::string& path,
                       const std::string& what) {
  throw ScenarioError(source + ": " + path + ": " + what);
}

// The key a misspelt dotted path most likely meant: a near spelling; else the one key that
// extends it ("sensor.trigger" -> "sensor.trigger_pick"); else, in the same group, a key with the
// same last name ("adaptive.alpha" -> "adaptive.weights.alpha") or the group's only key.
std::optional<std::string> nearest_key(const std::string& path, const std::vector<std::string>& keys) {
  if (auto best = nearest(path, keys))
    return best;
  std::vector<std::string> extending, same_leaf, in_group;
  const std::string group = path.substr(0, path.find('.'));
  const std::string leaf = path.substr(path.rfind('.') + 1);
  for (const auto& k : keys) {
    if (k.rfind(path, 0) == 0)
      extending.push_back(k);
    if (k.rfind(group + ".", 0) != 0)
      continue;
    in_group.push_back(k);
    if (k.substr(k.rfind('.') + 1) == leaf)
      same_leaf.push_back(k);
  }
  for (const auto* found : {&extending, &same_leaf, &in_group})
    if (found->size() == 1)
      return found->front();
  return std::nullopt;
}

std::string unknown_key_message(const std::string& path) {
  std::vector<std::string> candidates = scenario_key_paths();
  candidates.push_back("include");
  candidates.push_back("base");
  std::string msg = "unknown key";
  if (auto best = nearest_key(path, candidates))
    msg += " (did you mean '" + *best + "'?)";
  return msg;
}

// Rejects keys the schema does not know, recursively; `prefix` is the dotted path of `node`.
void check_keys(const json& node, const std::string& prefix, const std::string& source) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (prefix.empty() && (it.key() == "include" || it.key() == "base"))
      continue;
    if (find_field(path))
      continue;
    if (is_group(path)) {
      if (!it->is_object())
        fail(source, path, "expected an object, got " + short_value(*it));
      check_keys(*it, path, source);
      continue;
    }
    fail(source, path, unknown_key_message(path));
  }
}

json::json_pointer pointer_to(std::string dotted) {
  for (auto& ch : dotted)
    if (ch == '.')
      ch = '/';
  return json::json_pointer("/" + dotted);
}

const json* lookup(const json& doc, const std::string& path) {
  const auto pointer = pointer_to(path);
  return doc.contains(pointer) ? &doc.at(pointer) : nullptr;
}

void check_value(const Field& f, const json& v, const std::string& source) {
  const std::string expected = "expected " + describe(f) + ", got " + short_value(v);
  switch (f.kind) {
  case Field::Kind::number: {
    if (!v.is_number())
      fail(source, f.path, expected);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < f.min || (f.min_open && x == f.min) || x > f.max)
      fail(source, f.path, expected);
    return;
  }
  case Field::Kind::integer: {
    if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned() &&
                                   v.get<std::int64_t>() < 0 && f.min >= 0))
      fail(source, f.path, expected);
    const double x = v.get<double>();
    if (x < f.min || x > f.max)
      fail(source, f.path, expected);
    return;
  }
  case Field::Kind::string: {
    if (!v.is_string())
      fail(source, f.path, expected);
    const auto s = v.get<std::string>();
    for (const auto& c : f.choices)
      if (c == s)
        return;
    std::string msg = expected;
    if (auto best = nearest(s, f.choices))
      msg += " (did you mean \"" + *best + "\"?)";
    fail(source, f.path, msg);
  }
  case Field::Kind::models: {
    if (!v.is_array() || v.empty())
      fail(source, f.path, expected);
    std::vector<std::string> seen;
    for (const auto& m : v) {
      if (!m.is_string())
        fail(source, f.path, expected);
      const auto name = m.get<std::string>();
      if (!parse_model(name)) {
        std::string msg = "unknown model \"" + name + "\", " + expected;
        if (auto best = nearest(name, {"timing", "sensor", "adaptive"}))
          msg += " (did you mean \"" + *best + "\"?)";
        fail(source, f.path, msg);
      }
      for (const auto& s : seen)
        if (s == name)
          fail(source, f.path, "model \"" + name + "\" listed twice, " + expected);
      seen.push_back(name);
    }
    return;
  }
  }
}

} // namespace

namespace {

json read_document(const std::string& path) {
  std::string problem;
  const auto text = read_text_file(path, "scenario file", problem);
  if (!text)
    throw ScenarioError(path + ": " + problem);
  try {
    return parse_json_text(*text);
  } catch (const JsonTextError& e) {
    throw ScenarioError(path + ": malformed JSON: " + e.what());
  }
}

constexpr const char* base_paper = "paper"; // the shipped calibrated scenario
constexpr const char* base_none = "none";   // the uncalibrated defaults

// Turns the top-level "base" choice into layers: "paper" (said, or implied by a file without
// "include" when the caller has a default base) becomes an include of that file; "none" stays.
void choose_base(json& doc, const std::string& source, const std::string& default_base) {
  if (!doc.is_object())
    throw ScenarioError(source + ": expected a JSON object at the top level");
  const bool has_include = doc.contains("include");
  if (doc.contains("base")) {
    const json& b = doc["base"];
    if (!b.is_string() || (b != base_paper && b != base_none))
      fail(source, "base",
           "expected \"paper\" (layer over the shipped calibrated scenario) or \"none\" (start "
           "from the uncalibrated defaults), got " + short_value(b));
    if (has_include)
      fail(source, "base", "give either \"include\" or \"base\", not both (an include is the base)");
    if (b == base_none)
      return;
  } else if (has_include || default_base.empty()) {
    return;
  }
  if (default_base.empty())
    fail(source, "base", "\"paper\" needs the shipped scenario, which this caller does not provide");
  doc["base"] = base_paper;
  doc["include"] = json::array({std::filesystem::absolute(default_base).lexically_normal().string()});
}

// The base a document read by read_scenario_document() resolved to, in words for the reports.
std::string describe_base(const json& doc, const std::string& source) {
  if (!doc.is_object())
    throw ScenarioError(source + ": expected a JSON object at the top level");
  const json* b = doc.contains("base") ? &doc["base"] : nullptr;
  if (b && *b == base_paper && doc.contains("include"))
    return "paper (the shipped calibrated scenario, the default for a file without \"include\")";
  if (b && *b != base_none)
    fail(source, "base", "expected \"none\" in a document not read from a file, got " + short_value(*b));
  if (doc.contains("include"))
    return "include " + doc["include"].dump();
  return "none (the uncalibrated defaults)";
}

} // namespace

json read_scenario_document(const std::string& path, const std::string& default_base) {
  json doc = read_document(path);
  choose_base(doc, path, default_base);
  return doc;
}

namespace {

// Deep merge: values of `top` win, objects merge key by key.
void merge_under(json& top, const json& base) {
  for (auto it = base.begin(); it != base.end(); ++it) {
    if (!top.contains(it.key()))
      top[it.key()] = *it;
    else if (top[it.key()].is_object() && it->is_object())
      merge_under(top[it.key()], *it);
  }
}

// Which file set each key: the first to claim it wins, and a document claims its own keys before
// its includes are read, the last include before the earlier ones (the precedence of merge_under).
using Origins = std::map<std::string, std::string>;

void claim_keys(const json& node, const std::string& prefix, const std::string& source,
                Origins& origins) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (find_field(path))
      origins.emplace(path, source);
    else if (it->is_object())
      claim_keys(*it, path, source, origins);
  }
}

void resolve_includes(json& doc, const std::string& source, const std::filesystem::path& base_dir,
                      int depth, Origins* origins) {
  if (!doc.is_object())
    throw ScenarioError(source + ": expected a JSON object at the top level");
  if (origins)
    claim_keys(doc, "", source, *origins);
  if (!doc.contains("include"))
    return;
  if (depth > 8)
    fail(source, "include", "includes nested more than 8 deep (a cycle?)");
  json includes = doc["include"];
  doc.erase("include");
  if (includes.is_string())
    includes = json::array({includes});
  if (!includes.is_array())
    fail(source, "include", "expected a file name or a list of file names");
  // Later includes win over earlier ones; the including document wins over all.
  for (auto it = includes.rbegin(); it != includes.rend(); ++it) {
    if (!it->is_string())
      fail(source, "include", "expected a file name, got " + short_value(*it));
    const std::filesystem::path file = (base_dir / it->get<std::string>()).lexically_normal();
    json included = read_document(file.string());
    resolve_includes(included, file.string(), file.parent_path(), depth + 1, origins);
    check_keys(included, "", file.string());
    merge_under(doc, included);
  }
}

void apply_override(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--set " + assignment + ": expected key.path=value");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (const auto bad = first_invalid_utf8(text))
    throw ScenarioError("--set " + path + ": byte " + std::to_string(*bad + 1) +
                        " of the value is not UTF-8; expected UTF-8 text");
  if (!find_field(path)) {
    std::string what = is_group(path) ? "is a group of keys, not a value"
                                      : unknown_key_message(path);
    throw ScenarioError("--set " + path + ": " + what);
  }
  json value;
  try {
    value = parse_json_value_or_word(text);
  } catch (const JsonTextError& e) {
    throw ScenarioError("--set " + path + ": " + e.what());
  }
  check_value(*find_field(path), value, "--set");
  doc[pointer_to(path)] = std::move(value);
}

void normalise(double& a, double& b, double& c, const std::string& source,
               const std::string& group) {
  const double sum = a + b + c;
  if (!(sum > 0))
    fail(source, group, "weights sum to zero; at least one must be positive");
  // Weights that already sum to 1 up to rounding are kept as they are: dividing again would move
  // their last bits, and a resolved scenario must load back to exactly itself (found by fuzzing).
  if (std::abs(sum - 1) <= 1e-12)
    return;
  a /= sum;
  b /= sum;
  c /= sum;
}

// Values each valid on its own that together would make a simulation meaningless are rejected;
// ones that merely make a model behave unlike the paper's are warned about.
void check_meaningful(Scenario& s) {
  const auto seconds = [](double x) { return format_rounded(x) + " s"; };
  if (s.timing.interval_s < s.robot.deliver_s)
    fail(s.source, "timing.interval",
         "expected at least robot.deliver_s = " + seconds(s.robot.deliver_s) +
             " (no delivery reaches the handover point sooner), got " + seconds(s.timing.interval_s));
  const double robot_cycle = s.robot.deliver_s + s.human.take_s + s.robot.return_s;
  if (uses_model(s, Model::timing) && s.timing.interval_s < robot_cycle)
    s.warnings.push_back({"timing.interval",
                          s.source + ": timing.interval: " + seconds(s.timing.interval_s) +
                              " is shorter than one robot cycle (robot.deliver_s + human.take_s + "
                              "robot.return_s = " + seconds(robot_cycle) +
                              "), so Timing deliveries fall behind its clock"});
  const double expected = expected_round_s(s);
  if (expected > s.limits.horizon_s)
    fail(s.source, "limits.horizon_s",
         "a round is expected to take at least about " + seconds(expected) +
             ", more than the horizon of " + seconds(s.limits.horizon_s) +
             "; raise limits.horizon_s or shorten the task");
}

} // namespace

bool uses_model(const Scenario& s, Model model) {
  return std::find(s.study.models.begin(), s.study.models.end(), model) != s.study.models.end();
}

double expected_round_s(const Scenario& s) {
  const double handling = s.human.take_s + s.human.attach_s;
  const double cubes = s.task.cubes_per_cycle * population_mean_cube_s(s.population);
  double human_work = 0, last_cycle = 0;
  for (int c = 0; c < s.task.cycles; ++c) {
    last_cycle = handling + cubes * std::pow(1.0 + c, -s.population.learning_exponent);
    human_work += last_cycle;
  }
  const double human_paced = s.robot.deliver_s + human_work;
  if (!uses_model(s, Model::timing))
    return human_paced;
  const double clock_paced =
      (s.task.cycles - 1) * s.timing.interval_s + s.robot.deliver_s + last_cycle;
  return std::max(human_paced, clock_paced);
}

json overridable_document(const Scenario& scenario) {
  json doc = scenario.resolved;
  for (const auto& path : scenario.derived) {
    const json::json_pointer pointer = pointer_to(path);
    doc.at(pointer.parent_pointer()).erase(pointer.back());
  }
  return doc;
}

const json* numeric_value(const Scenario& scenario, const std::string& dotted_path) {
  const json* v = lookup(scenario.resolved, dotted_path);
  return v && v->is_number() ? v : nullptr;
}

namespace {

std::string whole(double x) { return std::to_string(static_cast<long long>(x)); }

// The valid values of a key in the README's notation (describe() is the error message's).
std::string valid_text(const Field& f) {
  if (f.path == "sensor.trigger_pick") // the rules across keys of scenario_from_json()
    return "1..`task.cubes_per_cycle`";
  if (f.path == "adaptive.correction.large_error")
    return ">= small_error";
  switch (f.kind) {
  case Field::Kind::integer:
    return "integer " + whole(f.min) + ".." + (f.max > 1e18 ? "2^64-1" : f.max < 1e9 ? whole(f.max) : format_number(f.max));
  case Field::Kind::number:
    if (f.max == inf)
      return (f.min_open ? "> " : ">= ") + format_number(f.min);
    return format_number(f.min) + ".." + format_number(f.max);
  case Field::Kind::string: {
    std::string s;
    for (const auto& c : f.choices)
      s += (s.empty() ? "`" : ", `") + c + "`";
    return s;
  }
  case Field::Kind::models:
    return "non-empty, distinct";
  }
  return "?";
}

} // namespace

std::vector<ScenarioKeyDoc> scenario_key_docs() {
  const Scenario defaults;
  std::vector<ScenarioKeyDoc> docs;
  for (const auto& f : schema()) {
    const detail::KeyProse* prose = detail::key_prose(f.path);
    const json value = f.read(defaults);
    std::string default_value = f.optional          ? "derived"
                                : value.is_string() ? "`" + value.get<std::string>() + "`"
                                : value.is_array()  ? "`" + value.dump() + "`"
                                : value.is_number_float() ? format_number(value.get<double>())
                                                    : value.dump();
    docs.push_back({f.path, prose ? prose->unit : "?", prose ? prose->meaning : "(undocumented)",
                    std::move(default_value), valid_text(f), prose ? prose->source : ""});
  }
  return docs;
}

std::vector<std::string> scenario_key_paths() {
  std::vector<std::string> paths;
  for (const auto& f : schema())
    paths.push_back(f.path);
  return paths;
}

namespace {

Scenario resolve(json doc, const std::string& source, const std::vector<std::string>& overrides,
                 const std::string& base_dir, Origins* origins) {
  const std::string base = describe_base(doc, source);
  if (doc.is_object())
    doc.erase("base");
  resolve_includes(doc, source, base_dir, 0, origins);
  check_keys(doc, "", source);
  for (const auto& o : overrides) {
    apply_override(doc, o);
    if (origins)
      (*origins)[o.substr(0, o.find('='))] = "--set";
  }

  Scenario s;
  s.source = source;
  s.base = std::move(base);
  for (const auto& f : schema()) {
    if (const json* v = lookup(doc, f.path)) {
      check_value(f, *v, source);
      f.apply(s, *v);
    }
  }

  // Cross-field rules: each names the field to change.
  if (s.sensor.trigger_pick > s.task.cubes_per_cycle)
    fail(source, "sensor.trigger_pick",
         "expected an integer in [1, task.cubes_per_cycle = " +
             std::to_string(s.task.cubes_per_cycle) + "], got " +
             std::to_string(s.sensor.trigger_pick));
  if (s.adaptive.correction.large_error < s.adaptive.correction.small_error)
    fail(source, "adaptive.correction.large_error",
         "expected a value >= adaptive.correction.small_error");
  auto& w = s.adaptive.weights;
  normalise(w.alpha, w.beta, w.gamma, source, "adaptive.weights (alpha, beta, gamma)");
  normalise(w.delta, w.epsilon, w.theta, source, "adaptive.weights (delta, epsilon, theta)");
  if (!lookup(doc, "adaptive.population_mean_s")) {
    s.adaptive.population_mean_s = population_mean_cube_s(s.population);
    s.derived.push_back("adaptive.population_mean_s");
  }
  check_meaningful(s);

  s.resolved = json::object();
  for (const auto& f : schema())
    s.resolved[pointer_to(f.path)] = f.read(s);
  return s;
}

} // namespace

Scenario scenario_from_json(json doc, const std::string& source,
                            const std::vector<std::string>& overrides,
                            const std::string& base_dir) {
  return resolve(std::move(doc), source, overrides, base_dir, nullptr);
}

std::vector<ResolvedKey> resolve_with_origins(const std::string& path,
                                              const std::vector<std::string>& overrides,
                                              const std::string& default_base) {
  Origins origins;
  const Scenario s = resolve(read_scenario_document(path, default_base), path, overrides,
                             std::filesystem::path(path).parent_path().string(), &origins);
  std::vector<ResolvedKey> keys;
  for (const auto& f : schema()) {
    const auto found = origins.find(f.path);
    std::string origin = found != origins.end() ? found->second
                         : f.optional           ? "derived"
                                                : "default";
    keys.push_back({f.path, *lookup(s.resolved, f.path), std::move(origin)});
  }
  return keys;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides,
                       const std::string& default_base) {
  json doc = read_scenario_document(path, default_base);
  return scenario_from_json(std::move(doc), path, overrides,
                            std::filesystem::path(path).parent_path().string());
}

} // namespace hrcsim::sim
