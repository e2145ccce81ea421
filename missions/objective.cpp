#include "missions/objective.h"

#include <map>
#include <mutex>

#include "core/error.h"

namespace habanero::automode {

namespace {

// AGGREGATION: the mean pairwise distance (or the original's sum over N) summed over steps.
class Aggregation : public ObjectiveFunction {
 public:
  explicit Aggregation(bool legacy) : legacy_(legacy) {}
  void observe(double, const std::vector<Eigen::Vector2d>& p) override {
    const int n = static_cast<int>(p.size());
    double total = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) total += (p[i] - p[j]).norm();
    }
    const double pairs = n * (n - 1) / 2.0;
    sum_ += legacy_ ? total / n : (pairs > 0 ? total / pairs : 0.0);
  }
  double score() const override { return sum_; }

 private:
  bool legacy_;
  double sum_ = 0.0;
};

// DECISION MAKING: every step, each robot adds the weight of the first region it is in.
class DecisionMaking : public ObjectiveFunction {
 public:
  explicit DecisionMaking(std::vector<Region> regions) : regions_(std::move(regions)) {}
  void observe(double, const std::vector<Eigen::Vector2d>& p) override {
    for (const auto& q : p) {
      for (const auto& r : regions_) {
        if (r.contains(q)) {
          sum_ += r.weight;
          break;
        }
      }
    }
  }
  double score() const override { return sum_; }

 private:
  std::vector<Region> regions_;
  double sum_ = 0.0;
};

// RENDEZVOUS POINT: robots in the region minus robots out of it, at the end.
class Rendezvous : public ObjectiveFunction {
 public:
  explicit Rendezvous(Region region) : region_(region) {}
  void start(const std::vector<Eigen::Vector2d>& p) override { last_ = p; }
  void observe(double, const std::vector<Eigen::Vector2d>& p) override { last_ = p; }
  double score() const override {
    int in = 0;
    for (const auto& q : last_) in += region_.contains(q) ? 1 : 0;
    return in - (static_cast<int>(last_.size()) - in);
  }

 private:
  Region region_;
  std::vector<Eigen::Vector2d> last_;
};

// STOP: before the signal every stopped robot counts, after it every moving one.
class Stop : public ObjectiveFunction {
 public:
  Stop(double threshold, double event_time) : threshold_(threshold), event_time_(event_time) {}
  void start(const std::vector<Eigen::Vector2d>& p) override { previous_ = p; }
  void observe(double t, const std::vector<Eigen::Vector2d>& p) override {
    const int n = static_cast<int>(p.size());
    for (int i = 0; i < n && i < static_cast<int>(previous_.size()); ++i) {
      const bool moving = (p[i] - previous_[i]).norm() > threshold_;
      sum_ += t <= event_time_ ? (moving ? 0 : 1) : (moving ? 1 : 0);
    }
    previous_ = p;
  }
  double score() const override { return sum_; }

 private:
  double threshold_, event_time_;
  double sum_ = 0.0;
  std::vector<Eigen::Vector2d> previous_;
};

class None : public ObjectiveFunction {
 public:
  void observe(double, const std::vector<Eigen::Vector2d>&) override {}
  double score() const override { return 0.0; }
};

void need_regions(const core::ModelNode& node, const ObjectiveModel& m, const char* kind,
                  bool exactly_one) {
  if (exactly_one ? m.regions.size() != 1 : m.regions.empty()) {
    node.error(std::string("<objective kind=\"") + kind + "\"> needs " +
               (exactly_one ? "exactly one" : "at least one") + " <region>");
  }
}

struct Registry {
  std::mutex mutex;
  std::map<std::string, ObjectiveType> types;
  Registry() {
    types["none"] = {Sense::kMinimise, {},
                     [](const ObjectiveModel&, const MissionEvents&) {
                       return std::make_unique<None>();
                     }};
    types["aggregation"] = {
        Sense::kMinimise,
        [](const core::ModelNode& node, const MissionModel&, ObjectiveModel& m) {
          m.legacy_normalisation =
              node.choice("normalisation", {"pairs", "robots"}, "pairs") == "robots";
        },
        [](const ObjectiveModel& m, const MissionEvents&) {
          return std::make_unique<Aggregation>(m.legacy_normalisation);
        }};
    types["decision-making"] = {
        Sense::kMaximise,
        [](const core::ModelNode& node, const MissionModel&, ObjectiveModel& m) {
          need_regions(node, m, "decision-making", false);
        },
        [](const ObjectiveModel& m, const MissionEvents&) {
          return std::make_unique<DecisionMaking>(m.regions);
        }};
    types["rendezvous-point"] = {
        Sense::kMaximise,
        [](const core::ModelNode& node, const MissionModel&, ObjectiveModel& m) {
          need_regions(node, m, "rendezvous-point", true);
        },
        [](const ObjectiveModel& m, const MissionEvents&) {
          return std::make_unique<Rendezvous>(m.regions.front());
        }};
    types["stop"] = {
        Sense::kMinimise,
        [](const core::ModelNode& node, const MissionModel& mission, ObjectiveModel& m) {
          m.moving_threshold = node.number("moving_threshold", 0.0005, core::Range::positive());
          if (!mission.random_light) node.error("<objective kind=\"stop\"> needs <lights><random .../>");
        },
        [](const ObjectiveModel& m, const MissionEvents& e) {
          return std::make_unique<Stop>(m.moving_threshold, e.event_time);
        }};
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_objective(const std::string& kind, ObjectiveType type) {
  if (!type.make) throw core::UsageError("register_objective('" + kind + "'): no function");
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.types.emplace(kind, std::move(type)).second) {
    throw core::UsageError("register_objective: kind '" + kind + "' is registered already");
  }
}

const ObjectiveType* find_objective(const std::string& kind) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.types.find(kind);
  return it == r.types.end() ? nullptr : &it->second;
}

std::vector<std::string> objective_kinds() {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> out;
  for (const auto& [k, _] : r.types) {
    if (k != "none") out.push_back(k);
  }
  return out;
}

Objective::Objective(const ObjectiveModel& model, const MissionEvents& events) : model_(model) {
  const ObjectiveType* type = find_objective(model.kind);
  if (type == nullptr) throw core::ModelError("no objective of kind '" + model.kind + "'");
  function_ = type->make(model, events);
}

}  // namespace habanero::automode
