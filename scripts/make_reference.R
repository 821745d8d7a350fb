# Regenerates data/reference/anova/: small datasets (tidy long CSV) and what R's aov() and
# TukeyHSD() say about them, at 17 significant digits, as the oracle for stats/ tests.
# Usage (from the repository root): Rscript scripts/make_reference.R
# Needs only base R (Debian: r-base-core). The R version used is written into README.md.

out <- "data/reference/anova"
dir.create(out, showWarnings = FALSE, recursive = TRUE)
fmt <- function(x) ifelse(is.na(x), "null", sprintf("%.17g", x))
calls <- character(0)

anova_json <- function(fit, terms) {
  s <- summary(fit)[[1]]
  rn <- trimws(rownames(s))
  rows <- sapply(terms, function(t) {
    i <- which(rn == t)
    sprintf('"%s": {"df": %s, "ss": %s, "ms": %s, "F": %s, "p": %s}', t, fmt(s$Df[i]),
            fmt(s$`Sum Sq`[i]), fmt(s$`Mean Sq`[i]), fmt(s$`F value`[i]), fmt(s$`Pr(>F)`[i]))
  })
  i <- which(rn == "Residuals")
  res <- sprintf('"residual": {"df": %s, "ss": %s, "ms": %s}', fmt(s$Df[i]), fmt(s$`Sum Sq`[i]),
                 fmt(s$`Mean Sq`[i]))
  paste0("{", paste(c(rows, res), collapse = ", "), "}")
}

tukey_json <- function(fit, data, term = "model") {
  tk <- TukeyHSD(fit, term, conf.level = 0.95)[[term]]
  mse <- deviance(fit) / df.residual(fit)
  n <- table(data[[term]])
  pairs <- sapply(seq_len(nrow(tk)), function(r) {
    lv <- strsplit(rownames(tk)[r], "-", fixed = TRUE)[[1]]
    se <- sqrt(mse / 2 * (1 / n[[lv[1]]] + 1 / n[[lv[2]]]))
    sprintf('{"a": "%s", "b": "%s", "diff": %s, "lwr": %s, "upr": %s, "q": %s, "p_adj": %s}',
            lv[1], lv[2], fmt(tk[r, "diff"]), fmt(tk[r, "lwr"]), fmt(tk[r, "upr"]),
            fmt(abs(tk[r, "diff"]) / se), fmt(tk[r, "p adj"]))
  })
  sprintf('{"df": %s, "mse": %s, "pairs": [%s]}', fmt(df.residual(fit)), fmt(mse),
          paste(pairs, collapse = ", "))
}

# Writes `data` as <name>.csv and reads it back, so the results below are of exactly the
# numbers in the file (write.csv keeps 15 significant digits).
write_data <- function(name, data) {
  path <- file.path(out, paste0(name, ".csv"))
  write.csv(data, path, row.names = FALSE, quote = FALSE)
  read.csv(path, stringsAsFactors = FALSE)
}

write_case <- function(name, data, measure, block) {
  data$model <- factor(data$model, levels = unique(data$model))
  data$subject <- factor(data$subject, levels = unique(data$subject))
  f1 <- as.formula(paste(measure, "~ model"))
  one <- aov(f1, data = data)
  calls <<- c(calls, sprintf("%s: aov(%s ~ model); TukeyHSD(fit, \"model\")", name, measure))
  parts <- c(sprintf('"oneway_anova": %s', anova_json(one, "model")),
             sprintf('"oneway_tukey": %s', tukey_json(one, data)))
  if (block) {
    f2 <- as.formula(paste(measure, "~ model + subject"))
    two <- aov(f2, data = data)
    calls <<- c(calls, sprintf("%s: aov(%s ~ model + subject); TukeyHSD(fit, \"model\")", name,
                               measure))
    parts <- c(parts, sprintf('"block_anova": %s', anova_json(two, c("model", "subject"))),
               sprintf('"block_tukey": %s', tukey_json(two, data)))
  }
  means <- tapply(data[[measure]], data$model, mean)
  sds <- tapply(data[[measure]], data$model, sd)
  groups <- sprintf('{"level": "%s", "n": %d, "mean": %s, "sd": %s}', names(means),
                    as.integer(table(data$model)), fmt(means), fmt(sds))
  parts <- c(sprintf('"measure": "%s"', measure),
             sprintf('"groups": [%s]', paste(groups, collapse = ", ")), parts)
  writeLines(paste0("{", paste(parts, collapse = ",\n "), "}"),
             file.path(out, paste0(name, "_", measure, ".expected.json")))
}

