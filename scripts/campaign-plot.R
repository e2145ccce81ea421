# Box plots of a campaign's assessment (scripts/campaign.sh), as the paper's Fig. 4-5 show them:
# per mission, one panel per assessment profile, one box per controller (score per held-out seed).
#   Rscript scripts/campaign-plot.R OUT "name0 name1 ..."
# reads OUT/<mission>-assess-<profile>.csv for every mission found, writes OUT/<mission>.png.
args <- commandArgs(trailingOnly = TRUE)
if (length(args) != 2) stop("usage: campaign-plot.R OUT \"controller names\"")
out <- args[1]
names <- strsplit(args[2], " ")[[1]]
files <- list.files(out, pattern = "-assess-(abstract|physics)\\.csv$")
missions <- unique(sub("-assess-(abstract|physics)\\.csv$", "", files))
summary <- file.path(out, "summary.csv")
sense <- if (file.exists(summary)) read.csv(summary) else NULL
for (m in missions) {
  png(file.path(out, paste0(m, ".png")), width = 900, height = 420, type = "cairo")
  par(mfrow = c(1, 2), mar = c(8.5, 6, 3, 1))
  better <- ""
  if (!is.null(sense) && any(sense$mission == m)) {
    better <- if (sense$sense[sense$mission == m][1] == "minimise") " (lower is better)" else
      " (higher is better)"
  }
  for (p in c("abstract", "physics")) {
    f <- file.path(out, paste0(m, "-assess-", p, ".csv"))
    if (!file.exists(f)) next
    d <- read.csv(f)
    groups <- split(d$score, factor(d$label, levels = names))
    boxplot(groups, las = 2, main = paste(m, "-", p, "profile"), ylab = "",
            col = c(rep("#f4a582", length(names) - 2), "#92c5de", "#d9d9d9"))
    title(ylab = paste0("score", better), line = 4.3)
  }
  dev.off()
}

# Paired two-sided Wilcoxon signed-rank tests (the seeds pair the runs) of each design against
# Random-Walk and against the hand FSM, per mission and profile: OUT/tests.csv.
rows <- list()
for (m in missions) {
  for (p in c("abstract", "physics")) {
    f <- file.path(out, paste0(m, "-assess-", p, ".csv"))
    if (!file.exists(f)) next
    d <- read.csv(f)
    # Rows by evaluate's label column: the controllers file labels each line with its name.
    score <- function(k) d$score[d$label == names[k]][order(d$seed[d$label == names[k]])]
    designs <- seq_len(length(names) - 2)
    for (k in designs) {
      for (other in c(length(names), length(names) - 1)) {
        t <- suppressWarnings(wilcox.test(score(k), score(other), paired = TRUE, exact = FALSE))
        rows[[length(rows) + 1]] <- data.frame(
          mission = m, profile = p, design = names[k], against = names[other],
          median_difference = median(score(k) - score(other)), p_value = signif(t$p.value, 3))
      }
    }
  }
}
if (length(rows) > 0) write.csv(do.call(rbind, rows), file.path(out, "tests.csv"), row.names = FALSE, quote = FALSE)
