# Regenerates data/reference/between/: one-way between-subject datasets (tidy long CSV, columns
# subject, model, value) and what R says about them at 17 significant digits: Welch's ANOVA
# (oneway.test), Levene's test centred on the mean and on the median (car::leveneTest),
# Games-Howell pairs (rstatix's formulas; p from ptukey at full precision, where rstatix rounds
# to 3 digits), Kruskal-Wallis (kruskal.test), eta and omega squared (effectsize), and
# Shapiro-Wilk on the one-way residuals (shapiro.test). Also data/reference/shapiro.csv:
# shapiro.test at n = 3, 11, 12, 5000 on deterministic samples.
# Usage (from the repository root): Rscript scripts/make_reference_between.R
# Needs the Debian packages r-base-core, r-cran-car, r-cran-effectsize.
suppressPackageStartupMessages({ library(car); library(effectsize) })

out <- "data/reference/between"
dir.create(out, showWarnings = FALSE, recursive = TRUE)
fmt <- function(x) ifelse(is.na(x), "null", sprintf("%.17g", x))
obj <- function(...) {
  x <- list(...)
  paste0("{", paste(sprintf('"%s": %s', names(x), unlist(x)), collapse = ", "), "}")
}
calls <- character(0)

write_case <- function(name, data) {
  path <- file.path(out, paste0(name, ".csv"))
  write.csv(data, path, row.names = FALSE, quote = FALSE)
  data <- read.csv(path, stringsAsFactors = FALSE, colClasses = c("character", "character", "numeric"))
  data$model <- factor(data$model, levels = unique(data$model))
  lv <- levels(data$model); k <- length(lv)
  welch <- oneway.test(value ~ model, data, var.equal = FALSE)
  lev_mean <- leveneTest(value ~ model, data, center = mean)
  lev_median <- leveneTest(value ~ model, data, center = median)
  lev <- function(t) obj(F = fmt(t$`F value`[1]), df1 = fmt(t$Df[1]), df2 = fmt(t$Df[2]),
                         p = fmt(t$`Pr(>F)`[1]))
  kw <- kruskal.test(value ~ model, data)
  fit <- aov(value ~ model, data)
  eta <- eta_squared(fit, partial = FALSE)$Eta2
  omega <- omega_squared(fit, partial = FALSE)$Omega2
  sw <- shapiro.test(residuals(fit))
  n <- tapply(data$value, data$model, length)
  m <- tapply(data$value, data$model, mean)
  v <- tapply(data$value, data$model, var)
  gh <- character(0)
  for (j in seq_len(k - 1)) for (i in (j + 1):k) {
    diff <- m[[i]] - m[[j]]
    s2 <- v[[i]] / n[[i]] + v[[j]] / n[[j]]
    df <- s2^2 / ((v[[i]] / n[[i]])^2 / (n[[i]] - 1) + (v[[j]] / n[[j]])^2 / (n[[j]] - 1))
    t <- abs(diff) / sqrt(s2)
    q <- qtukey(0.95, k, df)
    gh <- c(gh, obj(a = sprintf('"%s"', lv[i]), b = sprintf('"%s"', lv[j]), diff = fmt(diff),
                    lwr = fmt(diff - q * sqrt(s2 / 2)), upr = fmt(diff + q * sqrt(s2 / 2)),
                    t = fmt(t), df = fmt(df),
                    p_adj = fmt(ptukey(t * sqrt(2), k, df, lower.tail = FALSE))))
  }
  calls <<- c(calls, sprintf(paste0(
    "%s: oneway.test(value ~ model, var.equal = FALSE); car::leveneTest(value ~ model, center = ",
    "mean | median); kruskal.test(value ~ model); effectsize::eta_squared(aov(value ~ model), ",
    "partial = FALSE), omega_squared(..., partial = FALSE); shapiro.test(residuals(aov(...)))"), name))
  writeLines(paste0("{", paste(c(
    sprintf('"welch": %s', obj(F = fmt(unname(welch$statistic)), df1 = fmt(unname(welch$parameter[1])),
                                df2 = fmt(unname(welch$parameter[2])), p = fmt(welch$p.value))),
    sprintf('"levene": {"mean": %s, "median": %s}', lev(lev_mean), lev(lev_median)),
    sprintf('"kruskal": %s', obj(chi2 = fmt(unname(kw$statistic)), df = fmt(unname(kw$parameter)),
                                  p = fmt(kw$p.value))),
    sprintf('"effect": %s', obj(eta2 = fmt(eta), omega2 = fmt(omega))),
    sprintf('"residual_normality": %s', obj(W = fmt(unname(sw$statistic)), p = fmt(sw$p.value))),
    sprintf('"games_howell": [%s]', paste(gh, collapse = ",\n  "))), collapse = ",\n "), "}"),
    file.path(out, paste0(name, ".expected.json")))
}

