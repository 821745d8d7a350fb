// `hrcsim validate --leave-one-out`: does the posterior predict the paper's figures it was not
// given? For each calibration target in turn, the posterior given the other figures, then the
// posterior predictive distribution of the left-out figure over studies of the paper's size;
// a well-specified model puts each published figure inside its 90 % predictive interval about
// nine times in ten. Also, from the posterior given every figure, the predictive probability of
// the paper's statements that are no calibration target (its significance decisions, such as
// the non-significant block effect on idle time, p = 0.192).
#pragma once

#include "lab/job.hpp"
#include "jobs/posterior_job.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace hrcsim::lab {

struct ValidateOptions {
  PosteriorOptions posterior; ///< scenario, targets, free parameters, sampler budget (out_dir unused)
  int draws = 400;            ///< predictive studies per left-out figure and for the statements
  /// false: the leave-one-out rows only, without the posterior given every figure and the
  /// statements' probabilities (a synthetic truth's coverage needs only the rows: one posterior
  /// fewer of n + 1).
  bool statements = true;
  std::string out_dir;        ///< writes loo.json there (atomically, at the end)
  /// Each finished stage (a left-out figure's row, then the statements) goes to the journal
  /// `out_dir`.journal as it completes; with `resume` the stages it holds for the same validation
  /// are kept instead of rerun (the same loo.json as an uninterrupted run), else it is discarded.
  bool resume = false;
};

struct ValidateRun {
  /// loo.json: {"targets": [{target, paper, q05, q50, q95, inside_90, posterior (its verdict)}],
  /// "coverage": {inside, of, share}, "statements": [{claim, paper, probability, probability_95}],
  /// "all_converged", "draws", "particles", "max_simulations", "hrcsim"}. Without statements:
  /// "statements" is empty, "posterior_given_all" null and all_converged judges the rows only.
  nlohmann::json report;
  bool worker = false; ///< an MPI worker rank: simulated its share, holds no result
};

/// Runs len(targets) + 1 posteriors (each left-out one, then all, unless !statements) and their
/// predictive draws.
/// Interrupted when control.cancel is set (loo.json not written; the finished stages stay in the
/// journal); the errors of run_posterior; PartError for a journal of another validation with
/// `resume`.
ValidateRun run_leave_one_out(const ValidateOptions& options, const JobControl& control = {},
                              const std::function<void(const std::string&)>& on_stage = {});

} // namespace hrcsim::lab
