// `hrcsim posterior --certify N`: does the posterior's procedure say how sure it is, on truths
// we know? Simulation-based calibration (Talts, Betancourt, Simpson, Vehtari & Gelman 2018) over
// N truths drawn from the prior. One reference table of studies simulated at prior draws is
// shared by every truth (amortised ABC): each truth's posterior is its `accept` nearest studies
// in the posterior's own distance (rejection ABC, the target that ABC-SMC reaches generation by
// generation), so N truths cost one table. Per unknown: the truth's rank among its posterior
// draws, the ranks' ECDF against the uniform with its simultaneous 95 % band (Säilynoja, Bürkner
// & Vehtari 2022), the share of truths inside the central 50, 80, 90 and 95 % intervals with
// Wilson intervals, and a verdict in words. Deterministic at any thread count.
#pragma once

#include "lab/job.hpp"
#include "jobs/parts.hpp"
#include "jobs/posterior_job.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hrcsim::lab {

struct CertifyOptions {
  /// The scenario, overrides, targets (which figures, on which scales), priors, threads and the
  /// output folder (out_dir; empty: write nothing); the sampler's own options (particles,
  /// tolerances) do not apply. The seed is study.seed.
  PosteriorOptions posterior;
  int truths = 200;               ///< N, at least 20
  std::uint64_t table = 200'000;  ///< studies in the reference table, at least 10 x accept
  int accept = 100;               ///< each truth's posterior draws (its nearest studies), 10..table/10
  /// Each truth's draws regression-adjusted (Beaumont, Zhang & Balding 2002, local-linear on the
  /// logit of the support, Epanechnikov weights): is the sharper posterior still calibrated?
  /// Integer unknowns are never adjusted.
  bool adjust = false;
  /// "K/N": only this shard's blocks of the table's studies, written to the part file
  /// posterior.out_dir names (not a folder); `hrcsim merge` of every shard writes the folder.
  std::string shard;
};

/// The nominal levels whose coverage is reported.
inline constexpr double certify_levels[] = {0.5, 0.8, 0.9, 0.95};

struct CertifyRun {
  nlohmann::json report;   ///< certificate.json
  std::string ranks_csv;   ///< truth, path, value, rank, q025, q05, ..., q975 of its posterior, tolerance
  std::string ecdf_csv;    ///< path, z, difference, lower, upper: the figure's data
  std::string coverage_csv; ///< path, level, inside, of, share, low, high
  bool worker = false;      ///< an MPI worker rank: it simulated studies for rank 0, holds nothing
  bool part = false;        ///< a shard: its studies went to the part file, nothing else is made
};

/// OptionError for options out of range; ScenarioError for a bad scenario or priors file;
/// Interrupted (nothing written) when control.cancel is set. With posterior.out_dir, writes
/// certificate.json, ranks.csv, ecdf.csv and coverage.csv there, each atomically, at the end;
/// the studies are simulated on lab::run_farm (threads, or the ranks under mpirun), each
/// finished block of 1024 journalled to OUT_DIR.certificate.journal, which posterior.resume
/// continues.
CertifyRun run_certificate(const CertifyOptions& options, const JobControl& control = {});

/// The folder's four files (name, bytes), as run_certificate writes them.
std::vector<std::pair<std::string, std::string>> certificate_files(const CertifyRun& run);

/// The request a shard's part carries (every option the bytes depend on), and the certificate
/// from the parts of every shard: the unsharded run's, once the files the request names still
/// make the problem the shards simulated (PartError otherwise).
nlohmann::json certificate_request(const CertifyOptions& options);
CertifyRun merge_certificate_parts(const std::vector<Part>& parts);

} // namespace hrcsim::lab
