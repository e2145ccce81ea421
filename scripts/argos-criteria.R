# Sourced by scripts/argos-compare.R and scripts/argos-seeds-check.sh: the abstract profile's
# two acceptance criteria against ARGoS3 (docs/argos.md). Medians within 10 % (RENDEZVOUS POINT,
# whose score is a small integer: within 1 point), and a two-sided Mann-Whitney test that does
# not reject at 1 %. Vectorised over pairs.
argos_median_ok <- function(mission, ratio, difference) {
  ifelse(mission == "rendezvous-point", abs(difference) <= 1, !is.na(ratio) & abs(ratio - 1) <= 0.10)
}
argos_test_ok <- function(p_value) p_value >= 0.01
