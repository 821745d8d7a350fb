// Every command's bad input, in one table: each case must exit with its code, print exactly one
// line on stderr containing the expected fragment (the file, the field or line, what was
// expected), print nothing on stdout, and leave no output file behind.

#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

using hrcsim::testing::cli;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::paper_file;
using hrcsim::testing::source_path;

namespace {

struct BadInput {
  const char* name;
  std::vector<std::string> args; ///< "{in}" is the inputs directory
  int code;
  std::string fragment;
  bool to_stdout = false; ///< give the command no output file: stdout itself must stay empty
};

const std::string study_csv = source_path("data/reference/anova/study_80x3.csv");

// The input files the cases name, in a directory of the case's own (CTest runs the cases as
// parallel processes, so a shared directory would be rewritten under another case's feet).
std::string write_inputs(const std::string& case_name) {
  const std::string d = fresh_dir("bad_in_" + case_name);
  const std::string head = "subject,model,y\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"broken.json", "{\"task\": {\"cycles\": }}"},
      {"duplicate_key.json", "{\"include\": \"" + paper_file + "\",\n \"timing\": {\"interval\": 60},\n \"timing\": {\"anchor\": \"handover\"}}"},
      {"targets_duplicate.json", "{\"alpha\": 0.05,\n\"alpha\": 0.01}"},
      {"overflow.json", "{\"include\": \"" + paper_file + "\",\n \"timing\": {\"interval\": 7e999}}"},
      {"typo.json", "{\"include\": \"" + paper_file + "\", \"timing\": {\"intervall\": 70}}"},
      // A scenario of one's own (not the shipped file): the shipped posterior is not its default.
      {"own.json", "{\"include\": \"" + paper_file + "\", \"timing\": {\"interval\": 65}}"},
      {"include_missing.json", "{\"include\": \"nothere.json\"}"},
      {"bad_base.json", "{\"base\": \"calibrated\"}"},
      {"base_and_include.json", "{\"base\": \"none\", \"include\": \"" + paper_file + "\"}"},
      {"targets_broken.json", "{\"alpha\": "},
      {"post.journal", "{\"fingerprint\": {\"made_by\": \"another posterior\"}}\n"},
      {"targets_empty.json", "{}"},
      {"empty.csv", ""},
      {"nocol.csv", "subject,modle,y\ns1,a,1\n"},
      {"text.csv", head + "s1,a,1\ns1,b,fast\n"},
      {"nan.csv", head + "s1,a,1\ns1,b,inf\n"},
      {"one_level.csv", head + "s1,a,1\ns2,a,2\n"},
      {"single.csv", head + "s1,a,1\ns2,b,2\ns3,b,4\n"},
      {"dup.csv", head + "s1,a,1\ns1,b,2\ns1,a,3\n"},
      {"incomplete.csv", head + "s1,a,1\ns1,b,2\ns2,a,3\ns2,b,5\ns3,a,2\n"},
      {"ragged.csv", head + "s1,a,1\ns1,b\n"},
      {"open_quote.csv", head + "s1,\"a,1\n"},
      {"latin1.csv", head + "s1,M\xFCller,1\n"},
      {"huge.csv", head + "s1,a,1\ns1,b,2\ns2,a,1e200\ns2,b,3\n"},
      // The misreadings of issue 25: ids that restart per group, an undeclared between factor,
      // unequal trials per level, thousands separators, a half-declared design.
      {"restart.csv", "id,group,y\nP1,a,1\nP2,a,2\nP3,a,4\nP1,b,3\nP2,b,5\n"},
      {"restart_mixed.csv", "id,group,t,y\nP1,a,x,1\nP1,a,y,2\nP2,a,x,2\nP2,a,y,3\nP1,b,x,3\nP1,b,y,5\nP2,b,x,4\nP2,b,y,4\n"},
      {"hidden_between.csv", "subject,model,group,y\ns1,a,g1,1\ns1,b,g1,2\ns2,a,g2,3\ns2,b,g2,5\ns3,a,g1,2\ns3,b,g1,4\n"},
      {"unequal_trials.csv", head + "s1,a,1\ns1,a,2\ns1,b,2\ns2,a,3\ns2,b,5\ns2,b,4\n"},
      {"thousands.csv", head + "s1,a,1\ns1,b,\"1,234\"\ns2,a,3\ns2,b,5\n"},
      {"thousands_comma.csv", "subject;model;y\ns1;a;1,5\ns1;b;1.234,5\ns2;a;3,5\ns2;b;5\n"},
      {"factorial_incomplete.csv", "id,g,t,y\n1,a,x,1\n1,a,y,2\n2,a,x,3\n3,b,x,4\n3,b,y,4\n4,b,x,2\n4,b,y,7\n"},
      {"factorial_empty_cell.csv", "id,g,h,y\n1,a,x,1\n2,a,y,2\n3,b,x,3\n4,b,x,4\n"},
      {"a_file", "not a directory"},
      {"priors_misspelt.json", "{\"priors\": [{\"path\": \"robot.deliver_s\", \"distribution\": \"lognormal\", "
                               "\"median\": 6, \"logsd\": 0.3, \"lower\": 3, \"upper\": 25, \"source\": \"datasheet\"}]}"},
      {"priors_unsourced.json", "{\"priors\": [{\"path\": \"robot.deliver_s\", \"distribution\": \"uniform\", "
                                "\"lower\": 3, \"upper\": 25}]}"},
      {"priors_unknown_path.json", "{\"priors\": [{\"path\": \"robot.deliver\", \"distribution\": \"uniform\", "
                                   "\"lower\": 3, \"upper\": 25, \"source\": \"x\"}]}"},
      {"particles_nocol.csv", "human.proximity_slowdown,weight\n0.5,1\n"},
      {"particles_negative.csv", "human.proximity_slowdown,weight,distance\n0.5,0.5,3\n0.6,-1,3\n"},
      {"particles_zero.csv", "human.proximity_slowdown,weight,distance\n0.5,0,3\n0.6,0,2\n"},
      {"particles_foreign.csv", "robot.speed,weight,distance\n1,1,1\n"},
      {"particles_text.csv", "human.proximity_slowdown,weight,distance\nhigh,1,3\n"},
      // Two particles, one with 90 % of the weight: ESS 1.22, no posterior.json beside it.
      {"particles_degenerate.csv", "human.proximity_slowdown,weight,distance\n0.5,0.9,3\n0.6,0.1,2\n"},
      // A posterior.json of another run beside particles.csv.
      {"mismatch/particles.csv", "human.proximity_slowdown,weight,distance\n0.5,0.5,3\n0.6,0.5,2\n"},
      {"mismatch/posterior.json", "{\"diagnostics\": {\"particles\": 1000, \"ess\": 226, \"converged\": true, "
                                  "\"reasons\": [], \"final_tolerance\": 2.5}}"},
  };
  for (const auto& [name, text] : files) {
    std::filesystem::create_directories(std::filesystem::path(d + "/" + name).parent_path());
    std::ofstream(d + "/" + name, std::ios::binary) << text;
  }
  return d;
}

