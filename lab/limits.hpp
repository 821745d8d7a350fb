// The ranges of the whole-number options and the choices of the word options, one row each. The
// library checks them (check_count, check_choice), the CLI's CLI11 checks and help print them
// (app::integer_in(limit), app::one_of(limit)), and the Python module checks its arguments against
// them before calling in (hrcsim._limited and hrcsim._choice, from _hrcsim.count_limits() and
// _hrcsim.choice_limits()); its docstrings' {"a", "b"} sets are held to the choice rows by a test.
// A range or list written anywhere else is a copy that can drift: before this table, Python took
// --trajectories from 1 where the library starts at 2, and the thread limit was written in nine
// places.
#pragma once

#include "lab/streams.hpp"

#include <array>
#include <span>
#include <string>
#include <string_view>

namespace hrcsim::lab {

struct CountLimit {
  std::string_view key;    // unique: how the Python module and the tests look a row up
  std::string_view option; // the CLI's option, without "--", as messages name it
  long long lo;
  long long hi;
};

namespace limits {

inline constexpr long long max_draws = static_cast<long long>(streams::max_draws);

// Every job.
inline constexpr CountLimit threads{"threads", "threads", 1, 1024};
inline constexpr CountLimit subjects{"subjects", "subjects", 1, 1000000};
// replicate
inline constexpr CountLimit seeds{"replicate.seeds", "seeds", 1, 100000};
inline constexpr CountLimit posterior_draws{"replicate.posterior_draws", "posterior-draws", 1, max_draws};
// sweep and plan: replications per point or per subject count
inline constexpr CountLimit study_reps{"sweep.reps", "reps", 1, max_draws};
// sensitivity
inline constexpr CountLimit sensitivity_reps{"sensitivity.reps", "reps", 1, 100000};
inline constexpr CountLimit bootstrap{"sensitivity.bootstrap", "bootstrap", 0, 100000};
inline constexpr CountLimit trajectories{"sensitivity.trajectories", "trajectories", 2, 10000000};
inline constexpr CountLimit noise_points{"sensitivity.noise_points", "noise-points", 0, 100000};
inline constexpr CountLimit noise_studies{"sensitivity.noise_studies", "noise-studies", 2, 100000};
// --samples means two things: Sobol' base samples (a power of two, checked beside) and Shapley's
// evaluation budget; Morris does not read it.
inline constexpr CountLimit sobol_samples{"sensitivity.sobol_samples", "samples", 2, 1LL << 30};
inline constexpr CountLimit shapley_samples{"sensitivity.shapley_samples", "samples", 100, 100000000};
inline constexpr CountLimit levels{"sensitivity.levels", "levels", 2, 1000}; // and even
// posterior and validate: the ABC sampler's particles per generation; the certificate's truths
inline constexpr CountLimit particles{"posterior.particles", "particles", 10, 10000000};
inline constexpr CountLimit certify{"posterior.certify", "certify", 20, static_cast<long long>(streams::max_truths)};
// validate
inline constexpr CountLimit validate_draws{"validate.draws", "draws", 10, max_draws};
// calibrate
inline constexpr CountLimit replications{"calibrate.replications", "replications", 1, 10000};
inline constexpr CountLimit max_evaluations{"calibrate.max_evals", "max-evals", 1, 1000000};
inline constexpr CountLimit starts{"calibrate.starts", "starts", 1, 1000};
inline constexpr CountLimit global_evaluations{"calibrate.global_evals", "global-evals", 0, 10000000};
inline constexpr CountLimit global_replications{"calibrate.global_replications", "global-replications", 0, 10000};
inline constexpr CountLimit polish_replications{"calibrate.polish_replications", "polish-replications", 0, 100000};
inline constexpr CountLimit polish_evaluations{"calibrate.polish_evals", "polish-evals", 1, 1000000};
inline constexpr CountLimit holdout{"calibrate.holdout", "holdout", 0, 1000000};
inline constexpr CountLimit profile_points{"calibrate.profile_points", "profile-points", 2, 1000};
inline constexpr CountLimit profile_evaluations{"calibrate.profile_evals", "profile-evals", 1, 1000000};

inline constexpr std::array all{
    threads,          subjects,           seeds,              posterior_draws,     study_reps,
    sensitivity_reps, bootstrap,          trajectories,       noise_points,        noise_studies,
    sobol_samples,    shapley_samples,    levels,
    particles,        certify,          validate_draws,     replications,       max_evaluations,     starts,
    global_evaluations, global_replications, polish_replications, polish_evaluations, holdout,
    profile_points,   profile_evaluations};

} // namespace limits

struct ChoiceLimit {
  std::string_view key;    // unique, as in CountLimit
  std::string_view option; // the CLI's option, without "--"
  std::span<const std::string_view> choices; // in the order help and messages list them
};

namespace limits {

namespace words {
inline constexpr std::array<std::string_view, 4> designs{"auto", "paper", "block", "oneway"};
inline constexpr std::array<std::string_view, 4> corrections{"auto", "none", "gg", "hf"};
inline constexpr std::array<std::string_view, 3> aggregates{"none", "mean", "median"};
inline constexpr std::array<std::string_view, 4> separators{"auto", ",", ";", "tab"};
inline constexpr std::array<std::string_view, 3> decimal_marks{"auto", ".", ","};
inline constexpr std::array<std::string_view, 2> plan_analyses{"paper", "rm"};
inline constexpr std::array<std::string_view, 1> plan_functions{"paired-t"};
inline constexpr std::array<std::string_view, 3> methods{"sobol", "morris", "shapley"};
inline constexpr std::array<std::string_view, 3> test_functions{"ishigami", "sobol-g", "correlated-linear"};
inline constexpr std::array<std::string_view, 4> tables{"rounds", "cycles", "trace", "timeline"};
} // namespace words

// analyze (--sep and --decimal read a CSV file: the CLI's alone)
inline constexpr ChoiceLimit design{"analyze.design", "design", words::designs};
inline constexpr ChoiceLimit correction{"analyze.correction", "correction", words::corrections};
inline constexpr ChoiceLimit aggregate{"analyze.aggregate", "aggregate", words::aggregates};
inline constexpr ChoiceLimit separator{"analyze.sep", "sep", words::separators};
inline constexpr ChoiceLimit decimal_mark{"analyze.decimal", "decimal", words::decimal_marks};
// plan (--function left out: the simulator)
inline constexpr ChoiceLimit plan_analysis{"plan.analysis", "analysis", words::plan_analyses};
inline constexpr ChoiceLimit plan_function{"plan.function", "function", words::plan_functions};
// sensitivity (--function left out: the simulator; correlated-linear with --method shapley only)
inline constexpr ChoiceLimit method{"sensitivity.method", "method", words::methods};
inline constexpr ChoiceLimit test_function{"sensitivity.function", "function", words::test_functions};
// run's tables (the Python module's tables=; the CLI names each table's own --*-out file)
inline constexpr ChoiceLimit tables{"run.tables", "tables", words::tables};

inline constexpr std::array all_choices{design,        correction, aggregate,     separator, decimal_mark,
                                        plan_analysis, plan_function, method,    test_function, tables};

} // namespace limits

/// OptionError "--OPTION: expected an integer in [lo, hi], got V" unless lo <= value <= hi.
void check_count(const CountLimit& limit, long long value);

/// Whether `value` is one of the row's choices.
bool is_choice(const ChoiceLimit& limit, std::string_view value);
/// The choices as a message lists them: "sobol, morris or shapley"; a choice that is not a word
/// is quoted ("auto, ',', ';' or tab").
std::string choice_list(const ChoiceLimit& limit);
/// "expected sobol, morris or shapley, got 'fast'": the message after "--OPTION: ".
std::string choice_error(const ChoiceLimit& limit, std::string_view value);
/// OptionError "--OPTION: " + choice_error(...) unless `value` is one of the choices.
void check_choice(const ChoiceLimit& limit, std::string_view value);

} // namespace hrcsim::lab
