# Regenerates data/reference/factorial/: designs with several within and between factors, and two
# independent groups, with what afex, car, emmeans and effectsize say about them at 15
# significant digits: the oracle for stats/factorial_* and stats/two_groups tests.
# Usage (from the repository root): Rscript scripts/make_reference_factorial.R
# Needs the Debian packages r-base-core, r-cran-afex, r-cran-car, r-cran-emmeans,
# r-cran-effectsize, r-cran-jsonlite.
suppressPackageStartupMessages({
  library(afex); library(emmeans); library(effectsize); library(jsonlite)
})
Sys.setlocale("LC_COLLATE", "C") # factor levels in byte order, as hrcsim sorts these names
afex_options(emmeans_model = "multivariate")

out <- "data/reference/factorial"
dir.create(out, showWarnings = FALSE, recursive = TRUE)
calls <- character(0)
num <- function(x) if (is.null(x) || length(x) == 0 || is.na(x)) NA else unname(x)
write_json_file <- function(x, name)
  writeLines(toJSON(x, auto_unbox = TRUE, digits = NA, na = "null", pretty = TRUE),
             file.path(out, paste0(name, ".expected.json")))

# The CSV as hrcsim reads it, read back as R reads it (so both see the same numbers).
write_data <- function(name, data) {
  path <- file.path(out, paste0(name, ".csv"))
  write.csv(data, path, row.names = FALSE, quote = FALSE)
  read.csv(path, stringsAsFactors = TRUE)
}

anova_rows <- function(fit) {
  tab <- fit$anova_table
  s <- suppressWarnings(summary(fit))
  uni <- s$univariate.tests
  rows <- list()
  for (effect in rownames(tab)) {
    r <- list(effect = effect, df1 = tab[effect, "num Df"], df2 = tab[effect, "den Df"],
              F = tab[effect, "F"], p = tab[effect, "Pr(>F)"], ges = tab[effect, "ges"],
              pes = tab[effect, "pes"])
    if (!is.null(uni)) {
      r$ss = uni[effect, "Sum Sq"]
      r$ss_error = uni[effect, "Error SS"]
    } else {
      r$ss = fit$Anova[effect, "Sum Sq"]
      r$ss_error = fit$Anova["Residuals", "Sum Sq"]
    }
    sph <- s$sphericity.tests
    if (!is.null(sph) && effect %in% rownames(sph)) {
      adj <- s$pval.adjustments
      gg <- adj[effect, "GG eps"]; hf <- adj[effect, "HF eps"]
      r$mauchly_W <- sph[effect, "Test statistic"]
      r$mauchly_p <- sph[effect, "p-value"]
      r$gg_epsilon <- gg
      r$hf_epsilon <- hf
      r$gg <- list(df1 = gg * r$df1, df2 = gg * r$df2, p = adj[effect, "Pr(>F[GG])"])
      r$hf <- list(df1 = min(1, hf) * r$df1, df2 = min(1, hf) * r$df2,
                   p = adj[effect, "Pr(>F[HF])"])
    }
    rows[[length(rows) + 1]] <- r
  }
  rows
}

# afex renames numeric within levels by make.names (hour 1 becomes X1); hrcsim keeps the level's
# text, so the reference takes the X off again.
unx <- function(rows) lapply(rows, function(r) {
  for (k in c("levels", "contrast", "level"))
    if (!is.null(r[[k]])) r[[k]] <- gsub("(^|[ ])X([0-9])", "\\1\\2", r[[k]])
  r
})

