#include "apps/score.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "missions/mission.h"
#include "calibration/csv.h"
#include "calibration/motion_data.h"
#include "core/error.h"
#include "core/format.h"

namespace habanero::app {

namespace fs = std::filesystem;
using core::UsageError;

namespace {

// Rows closer than this to a sampling time are that time's pose (a simulated run's log has a
// row at every control step; a tracker's clock may differ by rounding).
constexpr double kSameTime = 1e-9;
// A tracker that loses a robot for longer than this is worth a warning.
constexpr double kLongGap = 1.0;

struct LoggedEvents {
  std::optional<double> stop;  // STOP: when the light came on, s (the log's clock)
  std::string stop_block;
  int stop_line = 0;
};

LoggedEvents read_events(const fs::path& file) {
  using namespace calibration;
  LoggedEvents e;
  // A run without events (a mission without STOP's light) writes the header alone.
  {
    std::ifstream in(file);
    int lines = 0;
    for (std::string l; std::getline(in, l);) {
      if (!l.empty() && l.back() == '\r') l.pop_back();
      if (!l.empty() && l.front() != '#') ++lines;
    }
    if (lines == 1) return e;
  }
  const CsvTable table = read_csv(file);
  const std::vector<ColumnSpec> specs = {
      {"event", {{"", 1.0}}, true},
      {"time", {{"s", 1.0}, {"ms", 1e-3}}, true},
      {"block", {{"", 1.0}}, false},
  };
  ProblemList problems;
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();
  for (const CsvRow& row : table.rows) {
    const auto event = cell_label(table, row, m[0], problems);
    const auto time = cell_number(table, row, m[1], problems);
    if (!event || !time) continue;
    if (*event == "stop") {
      if (e.stop) {
        problems.add(table.at(row.line) + "a second 'stop' event (the first at line " +
                     std::to_string(e.stop_line) + "): STOP's light comes on once");
        continue;
      }
      e.stop = *time;
      e.stop_line = row.line;
      if (m[2].index >= 0) e.stop_block = row.cells[static_cast<std::size_t>(m[2].index)];
    } else {
      problems.add(table.at(row.line) + "unknown event '" + core::printable(*event) +
                   "' (known: stop, the time STOP's light comes on)");
    }
  }
  problems.throw_if_any();
  return e;
}

}  // namespace

std::string events_csv(const ModelSet& models, double stop_time, const std::string& block) {
  std::ostringstream out;
  out << "event,time_s,block\n";
  if (models.mission.random_light) {
    out << "stop," << core::shortest_number(stop_time) << "," << core::csv_field(block) << "\n";
  }
  return out.str();
}

nlohmann::json run_score(const ScoreOptions& o) {
  const ModelSet models = load_model_set(o.sources);
  calibration::TrackingNeeds needs;
  needs.commands = false;
  needs.yaw = false;
  needs.min_poses = 2;
  needs.purpose = "scoring a run";
  const auto log = calibration::load_tracking_table(o.tracking, needs);
  if (log.robots.empty()) throw core::ModelError(o.tracking.string() + ": no robot in the log");

  const double dt = models.physics.control_step;
  const double duration = o.duration.value_or(models.scenario.duration);
  const long steps = std::lround(duration / dt);
  if (!(duration > 0) || steps < 1) {
    throw UsageError("--duration " + core::format_number(duration) + ": shorter than one control step");
  }
  double start = std::numeric_limits<double>::infinity();
  for (const auto& r : log.robots) start = std::min(start, r.poses.front().time);
  if (o.start) start = *o.start;
  const double end = start + static_cast<double>(steps) * dt;

  std::vector<std::string> warnings = models.warnings;
  for (const auto& r : log.robots) {
    if (r.poses.front().time > start + kSameTime) {
      throw UsageError(o.tracking.string() + ":" + std::to_string(r.poses.front().line) +
                       ": robot '" + r.name + "' is first seen at " +
                       core::format_number(r.poses.front().time) + " s, after the run's start (" +
                       core::format_number(start) + " s): every robot must be tracked from the start");
    }
    if (r.poses.back().time < end - kSameTime) {
      throw UsageError(o.tracking.string() + ":" + std::to_string(r.poses.back().line) +
                       ": robot '" + r.name + "' is last seen at " +
                       core::format_number(r.poses.back().time) + " s, before the run's end (" +
                       core::format_number(end) + " s = start + " + core::format_number(duration) +
                       " s; --duration scores a shorter run)");
    }
  }
  if (static_cast<int>(log.robots.size()) != models.scenario.robots) {
    warnings.push_back("the log tracks " + std::to_string(log.robots.size()) + " robots, the mission " +
                       models.scenario.name + " starts " + std::to_string(models.scenario.robots));
  }

  automode::MissionEvents events;
  events.lights_off.assign(models.mission.lights.size(), std::numeric_limits<double>::infinity());
  LoggedEvents logged;
  if (!o.events.empty()) logged = read_events(o.events);
  if (models.mission.random_light) {
    if (!logged.stop) {
      throw UsageError("mission " + models.scenario.name + ": its score depends on when the light "
                       "came on: give --events FILE with a row 'stop,<time_s>' (the log's clock)");
    }
    events.event_time = *logged.stop - start;
  } else if (logged.stop) {
    warnings.push_back(o.events.string() + ":" + std::to_string(logged.stop_line) +
                       ": a 'stop' event, but mission " + models.scenario.name +
                       " has no such light: ignored");
  }

  // Positions at every control step, interpolated between each robot's rows.
  std::vector<std::size_t> cursor(log.robots.size(), 0);
  std::vector<std::string> gaps;
  const auto position_at = [&](std::size_t i, double t) {
    const auto& poses = log.robots[i].poses;
    std::size_t& k = cursor[i];
    while (k + 1 < poses.size() && poses[k + 1].time <= t + kSameTime) ++k;
    const auto& a = poses[k];
    if (std::abs(a.time - t) <= kSameTime || k + 1 == poses.size()) {
      return Eigen::Vector2d(a.x, a.y);
    }
    const auto& b = poses[k + 1];
    if (b.time - a.time > kLongGap && gaps.size() < 20) {
      const std::string g = "robot '" + log.robots[i].name + "': no pose between " +
                            core::format_number(a.time) + " s and " + core::format_number(b.time) +
                            " s (lines " + std::to_string(a.line) + ", " + std::to_string(b.line) +
                            "): interpolated";
      if (gaps.empty() || gaps.back() != g) gaps.push_back(g);
    }
    const double w = (t - a.time) / (b.time - a.time);
    return Eigen::Vector2d(a.x + w * (b.x - a.x), a.y + w * (b.y - a.y));
  };
  automode::Objective objective(models.mission.objective, events);
  std::vector<Eigen::Vector2d> p(log.robots.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = position_at(i, start);
  objective.start(p);
  for (long k = 1; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;  // as a simulation's clock reads it
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = position_at(i, start + t);
    objective.observe(t, p);
  }
  warnings.insert(warnings.end(), gaps.begin(), gaps.end());

  nlohmann::json j;
  j["mission"] = models.scenario.name;
  j["objective"] = models.mission.objective.kind;
  j["sense"] = automode::to_string(models.mission.objective.sense);
  j["score"] = objective.score();
  j["cost"] = objective.cost();
  j["robots"] = log.robots.size();
  j["steps"] = steps;
  j["duration"] = static_cast<double>(steps) * dt;
  j["start"] = start;
  j["tracking"] = {{"file", fs::absolute(o.tracking).lexically_normal().string()},
                   {"hash", core::hex64(log.hash)},
                   {"poses", log.pose_count()}};
  if (!o.events.empty()) {
    j["events"] = {{"file", fs::absolute(o.events).lexically_normal().string()}};
    if (logged.stop) j["events"]["stop"] = *logged.stop;
  }
  j["model_hash"] = models.hash;
  j["warnings"] = warnings.size();
  j["warning_messages"] = warnings;
  return j;
}

}  // namespace habanero::app
