#include "apps/model_draws.h"

#include "core/error.h"

namespace habanero::app {

ModelDraws::ModelDraws(const ModelSources& sources, const std::filesystem::path& perturb,
                       std::uint64_t perturb_seed, std::optional<int> robots)
    : sources_(sources), seed_(perturb_seed) {
  base_ = std::shared_ptr<const ModelSet>(new ModelSet(load_model_set(sources_)));
  robots_ = robots.value_or(base_->scenario.robots);
  if (perturb.empty()) return;
  file_ = std::make_shared<const study::PerturbationFile>(study::load_perturbations(perturb));
  hash_ = file_->hash;
  // Every entry must name a parameter of these models (as `validate` checks against the
  // shipped ones), except the ones this profile does not read, which are skipped: refused
  // only if no document of the run has them.
  std::string missing;
  for (std::size_t e = 0; e < file_->entries.size(); ++e) {
    bool found = false;
    for (const auto& d : base_->documents) {
      try {
        if (d.value_at(file_->entries[e].path, "path")) found = true;
      } catch (const core::UsageError&) {
      }
    }
    if (!found) {
      missing += "\n  " + file_->file + ":" + std::to_string(file_->entries[e].line) +
                 ": <perturb path=\"" + file_->entries[e].path +
                 "\">: no model file of this run has this parameter";
    }
  }
  if (!missing.empty()) throw core::UsageError("--perturb: the file does not fit the models:" + missing);
  // Drawn once up front: an invalid draw is refused before any run.
  for_instance(0);
}

std::vector<DrawnValue> ModelDraws::draws(std::uint64_t instance) const {
  std::vector<DrawnValue> out;
  if (!file_) return out;
  for (std::size_t e = 0; e < file_->entries.size(); ++e) {
    const auto& entry = file_->entries[e];
    std::optional<std::string> nominal;
    for (const auto& d : base_->documents) {
      try {
        if (!nominal) nominal = d.value_at(entry.path, "path");
      } catch (const core::UsageError&) {
      }
    }
    if (!nominal) continue;  // not in this run's models (e.g. the other profile's)
    if (entry.scope == study::Scope::run) {
      const double d = study::draw(*file_, e, seed_, instance, -1);
      out.push_back({entry.path, -1, study::applied_value(*file_, e, d, *nominal)});
    } else {
      for (int k = 0; k < robots_; ++k) {
        const double d = study::draw(*file_, e, seed_, instance, k);
        out.push_back({entry.path, k, study::applied_value(*file_, e, d, *nominal)});
      }
    }
  }
  return out;
}

std::shared_ptr<const ModelSet> ModelDraws::for_instance(std::uint64_t instance) {
  if (!file_) return base_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = cache_.find(instance); it != cache_.end()) return it->second;
  }
  ModelSources s = sources_;
  bool per_robot = false;
  std::vector<std::vector<std::string>> robot_overrides(static_cast<std::size_t>(robots_));
  for (const auto& v : draws(instance)) {
    if (v.robot < 0) {
      s.overrides.push_back(v.path + "=" + v.value);
    } else {
      per_robot = true;
      robot_overrides[static_cast<std::size_t>(v.robot)].push_back(v.path + "=" + v.value);
    }
  }
  if (per_robot) s.robot_overrides = std::move(robot_overrides);
  std::shared_ptr<const ModelSet> set;
  try {
    set = std::shared_ptr<const ModelSet>(new ModelSet(load_model_set(s)));
  } catch (const std::exception& e) {
    throw core::UsageError("--perturb " + file_->file + ": instance " + std::to_string(instance) +
                           " draws an invalid model: " + e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const auto [it, fresh] = cache_.emplace(instance, set);
  if (fresh) {
    order_.push_back(instance);
    if (order_.size() > 64) {
      cache_.erase(order_.front());
      order_.pop_front();
    }
  }
  return it->second;
}

}  // namespace habanero::app