# Marginal means and Holm-adjusted pairs of every effect, joint tests by each factor of every
# interaction: computed for all effects, so the tests check the machinery whether or not an
# effect is significant.
follow_ups <- function(fit, name) {
  effects <- rownames(fit$anova_table)
  means <- list(); pairs_ <- list(); simple <- list()
  for (effect in effects) {
    factors <- strsplit(effect, ":")[[1]]
    em <- emmeans(fit, as.formula(paste("~", paste(factors, collapse = "*"))))
    es <- as.data.frame(summary(em))
    rows <- list()
    for (i in seq_len(nrow(es)))
      rows[[i]] <- list(levels = as.character(unlist(es[i, factors])), emmean = es$emmean[i],
                        se = es$SE[i], df = es$df[i], lower = es$lower.CL[i], upper = es$upper.CL[i])
    means[[effect]] <- unx(rows)
    pr <- as.data.frame(summary(pairs(em, adjust = "holm")))
    ci <- as.data.frame(confint(pairs(em), adjust = "none"))
    prr <- list()
    for (i in seq_len(nrow(pr)))
      prr[[i]] <- list(contrast = as.character(pr$contrast[i]), estimate = pr$estimate[i],
                       se = pr$SE[i], df = pr$df[i], t = pr$t.ratio[i], p_holm = pr$p.value[i],
                       lower = ci$lower.CL[i], upper = ci$upper.CL[i])
    pairs_[[effect]] <- unx(prr)
    if (length(factors) > 1)
      for (by in factors) {
        jt <- as.data.frame(joint_tests(fit, by = by))
        jr <- list()
        for (i in seq_len(nrow(jt)))
          jr[[i]] <- list(term = trimws(as.character(jt[i, "model term"])),
                          level = as.character(jt[i, by]), df1 = jt$df1[i], df2 = jt$df2[i],
                          F = jt$F.ratio[i], p = jt$p.value[i])
        simple[[paste0(effect, "|", by)]] <- unx(jr)
      }
  }
  calls <<- c(calls, sprintf(paste0("%s: for each effect E (factors A*B...): emmeans(fit, ~ A*B); ",
                                    "pairs(em, adjust = \"holm\"); confint(pairs(em), adjust = \"none\"); for each factor F of an ",
                                    "interaction: joint_tests(fit, by = F) (multivariate model)"), name))
  list(emmeans = means, pairwise = pairs_, simple_effects = simple)
}

write_case <- function(name, data, subject, measure, within = NULL, between = NULL,
                       aggregate = NULL, source) {
  data <- write_data(name, data)
  fit <- suppressMessages(suppressWarnings(
    aov_ez(subject, measure, data, within = within, between = between,
           fun_aggregate = if (is.null(aggregate)) NULL else get(aggregate),
           anova_table = list(correction = "none", es = c("ges", "pes")))))
  calls <<- c(calls, sprintf(paste0("%s (%s): aov_ez(\"%s\", \"%s\", data, within = %s, between = %s",
                                    "%s, anova_table = list(correction = \"none\", es = c(\"ges\", ",
                                    "\"pes\"))); summary(fit) for Mauchly and the GG/HF corrections"),
                             name, source, subject, measure, deparse(within), deparse(between),
                             if (is.null(aggregate)) "" else paste0(", fun_aggregate = ", aggregate)))
  x <- list(design = list(subject = subject, measure = measure, within = as.list(within),
                          between = as.list(between),
                          aggregate = if (is.null(aggregate)) "none" else aggregate),
            rows = nrow(data), anova = anova_rows(fit))
  x <- c(x, follow_ups(fit, name))
  write_json_file(x, name)
}

data(obk.long, package = "afex")
obk <- obk.long[, c("id", "treatment", "gender", "phase", "hour", "value")]
write_case("obk_within2", obk[, c("id", "phase", "hour", "value")], "id", "value",
           within = c("phase", "hour"), source = "afex::obk.long, the between factors ignored")
write_case("obk_mixed", obk[, c("id", "treatment", "phase", "hour", "value")], "id", "value",
           within = "phase", between = "treatment", aggregate = "mean",
           source = "afex::obk.long, hour averaged")
write_case("obk_between2", obk, "id", "value", within = "phase",
           between = c("treatment", "gender"), aggregate = "mean",
           source = "afex::obk.long, hour averaged; unequal group sizes")
data(sk2011.1, package = "afex")
write_case("sk2011", sk2011.1[, c("id", "instruction", "plausibility", "inference", "response")],
           "id", "response", within = c("inference", "plausibility"), between = "instruction",
           aggregate = "mean", source = "afex::sk2011.1; plausibility has 2 levels")
data(fhch2010, package = "afex")
fh <- fhch2010[fhch2010$correct, c("id", "task", "stimulus", "frequency", "rt")]
write_case("fhch2010", fh, "id", "rt", within = c("stimulus", "frequency"), between = "task",
           aggregate = "mean", source = "afex::fhch2010, correct trials: 12960 rows")

