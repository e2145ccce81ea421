#pragma once
// The half of resume-by-replay that both design methods share: the evaluations a log did not
// hold go to the live evaluator in one batch, in their order, and their costs are put back where
// they came from (design/iterated_race.h ReplayEvaluator, design/evostick.h
// NetworkReplayEvaluator).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"

namespace habanero::automode {

template <typename Item, typename Live>
void evaluate_missing(const std::vector<Item>& missing, const std::vector<std::size_t>& where,
                      const Live& live, std::vector<double>& costs, std::int64_t& live_count) {
  if (missing.empty()) return;
  if (!live) {
    throw core::UsageError("evaluation log: evaluation not in the log and no live evaluator");
  }
  const std::vector<double> fresh = live(missing);
  if (fresh.size() != missing.size()) {
    throw core::UsageError("evaluation log: the live evaluator returned " +
                           std::to_string(fresh.size()) + " costs for " +
                           std::to_string(missing.size()) + " evaluations");
  }
  for (std::size_t m = 0; m < missing.size(); ++m) costs[where[m]] = fresh[m];
  live_count += static_cast<std::int64_t>(missing.size());
}

}  // namespace habanero::automode