std::vector<BadInput> cases() {
  const std::string s = "--scenario", p = paper_file;
  return {
      // run: the scenario file and its values
      {"run_malformed_json", {"run", s, "{in}/broken.json"}, 2, "broken.json: malformed JSON: parse error at line 1, column 21"},
      {"run_misspelt_key", {"run", s, "{in}/typo.json"}, 2, "typo.json: timing.intervall: unknown key (did you mean 'timing.interval'?)"},
      {"run_missing_scenario", {"run", s, "{in}/missing.json"}, 2, "missing.json: cannot open scenario file"},
      {"run_scenario_is_directory", {"run", s, "{in}"}, 2, ": is a directory, not a scenario file"},
      {"replicate_report_with_shard", {"replicate", s, p, "--seeds", "4", "--shard", "1/2", "--out", "{in}/p.jsonl", "--report", "{in}/r.html"}, 2, "--report cannot be combined with --shard"},
      {"sweep_report_with_shard", {"sweep", s, p, "--vary", "timing.interval=60,70", "--shard", "1/2", "--out", "{in}/p.jsonl", "--report", "{in}/r.html"}, 2, "--report cannot be combined with --shard", true},
      {"replicate_report_unwritable", {"replicate", s, p, "--report", "/nonexistent/dir/r.html"}, 2, "/nonexistent/dir/r.html"},
      {"run_unknown_base", {"run", s, "{in}/bad_base.json"}, 2, "bad_base.json: base: expected \"paper\" (layer over the shipped calibrated scenario) or \"none\""},
      {"run_base_and_include", {"run", s, "{in}/base_and_include.json"}, 2, "base_and_include.json: base: give either \"include\" or \"base\", not both"},
      {"scenario_misspelt_key", {"scenario", s, "{in}/typo.json"}, 2, "typo.json: timing.intervall: unknown key (did you mean 'timing.interval'?)"},
      {"run_missing_include", {"run", s, "{in}/include_missing.json"}, 2, "nothere.json"},
      {"run_negative_motion", {"run", s, p, "--set", "robot.deliver_s=-2"}, 2, "robot.deliver_s: expected a number > 0"},
      {"run_zero_return", {"run", s, p, "--set", "robot.return_s=0"}, 2, "robot.return_s: expected a number > 0"},
      {"run_cv_out_of_range", {"run", s, p, "--set", "population.cube_cv=-1"}, 2, "population.cube_cv: expected a number in [0, 5]"},
      {"run_zero_interval", {"run", s, p, "--set", "timing.interval=0"}, 2, "timing.interval: expected a number > 0"},
      {"run_zero_subjects", {"run", s, p, "--subjects", "0"}, 2, "--subjects: expected a whole number in [1, 1000000], got 0"},
      {"run_zero_subjects_set", {"run", s, p, "--set", "study.subjects=0"}, 2, "study.subjects: expected an integer in [1, 1e+06], got 0"},
      {"run_trigger_after_last_cube", {"run", s, p, "--set", "sensor.trigger_pick=21"}, 2, "sensor.trigger_pick: expected an integer in [1, task.cubes_per_cycle = 20], got 21"},
      {"run_trigger_zero", {"run", s, p, "--set", "sensor.trigger_pick=0"}, 2, "sensor.trigger_pick: expected an integer in [1, 10000], got 0"},
      {"run_unknown_model", {"run", s, p, "--set", "study.models=[\"adaptiv\"]"}, 2, "unknown model \"adaptiv\""},
      {"run_wrong_type", {"run", s, p, "--set", "task.cycles=\"five\""}, 2, "task.cycles: expected an integer"},
      {"run_set_without_value", {"run", s, p, "--set", "task.cycles"}, 2, "--set task.cycles: expected key.path=value"},
      {"run_set_group", {"run", s, p, "--set", "timing=3"}, 2, "--set timing: is a group of keys, not a value"},
      {"run_duplicate_key", {"run", s, "{in}/duplicate_key.json"}, 2, "duplicate_key.json: malformed JSON: duplicate key 'timing' (lines 2 and 3); JSON would keep only the last"},
      {"replicate_duplicate_target", {"replicate", s, p, "--targets", "{in}/targets_duplicate.json"}, 2, "targets_duplicate.json: malformed JSON: duplicate key 'alpha' (lines 1 and 2)"},
      {"run_key_by_its_last_name", {"run", s, p, "--set", "adaptive.alpha=0.3"}, 2, "--set adaptive.alpha: unknown key (did you mean 'adaptive.weights.alpha'?)"},
      {"run_key_by_prefix", {"run", s, p, "--set", "sensor.trigger=10"}, 2, "--set sensor.trigger: unknown key (did you mean 'sensor.trigger_pick'?)"},
      {"run_negative_subjects", {"run", s, p, "--subjects", "-5"}, 2, "--subjects: expected a whole number in [1, 1000000], got -5"},
      {"sweep_dash_range", {"sweep", s, p, "--vary", "timing.interval=40-120"}, 2, "--vary timing.interval=40-120: a range is written from:to:step (e.g. 40:120:1), a list as a,b,c"},
      {"sweep_fractional_reps", {"sweep", s, p, "--vary", "timing.interval=40:120:10", "--reps", "2.5"}, 2, "--reps: expected a whole number in [1, 1000000], got 2.5"},
      {"run_number_overflow", {"run", s, "{in}/overflow.json"}, 2, "overflow.json: malformed JSON: number overflow parsing '7e999'"},
      {"run_set_number_overflow", {"run", s, p, "--set", "timing.interval=6e564"}, 2, "--set timing.interval: number overflow parsing '6e564' (beyond the range of a double)"},
      {"run_set_not_utf8", {"run", s, p, "--set", "timing.anchor=x\xFF"}, 2, "--set timing.anchor: byte 2 of the value is not UTF-8"},
      {"run_zero_weights", {"run", s, p, "--set", "adaptive.weights.alpha=0", "--set", "adaptive.weights.beta=0", "--set", "adaptive.weights.gamma=0"}, 2, "adaptive.weights (alpha, beta, gamma): weights sum to zero"},
      {"run_interval_below_motion", {"run", s, p, "--set", "robot.deliver_s=6", "--set", "timing.interval=5"}, 2, "timing.interval: expected at least robot.deliver_s = 6 s"},
      // 4 x 70 s of clock + 6 s delivery + the last cycle, 1 + 3 + 20 x 2.7 x sqrt(1.09) x sqrt(1.0225)
      {"run_horizon_below_round", {"run", s, p, "--set", "limits.horizon_s=100", "--set", "robot.deliver_s=6", "--set", "population.cube_median_s=2.7", "--set", "population.cube_cv=0.3", "--set", "population.subject_cv=0.15"}, 2, "limits.horizon_s: a round is expected to take at least about 347 s"},
      {"run_event_limit_mid_run", {"run", s, p, "--set", "limits.max_events_per_round=100"}, 2, "limits.max_events_per_round: round stopped after 100 events"},
      {"run_negative_seed", {"run", s, p, "--seed", "-3"}, 2, "--seed"},
      {"run_unknown_option", {"run", s, p, "--bogus"}, 2, "--bogus"},
      {"run_missing_out_dir", {"run", s, p, "--out", "{in}/nowhere/r.csv"}, 2, "nowhere/r.csv: cannot write: directory"},
      {"run_out_under_a_file", {"run", s, p, "--cycles-out", "{in}/a_file/c.csv"}, 2, "a_file is not a directory"},
      // replicate
      {"replicate_zero_seeds", {"replicate", s, p, "--seeds", "0"}, 2, "--seeds"},
      {"replicate_missing_targets", {"replicate", s, p, "--targets", "{in}/none.json"}, 2, "none.json: cannot open targets file"},
      {"replicate_targets_directory", {"replicate", s, p, "--targets", "{in}"}, 2, ": is a directory, not a targets file"},
      {"replicate_malformed_targets", {"replicate", s, p, "--targets", "{in}/targets_broken.json"}, 2, "targets_broken.json: malformed JSON"},
      {"replicate_incomplete_targets", {"replicate", s, p, "--targets", "{in}/targets_empty.json"}, 2, "targets_empty.json: .alpha: missing"},
      {"replicate_misspelt_key", {"replicate", s, p, "--set", "study.subjcts=3"}, 2, "--set study.subjcts: unknown key (did you mean 'study.subjects'?)"},
      {"replicate_two_models", {"replicate", s, p, "--set", "study.models=[\"timing\",\"sensor\"]"}, 2, "study.models: replicate compares the paper's three models"},
      {"replicate_one_subject", {"replicate", s, p, "--subjects", "1"}, 2, "study.subjects: replicate needs at least 2 subjects"},
      {"replicate_out_dir_is_a_file", {"replicate", s, p, "--out-dir", "{in}/a_file"}, 2, "a_file is not a directory"},
      {"replicate_shard_without_seeds_out", {"replicate", s, p, "--seeds", "4", "--shard", "1/2"}, 2, "--shard needs --out"},
      {"replicate_misspelt_option", {"replicate", s, p, "--seed", "1", "--jsn"}, 2, "replicate: unknown option --jsn (did you mean --json?)"},
      // analyze: the CSV and the options
      {"analyze_empty_file", {"analyze", "{in}/empty.csv"}, 2, "empty.csv: empty file"},
      {"analyze_missing_column", {"analyze", "{in}/nocol.csv"}, 2, "no column 'model' (did you mean 'modle'?)"},
      {"analyze_text_value", {"analyze", "{in}/text.csv", "--measure", "y"}, 2, "text.csv:3: column 'y': expected a number, got 'fast'"},
      {"analyze_nan_value", {"analyze", "{in}/nan.csv", "--measure", "y"}, 2, "nan.csv:3: column 'y': expected a finite number, got 'inf' (infinite)"},
      {"analyze_one_level", {"analyze", "{in}/one_level.csv"}, 2, "'y' skipped: values for one level only (a): nothing to compare"},
      {"analyze_one_level_named", {"analyze", "{in}/one_level.csv", "--measure", "y"}, 2, "expected at least 2 levels"},
      {"analyze_single_observation", {"analyze", "{in}/single.csv"}, 2, "level 'a' has 1 observation"},
      {"analyze_duplicate_cell", {"analyze", "{in}/dup.csv"}, 2, "dup.csv:4: subject 's1' already has a row for model 'a' (line 2): repeated trials? --aggregate mean|median combines them per subject and level"},
      {"analyze_incomplete_blocks", {"analyze", "{in}/incomplete.csv"}, 2, "incomplete.csv: 1 subject(s) (s3) have rows under one level of 'model' and 2 under several: a mixed design, ids that restart in each group, or missing rows? declare the design: --within model (each subject sees every level) or --between model (each subject one level; --ids-restart when ids restart in each group)"},
      {"analyze_restarting_ids", {"analyze", "{in}/restart.csv", "--subject", "id", "--treatment", "group"}, 2, "restart.csv: 1 subject(s) (P3) have rows under one level of 'group' and 2 under several: a mixed design, ids that restart in each group, or missing rows? declare the design: --within group (each subject sees every level) or --between group (each subject one level; --ids-restart when ids restart in each group)"},
      {"analyze_restarting_ids_declared", {"analyze", "{in}/restart_mixed.csv", "--subject", "id", "--within", "t", "--between", "group"}, 2, "restart_mixed.csv:6: subject 'P1' has group 'b' here but 'a' on line 2: a subject belongs to one level of a between factor; ids that restart in each group? --ids-restart reads a subject as its id within its group (or declare group with --within)"},
      {"analyze_hidden_between_factor", {"analyze", "{in}/hidden_between.csv"}, 2, "hidden_between.csv: column 'group' is constant within every subject (g1, g2): a between factor the one-factor analysis of 'model' would ignore; --within model --between group analyses both, --within model alone ignores it"},
      {"analyze_unequal_trials", {"analyze", "{in}/unequal_trials.csv", "--aggregate", "mean"}, 2, "unequal_trials.csv: subject 's1' has 2 rows under model 'a' but 1 under 'b': ids that restart in each group, or unequal trials? declare the design"},
      {"analyze_thousands_separator", {"analyze", "{in}/thousands.csv"}, 2, "thousands.csv:3: column 'y': expected a number, got '1,234' (a thousands separator? write numbers without grouping, e.g. 1234.5)"},
      {"analyze_thousands_separator_decimal_comma", {"analyze", "{in}/thousands_comma.csv"}, 2, "thousands_comma.csv:3: column 'y': expected a number, got '1.234,5' (a thousands separator? write numbers without grouping, e.g. 1234,5)"},
      {"analyze_treatment_with_declared", {"analyze", study_csv, "--treatment", "model", "--within", "model"}, 2, "--treatment names the one factor of an inferred design; with --within/--between declare every factor there"},
      {"analyze_levels_unnamed_two_factors", {"analyze", "{in}/restart_mixed.csv", "--subject", "id", "--within", "t", "--between", "group", "--ids-restart", "--levels", "x,y"}, 2, "--levels: with several factors name the factor: --levels t=a,b,..."},
      {"analyze_levels_unknown_factor", {"analyze", "{in}/restart_mixed.csv", "--subject", "id", "--within", "t", "--between", "group", "--ids-restart", "--levels", "tt=x,y"}, 2, "--levels: 'tt' is not a declared factor (t, group)"},
      {"analyze_factor_named_twice", {"analyze", "{in}/restart_mixed.csv", "--subject", "id", "--within", "t", "--between", "t"}, 2, "column 't' is named as a within factor and as a between factor: each column has one role"},
      {"analyze_factorial_incomplete_subject", {"analyze", "{in}/factorial_incomplete.csv", "--subject", "id", "--within", "t", "--between", "g"}, 2, "factorial_incomplete.csv:4: subject '2' has no value for t=y; a within-subject analysis needs every subject in every cell (--drop-incomplete drops such subjects)"},
      {"analyze_factorial_not_full", {"analyze", "{in}/factorial_empty_cell.csv", "--between", "g,h", "--measure", "y"}, 2, "factorial_empty_cell.csv: y: no subject in the between cell g=b, h=y: the design is not full factorial (every combination of the between factors needs subjects)"},
      {"analyze_misspelt_correction", {"analyze", study_csv, "--correction", "greenhouse"}, 2, "--correction: expected auto, none, gg or hf, got 'greenhouse'"},
      {"analyze_ragged_row", {"analyze", "{in}/ragged.csv"}, 2, "ragged.csv:3: expected 3 fields as in the header, got 2"},
      {"analyze_open_quote", {"analyze", "{in}/open_quote.csv"}, 2, "open_quote.csv:2: unterminated quoted field"},
      {"analyze_sums_of_squares_overflow", {"analyze", "{in}/huge.csv"}, 2, "huge.csv:4: column 'y': '1e200' is too large to analyse: with 4 rows, sums of squares overflow beyond |value| = 3.35e+153"},
      {"analyze_not_utf8", {"analyze", "{in}/latin1.csv"}, 2, "latin1.csv:2: byte 5 of the line (0xFC) is not UTF-8"},
      {"analyze_misspelt_option", {"analyze", study_csv, "--mesure", "y"}, 2, "analyze: unknown option --mesure (did you mean --measure?)"},
      {"analyze_missing_file", {"analyze", "{in}/missing.csv"}, 2, "missing.csv: cannot open CSV file"},
      {"analyze_directory", {"analyze", "{in}"}, 2, ": is a directory, not a CSV file"},
      {"analyze_alpha_out_of_range", {"analyze", study_csv, "--alpha", "1.5"}, 2, "--alpha: expected a number strictly between 0 and 1, got 1.5"},
      {"analyze_unknown_design", {"analyze", study_csv, "--design", "blocks"}, 2, "--design"},
      {"analyze_unknown_measure", {"analyze", study_csv, "--measure", "idle"}, 2, "no column 'idle'"},
      // sweep
      {"sweep_unknown_path", {"sweep", s, p, "--vary", "timing.intervall=40:120:1"}, 2, "did you mean 'timing.interval'?"},
      {"sweep_reversed_range", {"sweep", s, p, "--vary", "timing.interval=120:40:1"}, 2, "is reversed"},
      {"sweep_zero_step", {"sweep", s, p, "--vary", "timing.interval=40:120:0"}, 2, "step must not be 0"},
      {"sweep_empty_list_value", {"sweep", s, p, "--vary", "timing.interval=60,,70"}, 2, "empty value in the list"},
      {"posterior_priors_misspelt", {"posterior", "--priors", "{in}/priors_misspelt.json", "--out", "{in}/post_bad"}, 2, "priors_misspelt.json: priors[0] (robot.deliver_s).logsd: unknown key for a lognormal prior (did you mean 'log_sd'?)"},
      {"posterior_priors_unsourced", {"posterior", "--priors", "{in}/priors_unsourced.json", "--out", "{in}/post_bad"}, 2, "priors_unsourced.json: priors[0] (robot.deliver_s).source: missing"},
      {"calibrate_priors_unknown_path", {"calibrate", "--priors", "{in}/priors_unknown_path.json", "--out", "{in}/cal_bad.json"}, 2, "priors_unknown_path.json: robot.deliver: not a numeric value of the scenario"},
      {"posterior_priors_and_free", {"posterior", "--priors", "{in}/priors_unsourced.json", "--free", "robot.deliver_s=3:25", "--out", "{in}/post_bad"}, 2, "--free and --priors both given: --free sets uniform priors on its boxes, --priors reads them from a file; give one"},
      {"sweep_posterior_missing_column", {"sweep", s, p, "--vary", "timing.interval=60,70", "--posterior", "{in}/particles_nocol.csv"}, 2, "particles_nocol.csv: expected the columns of hrcsim posterior's particles.csv (the free paths, then weight and distance); 'distance' is missing"},
      {"sweep_posterior_negative_weight", {"sweep", s, p, "--vary", "timing.interval=60,70", "--posterior", "{in}/particles_negative.csv"}, 2, "particles_negative.csv:3: weight -1 is negative"},
      {"sweep_posterior_unconverged", {"sweep", s, p, "--vary", "timing.interval=60,70", "--posterior", "{in}/particles_degenerate.csv"}, 2, "particles_degenerate.csv: the posterior did not converge (ESS 1.22 of 2 particles is below 100 (20 % of the particles, and at least 100); one particle holds 90 % of the weight (more than 5 %); judged from the weights only): rerun hrcsim posterior with a larger --max-simulations, or pass --allow-unconverged to use it anyway", true},
      {"replicate_posterior_unconverged", {"replicate", s, p, "--posterior", "{in}/particles_degenerate.csv"}, 2, "particles_degenerate.csv: the posterior did not converge (ESS 1.22 of 2 particles", true},
      {"sweep_posterior_set_conflict", {"sweep", s, p, "--vary", "timing.interval=60,70", "--set", "human.proximity_slowdown=0.2", "--posterior", "{in}/particles_degenerate.csv"}, 2, "--set human.proximity_slowdown=0.2 conflicts with --posterior {in}/particles_degenerate.csv, which draws human.proximity_slowdown: drop the --set, or make a posterior with human.proximity_slowdown fixed", true},
      {"replicate_posterior_set_conflict", {"replicate", s, p, "--set", "human.proximity_slowdown=0.2", "--posterior", "{in}/particles_degenerate.csv", "--allow-unconverged"}, 2, "--set human.proximity_slowdown=0.2 conflicts with --posterior", true},
      {"sweep_posterior_foreign_summary", {"sweep", s, p, "--vary", "timing.interval=60,70", "--posterior", "{in}/mismatch/particles.csv"}, 2, "mismatch/posterior.json describes other particles than {in}/mismatch/particles.csv (1000 particles, ESS 226; the file has 2, ESS 2): write both with one hrcsim posterior --out", true},
      {"sweep_vary_twice", {"sweep", s, p, "--vary", "timing.interval=60,70", "--vary", "timing.interval=80"}, 2, "--vary timing.interval is given twice (timing.interval=60,70 and timing.interval=80): give one axis per path", true},
      {"sweep_wrong_type", {"sweep", s, p, "--vary", "timing.interval=fast,slow"}, 2, "timing.interval: expected a number > 0, got \"fast\""},
      {"sweep_out_of_range_point", {"sweep", s, p, "--vary", "timing.interval=0,10"}, 2, "timing.interval: expected a number > 0, got 0", true},
      {"sweep_meaningless_point", {"sweep", s, p, "--set", "robot.deliver_s=6", "--vary", "timing.interval=5,60"}, 2, "timing.interval: expected at least robot.deliver_s = 6 s", true},
      {"sweep_zero_reps", {"sweep", s, p, "--vary", "timing.interval=60", "--reps", "0"}, 2, "--reps"},
      {"sweep_zero_threads", {"sweep", s, p, "--vary", "timing.interval=60", "--threads", "0"}, 2, "--threads"},
      {"sweep_misspelt_option", {"sweep", s, p, "--vary", "timing.interval=60", "--thread", "2"}, 2, "sweep: unknown option --thread (did you mean --threads?)"},
      {"sweep_shard_out_of_range", {"sweep", s, p, "--vary", "timing.interval=60", "--shard", "4/3"}, 2, "--shard: expected K/N with 1 <= K <= N, got '4/3'"},
      {"sweep_vary_number_overflow", {"sweep", s, p, "--vary", "timing.interval=60,1e400"}, 2, "--vary timing.interval=60,1e400: number overflow parsing '1e400'"},
      {"sweep_shard_malformed", {"sweep", s, p, "--vary", "timing.interval=60", "--shard", "1-3"}, 2, "--shard: expected K/N"},
      {"sweep_shard_without_out", {"sweep", s, p, "--vary", "timing.interval=60", "--shard", "1/3"}, 2, "--shard needs --out", true},
      {"sweep_resume_without_out", {"sweep", s, p, "--vary", "timing.interval=60", "--resume"}, 2, "--resume needs --out", true},
      {"sweep_shard_with_raw", {"sweep", s, p, "--vary", "timing.interval=60", "--shard", "1/2", "--raw", "{in}/raw.csv"}, 2, "--raw cannot be combined with --shard"},
      {"sweep_no_vary", {"sweep", s, p}, 2, "--vary is required"},
      // replicate --posterior: the particles file
      {"replicate_posterior_missing_column", {"replicate", s, p, "--posterior", "{in}/particles_nocol.csv"}, 2, "particles_nocol.csv: expected the columns of hrcsim posterior's particles.csv (the free paths, then weight and distance); 'distance' is missing"},
      {"replicate_posterior_negative_weight", {"replicate", s, p, "--posterior", "{in}/particles_negative.csv"}, 2, "particles_negative.csv:3: weight -1 is negative"},
      {"replicate_posterior_zero_weights", {"replicate", s, p, "--posterior", "{in}/particles_zero.csv"}, 2, "particles_zero.csv: every weight is zero"},
      {"replicate_posterior_foreign_column", {"replicate", s, p, "--posterior", "{in}/particles_foreign.csv"}, 2, "column 'robot.speed' is not a numeric value of the scenario"},
      {"replicate_posterior_text_value", {"replicate", s, p, "--posterior", "{in}/particles_text.csv"}, 2, "particles_text.csv:2: column 'human.proximity_slowdown': expected a finite number, got 'high'"},
      {"replicate_posterior_with_seeds", {"replicate", s, p, "--seeds", "3", "--posterior", "{in}/particles_text.csv"}, 2, "--posterior goes with one replication, not --seeds", true},
      // posterior
      {"posterior_free_not_numeric", {"posterior", s, p, "--free", "timing.anchor=0:1"}, 2, "--free timing.anchor: not a numeric scenario value"},
      {"posterior_free_unknown", {"posterior", s, p, "--free", "timing.intervall=40:80"}, 2, "--free timing.intervall: not a numeric scenario value"},
      {"posterior_free_reversed", {"posterior", s, p, "--free", "timing.interval=80:40"}, 2, "--free timing.interval=80:40: expected lower < upper"},
      {"posterior_free_empty", {"posterior", s, p, "--free", "timing.interval=60:60"}, 2, "expected lower < upper"},
      {"posterior_free_malformed", {"posterior", s, p, "--free", "timing.interval"}, 2, "expected key.path=lower:upper"},
      {"posterior_few_particles", {"posterior", s, p, "--particles", "5"}, 2, "--particles: expected an integer in [10, 10000000], got 5"},
      {"posterior_min_acceptance", {"posterior", s, p, "--min-acceptance", "1.5"}, 2, "--min-acceptance: expected a number in [0, 1)"},
      {"posterior_budget_below_particles", {"posterior", s, p, "--particles", "50", "--max-simulations", "20"}, 2, "--max-simulations: expected at least --particles (50)"},
      {"posterior_kernel", {"posterior", s, p, "--kernel", "gauss"}, 2, "--kernel"},
      {"posterior_kernel_scale_zero", {"posterior", s, p, "--kernel-scale", "0"}, 2, "--kernel-scale: expected a number in (0, 100], got 0"},
      {"posterior_defensive_one", {"posterior", s, p, "--defensive", "1"}, 2, "--defensive: expected a share in [0, 1), got 1"},
      {"posterior_target_tolerance_negative", {"posterior", s, p, "--target-tolerance=-1"}, 2, "--target-tolerance: expected a finite number >= 0, got -1"},
      {"posterior_resume_foreign_journal", {"posterior", s, p, "--particles", "20", "--out", "{in}/post", "--resume", "--quiet"}, 2, "{in}/post.journal: the journal belongs to a different posterior (scenario, targets, priors or sampler options); remove it or run without --resume"},
      {"posterior_resume_make_targets", {"posterior", s, p, "--make-targets", "{in}/t.json", "--resume"}, 2, "posterior --make-targets: not with --resume (one study, nothing to continue)"},
      {"posterior_recycle_with_model_choice", {"posterior", s, p, "--recycle", "--compare-models", "--null-model", "human.proximity_slowdown=0"}, 2, "--recycle: recycling pools one model's generations; not with --compare-models"},
      {"posterior_null_not_free", {"posterior", s, p, "--compare-models", "--null-model", "adaptive.lead_s=0", "--free", "human.proximity_slowdown=0:1"}, 2, "--null-model adaptive.lead_s=0: adaptive.lead_s is not one of the --free parameters"},
      {"posterior_null_malformed", {"posterior", s, p, "--compare-models", "--null-model", "human.proximity_slowdown=none"}, 2, "--null-model human.proximity_slowdown=none: expected key.path=number"},
      {"posterior_no_out", {"posterior", s, p}, 2, "--out DIR is required", true},
      {"posterior_out_under_file", {"posterior", s, p, "--out", "{in}/a_file/post"}, 2, "a_file"},
      // calibrate: the held-out studies must not be the fit's own
      {"calibrate_holdout_seed_is_the_fits", {"calibrate", s, p, "--holdout-seed", "20161", "--starts", "1", "--max-evals", "2"}, 2, "--holdout-seed: 20161 is the scenario's seed, whose replications the fit uses; choose another"},
      // sensitivity
      {"sensitivity_samples_not_power_of_two", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=0:1", "--vary", "robot.deliver_s=1:5", "--samples", "1000"}, 2, "--samples: expected a power of two (the Sobol' sequence is balanced only then), got 1000; the nearest are 512 and 1024"},
      // 2^31 - 1 is not a power of two and over the range: the range speaks first (the nearest
      // powers were once computed as int shifts, 1 << 31 overflowing)
      {"sensitivity_samples_over_range", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=0:1", "--vary", "robot.deliver_s=1:5", "--samples", "2147483647"}, 2, "--samples: expected an integer in [2, 1073741824], got 2147483647"},
      {"sensitivity_shard_without_out", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=0:1", "--vary", "robot.deliver_s=1:5", "--shard", "1/2"}, 2, "--shard needs --out", true},
      {"sensitivity_shard_out_of_range", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=0:1", "--vary", "robot.deliver_s=1:5", "--shard", "3/2", "--out", "{in}/p.jsonl"}, 2, "--shard: expected K/N with 1 <= K <= N, got '3/2'"},
      {"sensitivity_levels_odd", {"sensitivity", s, p, "--method", "morris", "--vary", "human.proximity_slowdown=0:1", "--levels", "5"}, 2, "--levels: expected an even number (Morris' step is half the grid), got 5"},
      {"sensitivity_levels_over_range", {"sensitivity", s, p, "--method", "morris", "--vary", "human.proximity_slowdown=0:1", "--levels", "1002"}, 2, "--levels: expected an integer in [2, 1000], got 1002"},
      {"sensitivity_one_input", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=0:1"}, 2, "--method sobol: at least 2 inputs are needed"},
      {"sensitivity_reversed_range", {"sensitivity", s, p, "--vary", "human.proximity_slowdown=1:0", "--vary", "robot.deliver_s=1:5"}, 2, "--vary human.proximity_slowdown=1:0: expected lower < upper"},
      {"sensitivity_not_numeric", {"sensitivity", s, p, "--vary", "timing.anchor=0:1", "--vary", "robot.deliver_s=1:5"}, 2, "--vary timing.anchor: not a numeric scenario value"},
      {"sensitivity_unknown_method", {"sensitivity", s, p, "--method", "fast", "--vary", "robot.deliver_s=1:5"}, 2, "--method: expected sobol, morris or shapley, got 'fast'"},
      {"sensitivity_unknown_function", {"sensitivity", "--function", "rosenbrock"}, 2, "--function: expected ishigami, sobol-g or correlated-linear, got 'rosenbrock'"},
      {"validate_without_check", {"validate", "--out", "{in}/loo"}, 2, "validate: name the check, --leave-one-out (the only one so far)"},
      {"validate_without_out", {"validate", "--leave-one-out"}, 2, "validate --leave-one-out: --out DIR is required (DIR/loo.json)"},
      {"validate_misspelt_free", {"validate", "--leave-one-out", "--out", "{in}/loo", "--free", "human.proximty_slowdown=0:1"}, 2, "human.proximty_slowdown"},
      {"sensitivity_shapley_without_dependence", {"sensitivity", s, "{in}/own.json", "--method", "shapley"}, 2, "--method shapley takes its dependent inputs from --posterior particles.csv (the shipped posterior describes the shipped scenario only; or --function correlated-linear); for independent --vary inputs use --method sobol"},
      {"sensitivity_shapley_with_vary", {"sensitivity", s, p, "--method", "shapley", "--vary", "robot.deliver_s=1:5"}, 2, "--method shapley: the inputs are the posterior's unknowns (or the function's); leave out --vary"},
      {"plan_empty_subjects", {"plan", "--subjects", "", "--reps", "2"}, 2, "--subjects: expected the numbers of subjects, from:to:step or a,b,c (e.g. 20:200:20)", true},
      {"plan_one_subject", {"plan", "--subjects", "1,10", "--reps", "2"}, 2, "--subjects 1,10: expected whole numbers of subjects in [2, 1000000], got 1", true},
      {"plan_missing_targets", {"plan", "--subjects", "10", "--reps", "2", "--targets", "{in}/missing_targets.json"}, 2, "missing_targets.json: cannot open targets file", true},
      {"plan_point_and_posterior", {"plan", "--subjects", "10", "--point", "--posterior", "{in}/particles_degenerate.csv"}, 2, "--point and --posterior both given", true},
      {"plan_posterior_unconverged", {"plan", "--subjects", "10", "--reps", "2", "--posterior", "{in}/particles_degenerate.csv"}, 2, "particles_degenerate.csv: the posterior did not converge", true},
      {"plan_function_with_posterior", {"plan", "--subjects", "10", "--function", "paired-t", "--posterior", "{in}/particles_degenerate.csv"}, 2, "--function paired-t has no unknowns to draw: leave out --posterior", true},
      {"plan_unknown_function", {"plan", "--subjects", "10", "--function", "unpaired-t"}, 2, "--function: expected paired-t, got 'unpaired-t'", true},
      {"replicate_resume_without_seeds", {"replicate", "--resume"}, 2, "--resume goes with --seeds: one study has nothing to resume", true},
      {"plan_resume_without_out", {"plan", "--subjects", "10", "--reps", "2", "--resume"}, 2, "--resume needs --out: the journal of finished studies lives beside it", true},
      {"calibrate_resume_without_report", {"calibrate", "--starts", "1", "--max-evals", "2", "--resume"}, 2, "--resume needs --report or --out: the journal of finished starts lives beside it", true},
      {"plan_shard_with_report", {"plan", "--subjects", "10", "--reps", "2", "--shard", "1/2", "--out", "{in}/p.jsonl", "--report", "{in}/p.html"}, 2, "--shard writes a part file only: --report and --json come from the merged plan", true},
      {"sweep_point_and_posterior", {"sweep", s, p, "--vary", "timing.interval=60,70", "--point", "--posterior", "{in}/particles_degenerate.csv"}, 2, "--point and --posterior both given", true},
      {"sensitivity_shapley_unconverged", {"sensitivity", s, p, "--method", "shapley", "--posterior", "{in}/particles_degenerate.csv"}, 2, "particles_degenerate.csv: the posterior did not converge"},
      {"sensitivity_correlated_needs_shapley", {"sensitivity", "--function", "correlated-linear"}, 2, "--function correlated-linear has dependent inputs: use --method shapley"},
      {"sensitivity_rho_out_of_range", {"sensitivity", "--method", "shapley", "--function", "correlated-linear", "--rho", "1"}, 2, "--rho: expected a correlation strictly between -1 and 1, got 1"},
      {"sweep_raw_in_missing_dir", {"sweep", s, p, "--vary", "timing.interval=60", "--raw", "{in}/nowhere/raw.csv"}, 2, "nowhere/raw.csv: cannot write"},
      // the command line itself
      {"misspelt_command", {"replcate"}, 2, "unknown command 'replcate' (did you mean 'replicate'?)"},
  };
}

// Test names say which case failed; the raw bytes gtest would print say nothing.
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class BadInputTable : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTable, OneLineExitCodeNoOutput) {
  const BadInput& c = GetParam();
  const std::string out = fresh_dir(std::string("bad_out_") + c.name);
  const std::string in = write_inputs(c.name);
  std::vector<std::string> args;
  for (std::string a : c.args) {
    if (const auto at = a.find("{in}"); at != std::string::npos)
      a.replace(at, 4, in);
    args.push_back(a);
  }
  // Where a command writes files, point them at `out`, which must stay empty.
  const bool names_output = std::any_of(args.begin(), args.end(), [](const std::string& a) {
    return a == "--out" || a == "--out-dir";
  });
  if (args[0] == "run" && !names_output)
    args.insert(args.end(), {"--out", out + "/r.csv"});
  else if (args[0] == "replicate" && !names_output)
    args.insert(args.end(), {"--out-dir", out + "/rep"});
  else if (args[0] == "sweep" && c.to_stdout)
    args.insert(args.end(), {"--quiet", "--reps", "2", "--subjects", "4"});
  else if (args[0] == "sweep")
    args.insert(args.end(), {"--out", out + "/s.csv", "--quiet", "--reps", "2", "--subjects", "4"});
  else if (args[0] == "analyze")
    args.push_back("--json");
  else if (args[0] == "sensitivity") {
    if (!names_output && !c.to_stdout)
      args.insert(args.end(), {"--out", out + "/sens.csv"});
    args.insert(args.end(), {"--quiet", "--subjects", "4"});
  }
  else if (args[0] == "posterior" && !names_output && !c.to_stdout)
    args.insert(args.end(), {"--out", out + "/post", "--quiet"});
  const auto r = cli(args);
  std::string fragment = c.fragment;
  for (auto at = fragment.find("{in}"); at != std::string::npos; at = fragment.find("{in}"))
    fragment.replace(at, 4, in);
  EXPECT_EQ(r.code, c.code);
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("hrcsim: ", 0), 0u) << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout must stay empty (or valid JSON): " << r.out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(out))
    EXPECT_FALSE(entry.is_regular_file()) << "left behind: " << entry.path();
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, BadInputTable, ::testing::ValuesIn(cases()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(BadInputTable, CoversEveryCommandWithAtLeastThirtyCases) {
  const auto all = cases();
  EXPECT_GE(all.size(), 30u);
  for (const std::string command : {"run", "replicate", "analyze", "sweep"})
    EXPECT_GE(std::count_if(all.begin(), all.end(),
                            [&](const BadInput& c) { return c.args[0] == command; }),
              5)
        << command;
}

} // namespace
