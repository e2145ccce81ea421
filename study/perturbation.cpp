#include "study/perturbation.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/random.h"

namespace habanero::study {

namespace {

// The root elements of the model files a --set path can start with.
constexpr std::string_view kRoots[] = {"physics", "epuck",   "material", "uv_module",
                                       "camera",  "profile", "mission",  "arena"};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    out.push_back(first == std::string::npos ? "" : item.substr(first, last - first + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string where(const PerturbationFile& f, const Perturbation& p) {
  return f.file + ":" + std::to_string(p.line) + ": <perturb path=\"" + p.path + "\">";
}

}  // namespace

PerturbationFile load_perturbations(const core::ModelDocument& document) {
  PerturbationFile out;
  out.file = document.file();
  out.hash = core::hex64(core::fnv1a64(document.canonical()));
  core::ModelReader reader(document);
  const auto root = reader.root("perturbations");
  for (const auto& node : root.children("perturb")) {
    Perturbation p;
    p.line = node.line();
    p.path = node.text("path");
    const auto dot = p.path.find('.');
    const std::string head = p.path.substr(0, dot);
    if (!p.path.empty() &&
        (dot == std::string::npos || dot + 1 == p.path.size() ||
         std::find(std::begin(kRoots), std::end(kRoots), head) == std::end(kRoots))) {
      node.attribute_error("path", "must be a --set path root.element.attribute whose root is "
                                   "one of physics, epuck, material, uv_module, camera, "
                                   "profile, mission, arena");
    }
    const std::string distribution =
        node.choice("distribution", {"uniform", "normal", "lognormal", "choice"});
    const std::string scope = node.choice("scope", {"run", "robot"}, "run");
    p.scope = scope == "robot" ? Scope::robot : Scope::run;
    if (p.scope == Scope::robot && head != "epuck") {
      node.attribute_error("scope", "'robot' varies the robot model only (paths epuck.*): the "
                                    "other models are shared by every robot of a run");
    }
    if (distribution == "choice") {
      p.distribution = Distribution::choice;
      p.values = split_list(node.text("values"));
      for (const auto& v : p.values) {
        if (v.empty()) {
          node.attribute_error("values", "must be a comma-separated list of non-empty values");
          break;
        }
      }
      if (node.has("weights")) {
        for (const auto& w : split_list(node.text("weights"))) {
          const auto v = core::parse_number(w);
          if (!v || *v < 0) {
            node.attribute_error("weights", "must be numbers >= 0, one per value");
            break;
          }
          p.weights.push_back(*v);
        }
        if (p.weights.size() != p.values.size()) {
          node.attribute_error("weights", "must have one weight per value (" +
                                              std::to_string(p.values.size()) + " values)");
        } else if (std::accumulate(p.weights.begin(), p.weights.end(), 0.0) <= 0) {
          node.attribute_error("weights", "must not all be 0");
        }
      } else {
        p.weights.assign(p.values.size(), 1.0);
      }
      if (node.has("apply") && node.text("apply") != "set") {
        node.attribute_error("apply", "a choice sets the value: apply must be 'set' or absent");
      }
      out.entries.push_back(std::move(p));
      continue;
    }
    const std::string apply = node.choice("apply", {"set", "scale", "add"}, "set");
    p.apply = apply == "scale" ? Apply::scale : apply == "add" ? Apply::add : Apply::set;
    if (distribution == "uniform") {
      p.distribution = Distribution::uniform;
      p.a = node.number("low");
      p.b = node.number("high");
      if (p.b < p.a) node.attribute_error("high", "must be >= low (" + core::shortest_number(p.a) + ")");
    } else if (distribution == "normal") {
      p.distribution = Distribution::normal;
      p.a = node.number("mean");
      p.b = node.number("sd", core::Range::non_negative());
    } else {
      p.distribution = Distribution::lognormal;
      p.a = node.number("mu");
      p.b = node.number("sigma", core::Range::non_negative());
    }
    if (node.has("min")) p.min = node.number("min");
    if (node.has("max")) p.max = node.number("max");
    if (p.min && p.max && *p.max < *p.min) {
      node.attribute_error("max", "must be >= min (" + core::shortest_number(*p.min) + ")");
    }
    out.entries.push_back(std::move(p));
  }
  // <fit>: a calibration's parameters and covariance (calibration/fit_file.h); it expands into
  // one entry per parameter, after the <perturb> entries (adding one shifts no other's draws).
  int group = 0;
  for (const auto& node : root.children("fit")) {
    const std::string file = node.text("file");
    const std::string scope = node.choice("scope", {"run", "robot"}, "run");
    const std::string subset = node.text("parameters", "");
    // estimate: the calibration's uncertainty about one model; robots: the spread of the
    // robots a motion log fitted one by one (robot-to-robot variation).
    const std::string spread = node.choice("spread", {"estimate", "robots"}, "estimate");
    if (file.empty()) continue;
    const std::filesystem::path path =
        std::filesystem::path(document.file()).parent_path() / file;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      node.attribute_error("file", "cannot be read (" + path.string() + ")");
      continue;
    }
    std::ostringstream bytes;
    bytes << in.rdbuf();
    nlohmann::json j = nlohmann::json::parse(bytes.str(), nullptr, false);
    const auto fail = [&](const std::string& why) { node.error("file '" + file + "': " + why); };
    if (!j.is_object() || j.value("format", "") != "habanero-fit-1") {
      fail("not a fit file (format habanero-fit-1, written by `habanero calibrate`)");
      continue;
    }
    const bool robots = spread == "robots";
    if (robots) {
      const auto& r = j.contains("robots") ? j["robots"] : nlohmann::json();
      if (!r.is_object()) {
        fail("spread=\"robots\" needs the spread of robots fitted one by one, which `calibrate "
             "motion` writes for a log of 2 robots or more; this fit has none");
        continue;
      }
      if (!r.value("spread_available", false)) {
        fail("spread=\"robots\": only " + std::to_string(r.value("count", 0)) +
             " of its robots' own fits are well-conditioned; a spread needs at least 2");
        continue;
      }
    } else if (!j.value("covariance_available", false)) {
      fail("the fit has no covariance (it was ill-conditioned or rank-deficient): no "
           "distribution to draw from");
      continue;
    }
    const auto& params = j["parameters"];
    const auto& cov = robots ? j["robots"]["covariance"] : j["covariance"];
    const nlohmann::json no_mean;
    const auto& robots_mean = robots ? j["robots"]["mean"] : no_mean;
    const std::size_t n = params.is_array() ? params.size() : 0;
    bool ok = n > 0 && cov.is_array() && cov.size() == n &&
              (!robots || (robots_mean.is_array() && robots_mean.size() == n));
    for (std::size_t a = 0; ok && a < n; ++a) {
      ok = cov[a].is_array() && cov[a].size() == n && params[a].is_object() &&
           params[a].contains("path") && params[a].contains("transform") &&
           (robots ? robots_mean[a].is_number() : params[a].contains("internal"));
      for (std::size_t b = 0; ok && b < n; ++b) ok = cov[a][b].is_number();
    }
    if (!ok) {
      fail("damaged: parameters and an n x n covariance expected");
      continue;
    }
    // The parameters used: all, or the ones named (by name or path).
    std::vector<std::size_t> used;
    if (subset.empty()) {
      for (std::size_t a = 0; a < n; ++a) used.push_back(a);
    } else {
      std::istringstream words(subset);
      for (std::string w; words >> w;) {
        std::size_t found = n;
        for (std::size_t a = 0; a < n; ++a) {
          if (params[a].value("name", "") == w || params[a].value("path", "") == w) found = a;
        }
        if (found == n) {
          std::string known;
          for (std::size_t a = 0; a < n; ++a) known += (a ? ", " : "") + params[a].value("name", "");
          node.attribute_error("parameters", "'" + w + "' is not a parameter of the fit (" + known + ")");
          ok = false;
        } else {
          used.push_back(found);
        }
      }
    }
    if (!ok || used.empty()) continue;
    const auto k = static_cast<Eigen::Index>(used.size());
    Eigen::MatrixXd c(k, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      for (Eigen::Index b = 0; b < k; ++b) {
        c(a, b) = cov[used[static_cast<std::size_t>(a)]][used[static_cast<std::size_t>(b)]].get<double>();
      }
    }
    Eigen::MatrixXd l;
    if (!robots) {
      Eigen::LLT<Eigen::MatrixXd> llt(c);
      if (llt.info() != Eigen::Success || !c.isApprox(c.transpose())) {
        fail("the covariance is not symmetric positive definite");
        continue;
      }
      l = llt.matrixL();
    } else {
      // A few robots' sample covariance is singular (rank <= robots - 1): its symmetric square
      // root V sqrt(L) V^T draws within the robots' span.
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(c);
      const double top = eigen.eigenvalues().cwiseAbs().maxCoeff();
      if (eigen.info() != Eigen::Success || !c.isApprox(c.transpose()) ||
          eigen.eigenvalues().minCoeff() < -1e-9 * std::max(top, 1e-300)) {
        fail("the robots' covariance is not symmetric positive semi-definite");
        continue;
      }
      l = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
          eigen.eigenvectors().transpose();
    }
    auto dist = std::make_shared<FitDistribution>();
    dist->file = path.string();
    dist->hash = core::hex64(core::fnv1a64(bytes.str()));
    dist->spread = spread;
    for (Eigen::Index a = 0; a < k; ++a) {
      const auto& p = params[used[static_cast<std::size_t>(a)]];
      dist->paths.push_back(p["path"].get<std::string>());
      dist->transforms.push_back(p["transform"].get<std::string>());
      dist->mean.push_back(robots ? robots_mean[used[static_cast<std::size_t>(a)]].get<double>()
                                  : p["internal"].get<double>());
      for (Eigen::Index b = 0; b < k; ++b) dist->cholesky.push_back(l(a, b));
      const auto& t = dist->transforms.back();
      if (t != "log" && t != "logit" && t != "identity") {
        fail("parameter " + dist->paths.back() + ": unknown transform '" + t + "'");
        ok = false;
      }
      const std::string root_of = dist->paths.back().substr(0, dist->paths.back().find('.'));
      if (scope == "robot" && root_of != "epuck") {
        node.attribute_error("scope", "'robot' varies the robot model only (paths epuck.*): "
                                      "this fit's parameters are " + root_of + "'s");
        ok = false;
      }
    }
    if (!ok) continue;
    for (std::size_t a = 0; a < dist->paths.size(); ++a) {
      Perturbation p;
      p.line = node.line();
      p.path = dist->paths[a];
      p.distribution = Distribution::fit;
      p.apply = Apply::set;
      p.scope = scope == "robot" ? Scope::robot : Scope::run;
      p.fit = dist;
      p.component = a;
      p.group = group;
      out.entries.push_back(std::move(p));
    }
    // A motion fit's values are those of the exact motion model (docs/calibration.md): the
    // robot they go into moves by exact arcs, as the model `calibrate motion` writes does.
    if (j.value("kind", "") == "motion") {
      Perturbation p;
      p.line = node.line();
      p.path = "epuck.wheels.integration";
      p.distribution = Distribution::choice;
      p.apply = Apply::set;
      p.scope = scope == "robot" ? Scope::robot : Scope::run;
      p.values = {"arc"};
      p.weights = {1.0};
      out.entries.push_back(std::move(p));
    }
    ++group;
  }
  reader.finish();
  if (out.entries.empty()) {
    throw core::ModelError(out.file + ":" + std::to_string(root.line()) +
                           ": <perturbations> has no <perturb> or <fit> entry");
  }
  return out;
}

PerturbationFile load_perturbations(const std::filesystem::path& file) {
  return load_perturbations(core::ModelDocument::load_file(file));
}

double draw(const PerturbationFile& file, std::size_t entry, std::uint64_t seed,
            std::uint64_t reality, int robot) {
  const Perturbation& p = file.entries.at(entry);
  if (p.distribution == Distribution::fit) {
    // The whole vector from the <fit>'s own stream, so its components stay correlated.
    core::RandomStream rng(seed, "perturb/reality/" + std::to_string(reality) + "/robot/" +
                                     std::to_string(robot) + "/fit/" + std::to_string(p.group));
    const auto& f = *p.fit;
    const std::size_t n = f.mean.size();
    std::vector<double> z(n);
    for (auto& v : z) v = rng.gaussian();
    double u = f.mean[p.component];
    // The factor is lower-triangular (Cholesky) for an estimate, full (symmetric square root)
    // for the robots' spread; the upper zeros of the first add nothing.
    for (std::size_t b = 0; b < n; ++b) u += f.cholesky[p.component * n + b] * z[b];
    const std::string& t = f.transforms[p.component];
    return t == "log" ? std::exp(u) : t == "logit" ? 1.0 / (1.0 + std::exp(-u)) : u;
  }
  core::RandomStream rng(seed, "perturb/reality/" + std::to_string(reality) + "/robot/" +
                                   std::to_string(robot) + "/entry/" + std::to_string(entry));
  if (p.distribution == Distribution::choice) {
    const double total = std::accumulate(p.weights.begin(), p.weights.end(), 0.0);
    double u = rng.uniform() * total;
    for (std::size_t k = 0; k < p.weights.size(); ++k) {
      if (u < p.weights[k]) return static_cast<double>(k);
      u -= p.weights[k];
    }
    // Rounding left u just above the last positive weight.
    for (std::size_t k = p.weights.size(); k-- > 0;) {
      if (p.weights[k] > 0) return static_cast<double>(k);
    }
    return 0.0;
  }
  const auto sample = [&] {
    switch (p.distribution) {
      case Distribution::uniform:
        return p.a == p.b ? p.a : rng.uniform(p.a, p.b);
      case Distribution::normal:
        return p.b == 0 ? p.a : p.a + p.b * rng.gaussian();
      default:
        return p.b == 0 ? std::exp(p.a) : std::exp(p.a + p.b * rng.gaussian());
    }
  };
  constexpr int kTries = 10000;
  for (int i = 0; i < kTries; ++i) {
    const double v = sample();
    if ((!p.min || v >= *p.min) && (!p.max || v <= *p.max)) return v;
  }
  throw core::UsageError(where(file, p) + ": no draw in " + std::to_string(kTries) +
                         " fell inside [min, max]: the truncation keeps (almost) nothing of the "
                         "distribution");
}

std::string applied_value(const PerturbationFile& file, std::size_t entry, double d,
                          const std::string& nominal) {
  const Perturbation& p = file.entries.at(entry);
  if (p.distribution == Distribution::choice) {
    return p.values.at(static_cast<std::size_t>(d));
  }
  double value = d;
  const auto n = core::parse_number(nominal);
  if (p.apply != Apply::set) {
    if (!n) {
      throw core::UsageError(where(file, p) + ": apply=\"" +
                             std::string(p.apply == Apply::scale ? "scale" : "add") +
                             "\" needs a number, but the model's value is '" +
                             core::printable(nominal) + "'");
    }
    value = p.apply == Apply::scale ? *n * d : *n + d;
  }
  if (!std::isfinite(value)) {
    throw core::UsageError(where(file, p) + ": the drawn value is not finite (" +
                           core::shortest_number(value) + ")");
  }
  // A value equal to the nominal keeps the file's text, so a zero-width perturbation writes
  // the model file as it was (and its model hash stays the same).
  if (n && *n == value) return nominal;
  return core::shortest_number(value);
}

}  // namespace habanero::study
