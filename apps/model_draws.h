#pragma once
// Domain randomisation (docs/perturbations.md, "Design with noise injection"): the model of
// every simulation drawn from a perturbation file, keyed by (perturbation seed, instance seed)
// so that in a race every candidate run on one instance sees the same model. Without a file,
// every instance runs the base model (bit for bit the unperturbed design).
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sim/model_set.h"
#include "study/perturbation.h"

namespace habanero::app {

/// One drawn value: which parameter, which robot (-1: the run's), the text written.
struct DrawnValue {
  std::string path;
  int robot = -1;
  std::string value;
};

class ModelDraws {
 public:
  /// `perturb` empty: no randomisation. `robots`: the runs' robot count (robot-scope entries
  /// draw one model per robot), default the mission's.
  ModelDraws(const ModelSources& sources, const std::filesystem::path& perturb,
             std::uint64_t perturb_seed, std::optional<int> robots);
  ModelDraws(const ModelDraws&) = delete;
  ModelDraws& operator=(const ModelDraws&) = delete;

  const ModelSet& base() const { return *base_; }
  bool perturbed() const { return file_ != nullptr; }
  const std::string& perturbation_hash() const { return hash_; }
  /// The model instance `instance` runs in (thread-safe; the last 64 are kept).
  std::shared_ptr<const ModelSet> for_instance(std::uint64_t instance);
  /// What instance `instance` draws (in the file's entry order, robots in order).
  std::vector<DrawnValue> draws(std::uint64_t instance) const;

 private:
  ModelSources sources_;
  std::shared_ptr<const study::PerturbationFile> file_;
  std::string hash_;
  std::uint64_t seed_ = 1;
  int robots_ = 1;
  std::shared_ptr<const ModelSet> base_;
  std::mutex mutex_;
  std::map<std::uint64_t, std::shared_ptr<const ModelSet>> cache_;
  std::deque<std::uint64_t> order_;
};

}  // namespace habanero::app
