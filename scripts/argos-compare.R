# Statistics of scripts/argos-compare.sh: Rscript argos-compare.R DATA OUT PROFILE "MISSIONS".
args <- commandArgs(trailingOnly = TRUE)
data <- args[1]; out <- args[2]; profile <- args[3]
missions <- strsplit(trimws(args[4]), "[[:space:]]+")[[1]]
check <- length(args) >= 5 && args[5] == "1"
labels <- readLines(file.path(out, "labels.txt"))
rows <- list()
for (m in missions) {
  ref <- read.csv(file.path(data, paste0(m, ".csv")), comment.char = "#")
  ref$score <- suppressWarnings(as.numeric(ref$score))
  ours <- read.csv(file.path(out, paste0(profile, "-", m, ".csv")))
  for (l in labels) {
    a <- ref$score[ref$label == l & !is.na(ref$score)]
    b <- ours$score[ours$label == l]
    if (length(a) == 0 || length(b) == 0) next
    p <- suppressWarnings(wilcox.test(a, b, exact = FALSE)$p.value)
    ma <- median(a); mb <- median(b)
    rows[[length(rows) + 1]] <- data.frame(
      controller = l, mission = m, n_argos = length(a), n_ours = length(b),
      argos_median = ma, ours_median = mb,
      ratio = ifelse(ma == 0, NA, mb / ma), difference = mb - ma,
      p_value = ifelse(is.na(p), 1, p))
  }
}
t <- do.call(rbind, rows)
# Acceptance of the abstract profile (scripts/argos-criteria.R), 20 vs 20 seeds.
source("scripts/argos-criteria.R")
t$median_ok <- argos_median_ok(t$mission, t$ratio, t$difference)
t$test_ok <- argos_test_ok(t$p_value)
write.csv(t, file.path(out, paste0(profile, ".csv")), row.names = FALSE)
options(width = 200)
cat(sprintf("== profile %s: %d controller-mission pairs\n", profile, nrow(t)))
print(format(t, digits = 4), row.names = FALSE)
cat(sprintf("medians within tolerance: %d of %d (%.0f %%); Mann-Whitney not rejected at 1 %%: %d of %d (%.0f %%)\n",
            sum(t$median_ok), nrow(t), 100 * mean(t$median_ok),
            sum(t$test_ok), nrow(t), 100 * mean(t$test_ok)))
if (check && !(all(t$median_ok) && all(t$test_ok))) {
  cat("argos-compare: pairs outside the tolerances:\n")
  print(format(t[!(t$median_ok & t$test_ok), ], digits = 4), row.names = FALSE)
  quit(status = 1)
}