# Two independent groups.
two_groups <- function(name, data, source) {
  data <- write_data(name, data)
  data <- data[!is.na(data$value) & !is.na(data$group), ]
  data$group <- factor(data$group)
  g <- levels(data$group)
  x <- data$value[data$group == g[1]]; y <- data$value[data$group == g[2]]
  st <- t.test(x, y, var.equal = TRUE); we <- t.test(x, y)
  mw <- suppressWarnings(wilcox.test(x, y))
  exact <- length(x) < 50 && length(y) < 50 && !any(duplicated(c(x, y)))
  d <- cohens_d(x, y); gg <- hedges_g(x, y)
  # effectsize finds the noncentral-t limits with optim (abstol 1e-9 on probabilities: about
  # 1e-7 relative in d); the same limits solved to 1e-14 with uniroot are the exact reference.
  scale <- sqrt(1 / length(x) + 1 / length(y))
  tobs <- d$Cohens_d / scale
  limit <- function(target) uniroot(function(ncp) pt(tobs, st$parameter, ncp) - target,
                                    c(tobs - 30, tobs + 30), tol = 1e-14)$root
  d_exact <- c(limit(0.975), limit(0.025)) * scale
  calls <<- c(calls, sprintf(paste0("%s (%s): x, y = value of the first and second level; ",
                                    "t.test(x, y, var.equal = TRUE); t.test(x, y); wilcox.test(x, y); ",
                                    "effectsize::cohens_d(x, y); effectsize::hedges_g(x, y); the d interval also by ",
                                    "uniroot(pt(t, df, ncp) - 0.975 | 0.025, tol = 1e-14) x sqrt(1/n1 + 1/n2)"), name, source))
  write_json_file(list(levels = g, n = c(length(x), length(y)),
                       student = list(t = num(st$statistic), df = num(st$parameter), p = st$p.value,
                                      ci_low = st$conf.int[1], ci_high = st$conf.int[2]),
                       welch = list(t = num(we$statistic), df = num(we$parameter), p = we$p.value,
                                    ci_low = we$conf.int[1], ci_high = we$conf.int[2]),
                       mann_whitney = list(W = num(mw$statistic), p = mw$p.value,
                                           method = if (exact) "exact" else "normal"),
                       cohens_d = list(d = d$Cohens_d, ci_low = d$CI_low, ci_high = d$CI_high,
                                       ci_low_exact = d_exact[1], ci_high_exact = d_exact[2]),
                       hedges_g = list(g = gg$Hedges_g, ci_low = gg$CI_low, ci_high = gg$CI_high)),
                  name)
}
two_groups("mtcars_am", data.frame(group = mtcars$am, value = mtcars$mpg),
           "datasets::mtcars, mpg by am (0/1): ties, the normal path")
ua <- USArrests[1:20, ]
two_groups("usarrests_urban", data.frame(group = ifelse(ua$UrbanPop >= 66, "urban", "rural"),
                                         value = ua$Rape),
           "datasets::USArrests, first 20 states, Rape by UrbanPop >= 66: no ties, the exact path")
aq <- airquality[airquality$Month %in% c(5, 8), ]
two_groups("airquality_ozone", data.frame(group = aq$Month, value = aq$Ozone),
           "datasets::airquality, Ozone in May vs August: NA values dropped")

writeLines(c("# R reference results for factorial designs and two groups", "",
             "Made by `Rscript scripts/make_reference_factorial.R` (do not edit by hand).",
             paste0("R version: ", R.version.string, "; afex ", packageVersion("afex"), ", car ",
                    packageVersion("car"), ", emmeans ", packageVersion("emmeans"), ", effectsize ",
                    packageVersion("effectsize"), "."), "",
             paste0("Each `<name>.csv` is the data as written for hrcsim and read back by R; ",
                    "`<name>.expected.json` holds R's results at 15 significant digits (jsonlite's most). Levels ",
                    "sort in byte order (LC_COLLATE=C), which equals hrcsim's default order ",
                    "for these names. emmeans uses afex's multivariate model."), "",
             "Calls:", paste0("- ", calls)),
           file.path(out, "README.md"))
