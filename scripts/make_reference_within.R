# Regenerates data/reference/within/: one-factor within-subject datasets (tidy long CSV, columns
# subject, model, value) and what R says about them, at 17 significant digits, as the oracle for
# stats/repeated_measures tests: afex's repeated-measures ANOVA (car's Mauchly test and
# Greenhouse-Geisser / Huynh-Feldt epsilons), ges / pes, Shapiro-Wilk on the block model's
# residuals, paired t-tests with Holm and Bonferroni
# adjustment, Cohen's d_z, Wilcoxon signed-rank tests, the Friedman test and Kendall's W.
# Usage (from the repository root): Rscript scripts/make_reference_within.R
# Needs the Debian packages r-base-core, r-cran-afex, r-cran-car, r-cran-rstatix.
suppressPackageStartupMessages({ library(afex); library(rstatix) })

out <- "data/reference/within"
dir.create(out, showWarnings = FALSE, recursive = TRUE)
fmt <- function(x) ifelse(is.na(x), "null", sprintf("%.17g", x))
calls <- character(0)
obj <- function(...) {
  x <- list(...)
  paste0("{", paste(sprintf('"%s": %s', names(x), unlist(x)), collapse = ", "), "}")
}

write_data <- function(name, data) {
  path <- file.path(out, paste0(name, ".csv"))
  write.csv(data, path, row.names = FALSE, quote = FALSE)
  read.csv(path, stringsAsFactors = FALSE, colClasses = c("character", "character", "numeric"))
}

write_case <- function(name, data) {
  data <- write_data(name, data)
  data$model <- factor(data$model, levels = unique(data$model))
  data$subject <- factor(data$subject, levels = unique(data$subject))
  levels_ <- levels(data$model)
  k <- length(levels_)
  fit <- suppressMessages(aov_ez("subject", "value", data, within = "model",
                                 anova_table = list(correction = "none", es = c("ges", "pes"))))
  s <- summary(fit)
  uni <- s$univariate.tests
  tab <- fit$anova_table
  rm <- list(F = fmt(tab$F), df1 = fmt(tab$`num Df`), df2 = fmt(tab$`den Df`),
             p = fmt(tab$`Pr(>F)`), ss_effect = fmt(uni["model", "Sum Sq"]),
             ss_error = fmt(uni["model", "Error SS"]), ges = fmt(tab$ges), pes = fmt(tab$pes),
             lb_epsilon = fmt(1 / (k - 1)))
  if (k > 2) {
    sph <- s$sphericity.tests
    adj <- s$pval.adjustments
    gg <- adj["model", "GG eps"]
    hf <- adj["model", "HF eps"]
    rm <- c(rm, list(mauchly_W = fmt(sph["model", "Test statistic"]),
                     mauchly_p = fmt(sph["model", "p-value"]), gg_epsilon = fmt(gg),
                     hf_epsilon = fmt(hf),
                     gg = obj(df1 = fmt(gg * (k - 1)), df2 = fmt(gg * tab$`den Df`),
                              p = fmt(adj["model", "Pr(>F[GG])"])),
                     hf = obj(df1 = fmt(min(1, hf) * (k - 1)), df2 = fmt(min(1, hf) * tab$`den Df`),
                              p = fmt(adj["model", "Pr(>F[HF])"]))))
  }
  calls <<- c(calls, sprintf(paste0("%s: aov_ez(\"subject\", \"value\", data, within = \"model\", ",
                                    "anova_table = list(correction = \"none\", es = c(\"ges\", ",
                                    "\"pes\"))); summary(fit)"), name))

  wide <- sapply(levels_, function(l) data$value[data$model == l][order(data$subject[data$model == l])])
  fr <- friedman.test(wide)
  kw <- friedman_effsize(data, value ~ model | subject)$effsize
  friedman <- obj(chi2 = fmt(unname(fr$statistic)), df = fmt(unname(fr$parameter)),
                  p = fmt(fr$p.value), kendall_w = fmt(unname(kw)))
  calls <<- c(calls, sprintf(paste0("%s: friedman.test(wide); ",
                                    "rstatix::friedman_effsize(data, value ~ model | subject)"), name))

  pairs <- list()
  for (j in seq_len(k - 1)) for (i in (j + 1):k) pairs[[length(pairs) + 1]] <- c(i, j)
  rows <- lapply(pairs, function(ij) {
    a <- wide[, ij[1]]; b <- wide[, ij[2]]
    tt <- t.test(a, b, paired = TRUE)
    w <- suppressWarnings(wilcox.test(a, b, paired = TRUE))
    d <- a - b
    exact <- length(d) < 50 && !any(d == 0) && !any(duplicated(abs(d[d != 0])))
    list(a = levels_[ij[1]], b = levels_[ij[2]], mean_diff = mean(d), t = unname(tt$statistic),
         df = unname(tt$parameter), p = tt$p.value, d_z = mean(d) / sd(d),
         V = unname(w$statistic), wp = w$p.value, method = if (exact) "exact" else "normal")
  })
  p <- sapply(rows, `[[`, "p")
  wp <- sapply(rows, `[[`, "wp")
  holm <- p.adjust(p, "holm"); bonf <- p.adjust(p, "bonferroni"); wholm <- p.adjust(wp, "holm")
  pair_json <- sapply(seq_along(rows), function(r) {
    x <- rows[[r]]
    obj(a = sprintf('"%s"', x$a), b = sprintf('"%s"', x$b), mean_diff = fmt(x$mean_diff),
        t = fmt(x$t), df = fmt(x$df), p = fmt(x$p), p_holm = fmt(holm[r]),
        p_bonferroni = fmt(bonf[r]), d_z = fmt(x$d_z), wilcoxon_V = fmt(x$V),
        wilcoxon_p = fmt(x$wp), wilcoxon_p_holm = fmt(wholm[r]),
        wilcoxon_method = sprintf('"%s"', x$method))
  })
  calls <<- c(calls, sprintf(paste0("%s: per pair (a later level, b earlier) t.test(a, b, paired = TRUE), ",
                                    "wilcox.test(a, b, paired = TRUE); p.adjust(p, \"holm\" | ",
                                    "\"bonferroni\"); d_z = mean(a - b) / sd(a - b)"), name))
  sw <- shapiro.test(residuals(aov(value ~ model + subject, data)))
  calls <<- c(calls, sprintf("%s: shapiro.test(residuals(aov(value ~ model + subject)))", name))
  writeLines(paste0("{", paste(c(sprintf('"rm_anova": %s', do.call(obj, rm)),
                                 sprintf('"residual_normality": %s',
                                         obj(W = fmt(unname(sw$statistic)), p = fmt(sw$p.value))),
                                 sprintf('"friedman": %s', friedman),
                                 sprintf('"pairwise": [%s]', paste(pair_json, collapse = ",\n  "))),
                               collapse = ",\n "), "}"),
             file.path(out, paste0(name, ".expected.json")))
}