# 1. A textbook randomized complete block design: 4 treatments (extrusion pressures) x 6 blocks
#    (batches of resin), as in Montgomery, Design and Analysis of Experiments, Example 4.1.
pressure <- c(8500, 8700, 8900, 9100)
yield <- c(90.3, 89.2, 98.2, 93.9, 87.4, 97.9,
           92.5, 89.5, 90.6, 94.7, 87.0, 95.8,
           85.5, 90.8, 89.6, 86.2, 88.0, 93.4,
           82.5, 89.5, 85.6, 87.4, 78.9, 90.7)
textbook <- data.frame(subject = paste0("batch", rep(1:6, times = 4)),
                       model = paste0("p", rep(pressure, each = 6)), value = yield)
write_case("textbook_block", write_data("textbook_block", textbook), "value", TRUE)

# 2. The paper's shape: 80 subjects x 3 models, a strong subject effect on assembly time and
#    none on idle time (so the paper's procedure keeps the block for one and drops it for the
#    other).
set.seed(20161)
subjects <- 80
subject_effect <- rnorm(subjects, 0, 25)
study <- do.call(rbind, lapply(seq_len(subjects), function(i) {
  data.frame(subject = paste0("s", i), model = c("timing", "sensor", "adaptive"),
             assembly_time = 300 + subject_effect[i] + c(40, 20, 0) + rnorm(3, 0, 15),
             total_idle = c(60, 90, 35) + rnorm(3, 0, 20))
}))
study <- write_data("study_80x3", study)
write_case("study_80x3", study, "assembly_time", TRUE)
write_case("study_80x3", study, "total_idle", TRUE)

# 3. Unbalanced one-way: R's built-in chickwts (6 feeds, 10 to 14 chicks each).
chicks <- data.frame(subject = paste0("c", seq_len(nrow(chickwts))),
                     model = as.character(chickwts$feed), value = chickwts$weight)
write_case("chickwts_oneway", write_data("chickwts_oneway", chicks), "value", FALSE)

# 4. Two groups only: R's PlantGrowth, control vs treatment 1.
plants <- subset(PlantGrowth, group %in% c("ctrl", "trt1"))
two <- data.frame(subject = paste0("p", seq_len(nrow(plants))),
                  model = as.character(plants$group), value = plants$weight)
write_case("two_groups", write_data("two_groups", two), "value", FALSE)

# 5. A treatment with zero within-group variance (group "c" is constant).
zero <- data.frame(subject = paste0("z", 1:12), model = rep(c("a", "b", "c"), each = 4),
                   value = c(4.1, 5.3, 3.8, 4.9, 6.2, 7.1, 5.8, 6.6, 5, 5, 5, 5))
write_case("zero_variance", write_data("zero_variance", zero), "value", FALSE)

writeLines(c(
  "# R reference results for ANOVA and Tukey HSD",
  "",
  "Made by `Rscript scripts/make_reference.R` (do not edit by hand).",
  paste0("R version: ", R.version.string, " (", R.version$platform, ")."),
  "",
  "Each `<name>.csv` is a dataset in tidy long form (`subject`, `model`, measure);",
  "each `<name>_<measure>.expected.json` holds R's results at 17 significant digits:",
  "`groups` (n, mean, sd), `oneway_anova` and `oneway_tukey`, and for complete block designs",
  "`block_anova` and `block_tukey`. In the Tukey rows `q` = |diff| / sqrt(MSE/2 (1/n_a + 1/n_b))",
  "and `p_adj` = ptukey(q, k, df, lower.tail = FALSE) as TukeyHSD computes it; `lwr`/`upr`",
  "use R's qtukey, which is accurate to about 1e-4 only (its documented eps), so the tests hold",
  "the intervals to that and everything else to 1e-9.",
  "",
  "Calls:",
  paste0("- ", calls)), file.path(out, "README.md"))
