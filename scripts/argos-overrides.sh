# shellcheck shell=bash
# Sourced by scripts/argos-compare.sh and scripts/argos-seeds-check.sh: the original loop
# functions' mission code, where it differs from the paper's missions (docs/argos.md), as the
# options of a run of this project. AGGREGATION: pair distances summed and divided by N;
# DECISION MAKING: lights off at U[85, 90] s.
#   argos_overrides MISSION   prints the options (none for the other missions)
argos_overrides() {
  case "$1" in
    aggregation) echo "--set mission.objective.normalisation=robots" ;;
    decision-making) echo "--set mission.lights.group[0].off_min=85 --set mission.lights.group[1].off_min=85" ;;
    *) echo "" ;;
  esac
}
