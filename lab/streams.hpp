// Every random stream a job takes, in one table. A stream is make_stream(seed, replication,
// subject, round) (sim/random.hpp): a study's are rounds 0..R of its replication, and draws that
// are no study's (a parameter drawn for a study, a sampler's perturbation) take a side round
// above every study's, keyed by a replication of their own. Two jobs that must not share random
// numbers take disjoint replication ranges (at the same round); where two ranges overlap, the
// table says so and why it is harmless, and tests/lab/streams_test.cpp fails on any overlap the
// table does not declare. The jobs take their constants from here, so the table is what runs.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace hrcsim::lab::streams {

inline constexpr std::uint64_t two_to(int k) { return std::uint64_t{1} << k; }

// Study replications.
/// ABC-SMC: proposal a of generation t simulates replication t * 2^32 + a.
inline constexpr std::uint64_t abc_generation_stride = two_to(32);
/// Sensitivity's extra studies for noise_share start here.
inline constexpr std::uint64_t sensitivity_noise_first = two_to(40);
/// Posterior predictive draw i (replicate --posterior, sweep and plan over the posterior keep
/// their own replications: see the table) simulates replication 2^61 + i.
inline constexpr std::uint64_t predictive_first = two_to(61);
/// The certificate's reference table: study j is replication 2^61 + j.
inline constexpr std::uint64_t certificate_table_first = two_to(61);
/// The certificate's truths: truth i's study is replication 2^61 + 2^48 + i.
inline constexpr std::uint64_t certificate_truth_first = two_to(61) + two_to(48);
/// validate --leave-one-out: left-out target t's predictive draw i is 2^61 + 2^50 (t + 1) + i.
inline constexpr std::uint64_t validate_predictive_first = two_to(61);
inline constexpr std::uint64_t validate_target_stride = two_to(50);
/// posterior --make-targets: the synthetic study ("known truth").
inline constexpr std::uint64_t truth_replication = two_to(62);

// Side rounds (a study's rounds are 0..R, R the rounds per subject).
/// ABC-SMC's perturbations: replication a (the proposal), subject t (the generation).
inline constexpr std::uint64_t abc_sampler_round = two_to(62);
/// A particle drawn from a posterior for draw i: replication i.
inline constexpr std::uint64_t posterior_draw_round = two_to(62) + 1;
/// The certificate's parameter draws: the replication of the study they are drawn for.
inline constexpr std::uint64_t certificate_draw_round = two_to(62) + 7;
/// plan --function paired-t: study r's differences, replication r.
inline constexpr std::uint64_t paired_t_round = two_to(62) + 7;

/// One range of replications at one round band, inclusive, under the option limits that bound
/// it (`bound`).
struct Range {
  std::string_view name;
  std::uint64_t round; ///< 0: a study's rounds 0..R; else this side round
  std::uint64_t first, last;
  std::string_view bound;
  /// The names of the ranges it may overlap, and why that is harmless; empty: apart from all.
  std::string_view shares_with;
};

// The option limits that keep the ranges apart; the jobs check their options against these.
inline constexpr std::uint64_t max_draws = 1000000;       // --posterior-draws, --draws, --reps
inline constexpr std::uint64_t max_truths = 100000;       // --certify
inline constexpr std::uint64_t max_table = 100000000;     // --table, far below the truths' 2^48
// Bounds no option reaches (AbcOptions::max_generations is 50 and not an option; a targets file
// has a handful of targets), assumed here rather than checked.
inline constexpr std::uint64_t max_generations = 1024;
inline constexpr std::uint64_t max_targets = 1024;

inline constexpr std::array<Range, 12> table{{
    {"studies", 0, 0, two_to(40) - 1,
     "replication r of run, replicate, replicate --seeds, sweep and plan reps, calibrate's fit, sensitivity's "
     "sample rows (row * reps + k); below 2^40 = 1.1e12 studies",
     "abc proposals: a proposal's study at its own parameters; no answer compares it with another job's study"},
    {"abc proposals", 0, 0, max_generations * abc_generation_stride - 1,
     "generation t < 1024, proposal a < 2^32 (4.3e9 studies in one generation)",
     "studies: as there; sensitivity noise: never in one job"},
    {"sensitivity noise", 0, sensitivity_noise_first, two_to(50) - 1,
     "2^40 + (k * noise_studies + s) * reps + j below 2^50 (k, s, reps <= 1e5)",
     "abc proposals: never in one job"},
    {"posterior predictive", 0, predictive_first, predictive_first + max_draws - 1,
     "draw i < 1e6 (--posterior-draws)",
     "certificate table: the certificate's check and replicate's answer are never compared"},
    {"certificate table", 0, certificate_table_first, certificate_table_first + max_table - 1,
     "study j < 1e8 (--table)",
     "posterior predictive: as there"},
    {"certificate truths", 0, certificate_truth_first, certificate_truth_first + max_truths - 1,
     "truth i < 1e5 (--certify)", ""},
    {"validate predictive", 0, validate_predictive_first + validate_target_stride,
     validate_predictive_first + validate_target_stride * max_targets + max_draws - 1,
     "target t < 1024, draw i < 1e6 (--draws)", ""},
    {"make-targets truth", 0, truth_replication, truth_replication, "one study", ""},
    {"abc sampler", abc_sampler_round, 0, two_to(32) - 1, "proposal a < 2^32 (subject: the generation)", ""},
    {"posterior draws", posterior_draw_round, 0, max_draws - 1,
     "draw i < 1e6: replicate's --posterior-draws, sweep's and plan's --reps (draw r of replication r)", ""},
    {"certificate draws", certificate_draw_round, certificate_table_first,
     certificate_truth_first + max_truths - 1, "the table's and the truths' replications",
     ""},
    {"paired-t draws", paired_t_round, 0, max_draws - 1, "study r < 1e6 (--reps)", ""},
}};

} // namespace hrcsim::lab::streams
