# The pointwise level gamma that makes the rank-ECDF band simultaneous at 95 %, from bayesplot
# (Debian: r-cran-bayesplot), the R package of Saeilynoja, Buerkner & Vehtari (2022)'s method:
# its adjust_gamma() with one sample (L = 1) runs their optimisation method, which computes the
# band's simultaneous coverage exactly for N uniform values at the points 1..K-1 over K, the
# points of ranks 0..K-1. hrcsim's stats::rank_ecdf finds gamma by simulation; the test compares.
# Writes data/reference/rank_band/gamma.csv and its README with the versions and the call.
#   Rscript scripts/make_reference_rank_band.R
suppressPackageStartupMessages(library(bayesplot))
out <- "data/reference/rank_band"
dir.create(out, recursive = TRUE, showWarnings = FALSE)
rows <- NULL
for (N in c(50, 100, 200)) for (K in c(11, 21, 41)) {
  g <- bayesplot:::adjust_gamma(N = N, L = 1, K = K, prob = 0.95)
  rows <- rbind(rows, data.frame(n = N, points = K, level = 0.95, gamma = g))
}
write.csv(rows, file.path(out, "gamma.csv"), row.names = FALSE)
writeLines(c(
  "# rank_band: gamma of the simultaneous 95 % rank-ECDF band",
  "",
  paste0("Made by `scripts/make_reference_rank_band.R` with ", R.version.string, " and bayesplot ",
         as.character(packageVersion("bayesplot")), " (Debian packages)."),
  "",
  "Each row: `bayesplot:::adjust_gamma(N = n, L = 1, K = points, prob = level)`, the optimisation",
  "method of Saeilynoja, Buerkner & Vehtari (2022) for one sample of n uniform values evaluated at",
  "z = 1..points-1 over points: for ranks 0..L that is points = L + 1."),
  file.path(out, "README.md"))