long <- function(subject, model, value) data.frame(subject = subject, model = model, value = value)

# 1. Montgomery's extrusion-pressure RCBD (6 batches x 4 pressures): small n, exact Wilcoxon.
yield <- c(90.3, 89.2, 98.2, 93.9, 87.4, 97.9, 92.5, 89.5, 90.6, 94.7, 87.0, 95.8,
           85.5, 90.8, 89.6, 86.2, 88.0, 93.4, 82.5, 89.5, 85.6, 87.4, 78.9, 90.7)
write_case("montgomery", long(paste0("batch", rep(1:6, times = 4)),
                              paste0("p", rep(c(8500, 8700, 8900, 9100), each = 6)), yield))

# 2. Maxwell & Delaney's reaction times (afex::md_12.1), averaged over noise: 10 subjects x 3
#    angles, integer-valued times with tied and zero differences (Wilcoxon normal approximation).
data(md_12.1)
md <- aggregate(rt ~ id + angle, md_12.1, mean)
write_case("md_12_1_angle", long(paste0("s", md$id), paste0("angle", md$angle), md$rt))

# 3. Student's sleep data (datasets::sleep): 10 patients x 2 drugs: two levels, epsilon 1.
write_case("sleep", long(paste0("patient", sleep$ID), paste0("drug", sleep$group), sleep$extra))

# 4. Indomethacin kinetics (datasets::Indometh): 6 subjects x the first 5 sampling times.
ind <- subset(Indometh, time <= 1)
write_case("indometh", long(paste0("subj", as.character(ind$Subject)), paste0("t", ind$time),
                            ind$conc))

# 5. The paper's shape: 80 subjects x 3 models (the study_80x3 data of make_reference.R): n >= 50,
#    so the Wilcoxon tests use the normal approximation.
study <- read.csv("data/reference/anova/study_80x3.csv", stringsAsFactors = FALSE)
write_case("study_assembly", long(study$subject, study$model, study$assembly_time))
write_case("study_idle", long(study$subject, study$model, study$total_idle))

# 6. CO2 uptake of the 12 plants of datasets::CO2 at 4 of its concentrations: strongly
#    non-spherical (Mauchly p ~ 3e-5, Greenhouse-Geisser epsilon 0.43).
co2 <- subset(CO2, conc %in% c(95, 175, 350, 1000))
write_case("co2_uptake", long(as.character(co2$Plant), paste0("c", co2$conc), co2$uptake))

writeLines(c(
  "# R reference results for within-subject analyses",
  "",
  "Made by `Rscript scripts/make_reference_within.R` (do not edit by hand).",
  paste0("R version: ", R.version.string, "; afex ", packageVersion("afex"), ", car ",
         packageVersion("car"), ", rstatix ", packageVersion("rstatix"), "."),
  "",
  "Each `<name>.csv` is a complete within-subject dataset in tidy long form (`subject`, `model`,",
  "`value`); `<name>.expected.json` holds R's results at 17 significant digits. Pairs are in",
  "TukeyHSD's order (a the later level, b the earlier; differences a - b). `hf.df1/df2` use",
  "min(1, HF epsilon) as car's p-value does; `hf_epsilon` itself is unclipped. `wilcoxon_method`",
  "is the path R's wilcox.test takes: exact for n < 50 with no ties and no zero differences.",
  "",
  "Datasets: Montgomery, Design and Analysis of Experiments, Example 4.1; afex::md_12.1 (Maxwell",
  "& Delaney 2004, Table 12.1) averaged over noise; datasets::sleep; datasets::Indometh (times",
  "0.25 to 1 h); the synthetic 80 x 3 study of scripts/make_reference.R; datasets::CO2 at",
  "concentrations 95, 175, 350 and 1000.",
  "",
  "Calls:",
  paste0("- ", calls)), file.path(out, "README.md"))
