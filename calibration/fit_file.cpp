#include "calibration/fit_file.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace habanero::calibration {

namespace {
const char* transform_name(Transform t) {
  switch (t) {
    case Transform::kLog: return "log";
    case Transform::kLogit: return "logit";
    case Transform::kIdentity: return "identity";
  }
  return "identity";
}
}  // namespace

std::filesystem::path fit_file_of(const std::filesystem::path& model_file) {
  return model_file.string() + ".fit.json";
}

void write_fit_file(const std::filesystem::path& path, const FitSummary& s,
                    const std::string& kind, const std::string& root,
                    const std::filesystem::path& model_file,
                    const std::vector<FitMember>& members) {
  nlohmann::json j = {{"format", "habanero-fit-1"},
                      {"kind", kind},
                      {"model", root},
                      {"model_file", std::filesystem::absolute(model_file).lexically_normal().string()},
                      {"confidence", s.confidence},
                      {"covariance_available", s.covariance_available},
                      {"parameters", nlohmann::json::array()},
                      {"covariance", nlohmann::json::array()}};
  for (std::size_t a = 0; a < s.correlated.size(); ++a) {
    const ParameterEstimate& p = s.parameters[static_cast<std::size_t>(s.correlated[a])];
    nlohmann::json e = {{"name", p.name},
                        {"path", root + "." + p.name},
                        {"transform", transform_name(p.transform)},
                        {"value", p.value},
                        {"unit", p.unit}};
    if (s.covariance_available) {
      e["internal"] = s.internal_estimate.at(a);
      e["standard_error"] = p.standard_error;
    }
    j["parameters"].push_back(e);
  }
  if (s.covariance_available) {
    for (Eigen::Index a = 0; a < s.internal_covariance.rows(); ++a) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index b = 0; b < s.internal_covariance.cols(); ++b) {
        row.push_back(s.internal_covariance(a, b));
      }
      j["covariance"].push_back(row);
    }
  }
  if (!members.empty()) {
    nlohmann::json list = nlohmann::json::array();
    std::vector<const FitMember*> used;
    for (const auto& m : members) {
      list.push_back({{"name", m.name}, {"used", m.used}, {"reason", m.reason},
                      {"internal", m.internal}});
      if (m.used && m.internal.size() == s.correlated.size()) used.push_back(&m);
    }
    nlohmann::json robots = {{"members", list},
                             {"count", used.size()},
                             {"spread_available", used.size() >= 2}};
    if (used.size() >= 2) {
      const std::size_t k = s.correlated.size();
      const double n = static_cast<double>(used.size());
      std::vector<double> mean(k, 0.0);
      for (const auto* m : used) {
        for (std::size_t a = 0; a < k; ++a) mean[a] += m->internal[a] / n;
      }
      nlohmann::json cov = nlohmann::json::array();
      for (std::size_t a = 0; a < k; ++a) {
        nlohmann::json row = nlohmann::json::array();
        for (std::size_t b = 0; b < k; ++b) {
          double c = 0;
          for (const auto* m : used) c += (m->internal[a] - mean[a]) * (m->internal[b] - mean[b]);
          row.push_back(c / (n - 1));
        }
        cov.push_back(row);
      }
      robots["mean"] = mean;
      robots["covariance"] = cov;
    }
    j["robots"] = robots;
  }
  core::AtomicFile out(path);
  out.stream() << j.dump(2) << "\n";
  out.commit();
}

}  // namespace habanero::calibration