long <- function(model, value) data.frame(subject = paste0("u", seq_along(value)), model = model,
                                          value = value)
write_case("chickwts", long(as.character(chickwts$feed), chickwts$weight))
write_case("plantgrowth", long(as.character(PlantGrowth$group), PlantGrowth$weight))
write_case("insectsprays", long(as.character(InsectSprays$spray), InsectSprays$count))
write_case("warpbreaks_tension", long(paste0("tension", warpbreaks$tension), warpbreaks$breaks))
write_case("iris_sepal_width", long(as.character(iris$Species), iris$Sepal.Width))
write_case("toothgrowth_dose", long(paste0("dose", ToothGrowth$dose), ToothGrowth$len))

# Shapiro-Wilk at the algorithm's edges: n = 3 (exact p), 11 and 12 (the switch between its two
# p-value approximations), 5000 (the largest n R accepts). Samples x_i = sin(i)^3 + i / n
# (i = 1..n), easy to rebuild in any language.
sw <- t(sapply(c(3, 4, 5, 6, 11, 12, 50, 5000), function(n) {
  x <- sin(seq_len(n))^3 + seq_len(n) / n
  s <- shapiro.test(x)
  c(n = n, W = unname(s$statistic), p = s$p.value)
}))
write.csv(data.frame(n = sw[, 1], W = sprintf("%.17g", sw[, 2]), p = sprintf("%.17g", sw[, 3])),
          "data/reference/shapiro.csv", row.names = FALSE, quote = FALSE)

writeLines(c(
  "# R reference results for one-way between-subject analyses",
  "",
  "Made by `Rscript scripts/make_reference_between.R` (do not edit by hand).",
  paste0("R version: ", R.version.string, "; car ", packageVersion("car"), ", effectsize ",
         packageVersion("effectsize"), "."),
  "",
  "Each `<name>.csv` is a one-way dataset in tidy long form (`subject` one per row, `model`,",
  "`value`), from R's datasets package: chickwts, PlantGrowth, InsectSprays, warpbreaks",
  "(breaks by tension), iris (Sepal.Width by Species), ToothGrowth (len by dose).",
  "`<name>.expected.json` holds R's results at 17 significant digits. Games-Howell pairs are",
  "(a later level, b earlier, diff = mean_a - mean_b) with rstatix's formulas: t = |diff| /",
  "sqrt(v_a/n_a + v_b/n_b), Welch df, p = ptukey(t sqrt 2, k, df, lower.tail = FALSE), interval",
  "diff -/+ qtukey(0.95, k, df) sqrt((v_a/n_a + v_b/n_b) / 2): `lwr`/`upr` carry qtukey's ~1e-4",
  "error, so tests hold them to that.",
  "",
  "`../shapiro.csv`: shapiro.test(x) for x_i = sin(i)^3 + i/n, i = 1..n.",
  "",
  "Calls:",
  paste0("- ", calls)), file.path(out, "README.md"))
