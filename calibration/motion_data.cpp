#include "calibration/motion_data.h"

#include <cstdio>
#include <map>
#include <numbers>

namespace habanero::calibration {

namespace {

std::string format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

}  // namespace

std::size_t TrackingData::pose_count() const {
  std::size_t n = 0;
  for (const auto& r : robots) n += r.poses.size();
  return n;
}

TrackingData parse_tracking_table(const CsvTable& table, const TrackingNeeds& needs) {
  constexpr double kDegree = std::numbers::pi / 180.0;
  const std::vector<ColumnSpec> specs = {
      {"time", {{"s", 1.0}, {"ms", 1e-3}}, true},
      {"robot", {{"", 1.0}}, true},
      {"x", {{"m", 1.0}, {"mm", 1e-3}}, true},
      {"y", {{"m", 1.0}, {"mm", 1e-3}}, true},
      {"yaw", {{"rad", 1.0}, {"deg", kDegree}}, needs.yaw},
      {"v_left", {{"m_s", 1.0}, {"mm_s", 1e-3}}, needs.commands},
      {"v_right", {{"m_s", 1.0}, {"mm_s", 1e-3}}, needs.commands},
  };
  ProblemList problems;
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();

  TrackingData data;
  data.description = "tracking log " + table.file;
  char hash[19];
  std::snprintf(hash, sizeof hash, "0x%016llx",
                static_cast<unsigned long long>(table.content_hash));
  data.sources = {table.file + " (FNV-1a " + hash + ")"};
  data.hash = table.content_hash;
  std::map<std::string, std::size_t> index_of;
  std::map<std::string, int> first_line;
  for (const CsvRow& row : table.rows) {
    const auto robot = cell_label(table, row, m[1], problems);
    double v[7] = {};
    bool ok = robot.has_value();
    for (int k : {0, 2, 3, 4, 5, 6}) {
      if (m[static_cast<std::size_t>(k)].index < 0) continue;  // an optional column absent: 0
      const auto n = cell_number(table, row, m[k], problems);
      if (n) {
        v[k] = *n;
      } else {
        ok = false;
      }
    }
    if (!ok) continue;
    auto [it, fresh] = index_of.try_emplace(*robot, data.robots.size());
    if (fresh) {
      data.robots.push_back({*robot, {}});
      first_line[*robot] = row.line;
    }
    auto& poses = data.robots[it->second].poses;
    if (!poses.empty() && !(v[0] > poses.back().time)) {
      problems.add(table.at(row.line) + "time " + format(v[0]) + " s of robot '" + *robot +
                   "' is not after " + format(poses.back().time) + " s at line " +
                   std::to_string(poses.back().line) + " (times must increase per robot)");
      continue;
    }
    poses.push_back({v[0], v[2], v[3], v[4], v[5], v[6], row.line});
  }
  for (const auto& r : data.robots) {
    if (r.poses.size() < needs.min_poses) {
      problems.add(table.at(first_line[r.name]) + "robot '" + r.name + "' has " +
                   std::to_string(r.poses.size()) + " poses; " + needs.purpose +
                   " needs at least " + std::to_string(needs.min_poses));
    }
  }
  problems.throw_if_any();
  return data;
}

TrackingData load_tracking_table(const std::filesystem::path& path, const TrackingNeeds& needs) {
  return parse_tracking_table(read_csv(path), needs);
}

}  // namespace habanero::calibration
