#include "sim/model_set.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/random.h"

namespace habanero::app {

std::filesystem::path resolve_mission(const std::filesystem::path& models_dir,
                                      const std::string& mission) {
  if (mission.find('/') != std::string::npos || mission.ends_with(".xml")) {
    if (!std::filesystem::exists(mission)) {
      throw core::UsageError("--mission: no such file '" + mission + "'");
    }
    return mission;
  }
  const auto path = models_dir / "missions" / (mission + ".xml");
  if (std::filesystem::exists(path)) return path;
  std::string known;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(models_dir / "missions", ec)) {
    if (e.path().extension() == ".xml") {
      known += std::string(known.empty() ? "" : ", ") + e.path().stem().string();
    }
  }
  if (known.empty()) {
    throw core::UsageError("--mission '" + mission + "': the models folder '" +
                           models_dir.string() + "' holds no mission files (" +
                           (models_dir / "missions").string() +
                           "/*.xml): is --models a folder of model files like models/?");
  }
  throw core::UsageError("--mission: unknown mission '" + mission + "' (known: " + known +
                         "; or give a path to a mission file)");
}

namespace {

void apply_overrides(std::vector<core::ModelDocument*> docs,
                     const std::vector<std::string>& overrides, bool final_pass,
                     std::vector<bool>& applied) {
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    if (applied[i]) continue;
    const std::string& o = overrides[i];
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw core::UsageError("--set '" + o +
                             "': expected PATH=VALUE, e.g. epuck.wheels.radius=0.0205");
    }
    const std::string path = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    for (auto* d : docs) {
      if (d->apply_override(path, value)) {
        applied[i] = true;
        break;
      }
    }
    if (!applied[i] && final_pass) {
      const auto dot = path.find('.');
      if (dot == std::string::npos) {
        throw core::UsageError("--set " + o + ": unknown path: expected ROOT.ELEMENT.ATTRIBUTE");
      }
      throw core::UsageError(
          "--set " + o + ": unknown path: '" + path.substr(0, dot) +
          "' is not a model (one of: physics, epuck, material, uv_module, camera, "
          "profile, mission, arena)");
    }
  }
}

ProfileKind profile_kind(const core::ModelDocument& doc) {
  const char* kind = doc.root()->Attribute("kind");
  const std::string k = kind ? kind : "";
  if (doc.root_name() != "profile" || (k != "physics" && k != "abstract")) {
    throw core::ModelError(doc.file() + ":" + std::to_string(doc.root()->GetLineNum()) +
                           ": a profile is <profile kind=\"physics|abstract\">, found <" +
                           doc.root_name() + (kind ? " kind=\"" + core::printable(k) + "\"" : "") +
                           ">");
  }
  return k == "abstract" ? ProfileKind::kAbstract : ProfileKind::kPhysics;
}

automode::ModuleOptions load_physics_profile(const core::ModelDocument& doc) {
  core::ModelReader reader(doc);
  auto root = reader.root("profile");
  root.choice("kind", {"physics"});
  const automode::ModuleOptions modules = automode::read_module_options(root);
  reader.finish();
  return modules;
}

// Physical ranges of the abstract profile's parameters (its loader asks only for positive
// numbers): outside the first interval an error, outside the usual one a warning.
void check_abstract_ranges(const core::ModelDocument& doc) {
  using core::Range;
  core::ModelReader reader(doc);
  auto root = reader.root("profile");
  auto robot = root.child("robot");
  robot.number("radius", Range::between(0.01, 0.2).usual(0.03, 0.04));
  robot.number("wheel_separation", Range::between(0.01, 0.4).usual(0.045, 0.06));
  // Robots move up to 0.16 m/s: a step of 1 s already carries one 16 cm, 4 body radii.
  root.child("step").number("control", Range{0.0, 1.0, true, false}.usual(0.05, 0.2));
  auto collisions = root.child("collisions");
  collisions.number("margin", Range::between(0, 0.2).usual(0.005, 0.1));
  collisions.number("tolerance", Range{0.0, 0.05, true, false}.usual(1e-4, 0.01));
  auto pheromone = root.child("pheromone");
  // 5 mm cells: a 20 x 20 m floor is 16 M cells already.
  pheromone.number("pitch", Range::between(0.005, 0.2).usual(0.01, 0.05));
  pheromone.number("thin_radius", Range::between(0, 0.2).usual(0.005, 0.1));
  pheromone.number("thick_radius", Range::between(0, 0.2).usual(0.005, 0.1));
  // The camera sees a few decimetres (ARGoS: 0.335 m); 2 m is far beyond any turret.
  root.child("camera").number("range", Range{0.0, 2.0, true, false}.usual(0.1, 0.6));
  if (!reader.problems().empty()) {
    std::string message;
    for (const auto& p : reader.problems()) message += (message.empty() ? "" : "\n") + p;
    throw core::ModelError(message);
  }
  for (const auto& w : reader.warnings()) doc.add_warning(w);
}

}  // namespace

std::string absolute_path(const std::string& p) {
  if (p.empty()) return p;
  std::error_code ec;
  const auto a = std::filesystem::absolute(p, ec);
  return (ec ? std::filesystem::path(p) : a).lexically_normal().string();
}

std::string normalised_mission(const std::string& m) {
  return m.find('/') != std::string::npos || m.ends_with(".xml") ? absolute_path(m) : m;
}

std::string normalised_profile(const std::string& p) {
  return p == "physics" || p == "abstract" ? p : absolute_path(p);
}

ModelSources with_absolute_paths(ModelSources s) {
  s.models_dir = absolute_path(s.models_dir.string());
  s.robot_file = absolute_path(s.robot_file.string());
  s.physics_file = absolute_path(s.physics_file.string());
  s.material_file = absolute_path(s.material_file.string());
  s.mission = normalised_mission(s.mission);
  s.profile = normalised_profile(s.profile);
  return s;
}

const char* profile_name(ProfileKind kind) {
  return kind == ProfileKind::kAbstract ? "abstract" : "physics";
}

void check_profile(const core::ModelDocument& doc) {
  if (profile_kind(doc) == ProfileKind::kAbstract) {
    automode::load_abstract_profile(doc);
    check_abstract_ranges(doc);
  } else {
    load_physics_profile(doc);
  }
}

std::string robot_model_file(int k) {
  std::string n = std::to_string(k);
  if (n.size() < 3) n.insert(0, 3 - n.size(), '0');
  return "robots/epuck-" + n + ".xml";
}

ModelSet load_model_set(const ModelSources& sources) {
  const auto physics_file =
      sources.physics_file.empty() ? sources.models_dir / "physics.xml" : sources.physics_file;
  const auto robot_file =
      sources.robot_file.empty() ? sources.models_dir / "epuck.xml" : sources.robot_file;
  const auto mission_file = resolve_mission(sources.models_dir, sources.mission);

  const auto material_file = sources.material_file.empty()
                                 ? sources.models_dir / "floor" / "phormica.xml"
                                 : sources.material_file;

  std::filesystem::path profile_file = sources.profile;
  if (sources.profile == "physics" || sources.profile == "abstract") {
    profile_file = sources.models_dir / "profiles" / (sources.profile + ".xml");
  } else if (!std::filesystem::exists(profile_file)) {
    throw core::UsageError("--profile: '" + sources.profile +
                           "' is neither physics, abstract nor an existing profile file");
  }

  ModelSet set;
  for (const auto& f :
       {physics_file, robot_file, material_file, sources.models_dir / "optics" / "uv-ring.xml",
        sources.models_dir / "optics" / "camera.xml", profile_file, mission_file}) {
    set.documents.push_back(core::ModelDocument::load_file(f));
  }
  enum { kPhysics, kRobot, kMaterial, kUv, kCamera, kProfile, kMission, kArena };
  std::vector<bool> applied(sources.overrides.size(), false);
  // The mission names its arena: apply the first documents' overrides before loading it.
  std::vector<core::ModelDocument*> first;
  for (auto& d : set.documents) first.push_back(&d);
  apply_overrides(first, sources.overrides, false, applied);
  set.scenario = automode::load_mission_model(set.documents[kMission]).scenario;
  if (!std::filesystem::exists(set.scenario.arena_file)) {
    throw core::ModelError(mission_file.string() + ": <arena> file '" +
                           set.scenario.arena_file.string() + "' does not exist");
  }
  set.documents.push_back(core::ModelDocument::load_file(set.scenario.arena_file));
  apply_overrides({&set.documents[kArena]}, sources.overrides, true, applied);

  set.physics = world::load_physics_model(set.documents[kPhysics]);
  set.robot = epuck::load_epuck_model(set.documents[kRobot]);
  // Per-robot models: numbered from 000 without gaps; the --set overrides apply to each.
  std::vector<core::ModelDocument> robot_documents;
  // (file, canonical form) of every per-robot model, for the hash.
  std::vector<std::pair<std::string, std::string>> robot_records;
  std::vector<std::string> robot_warnings;
  if (!sources.robot_overrides.empty()) {
    // Drawn per robot (apps/model_draws.h): the robot model with each robot's overrides. One
    // working copy takes each robot's values in turn (every robot overrides the same
    // parameters), so the document is parsed once, not once per robot.
    auto doc =
        core::ModelDocument::parse(set.documents[kRobot].text(), set.documents[kRobot].file());
    for (const auto& list : sources.robot_overrides) {
      std::vector<bool> each(list.size(), false);
      apply_overrides({&doc}, list, true, each);
      set.robot_models.push_back(epuck::load_epuck_model(doc));
      robot_records.emplace_back(doc.file(), doc.canonical());
    }
    robot_warnings = doc.warnings();
  } else if (sources.robot_file.empty()) {
    for (int k = 0; k < 100000; ++k) {
      const auto f = sources.models_dir / robot_model_file(k);
      std::error_code ec;
      if (!std::filesystem::exists(f, ec)) break;
      robot_documents.push_back(core::ModelDocument::load_file(f));
      std::vector<bool> each(sources.overrides.size(), false);
      apply_overrides({&robot_documents.back()}, sources.overrides, false, each);
      set.robot_models.push_back(epuck::load_epuck_model(robot_documents.back()));
    }
  }
  set.material = photochromic::load_photochromic_material(set.documents[kMaterial]);
  set.uv = optics::load_uv_module_model(set.documents[kUv]);
  set.camera = optics::load_camera_model(set.documents[kCamera]);
  set.profile_kind = profile_kind(set.documents[kProfile]);
  if (set.profile_kind == ProfileKind::kAbstract) {
    set.abstract = automode::load_abstract_profile(set.documents[kProfile]);
    set.modules = set.abstract.modules;
    check_abstract_ranges(set.documents[kProfile]);
  } else {
    set.modules = load_physics_profile(set.documents[kProfile]);
  }
  set.mission = automode::load_mission_model(set.documents[kMission]);
  set.scenario = set.mission.scenario;
  set.arena = world::load_arena_model(set.documents[kArena]);
  if (const auto problem =
          world::start_region_problem(set.arena, set.scenario.start, set.robot.body_radius);
      !problem.empty()) {
    throw core::ModelError(set.documents[kMission].file() + ":" +
                           std::to_string(set.scenario.start.line) + ": <start>: " + problem);
  }

  for (const auto& d : set.documents) {
    set.warnings.insert(set.warnings.end(), d.warnings().begin(), d.warnings().end());
  }
  for (const auto& d : robot_documents) {
    set.warnings.insert(set.warnings.end(), d.warnings().begin(), d.warnings().end());
    robot_records.emplace_back(d.file(), d.canonical());
  }
  // A value unusual for every robot is said once.
  for (const auto& w : robot_warnings) {
    if (std::find(set.warnings.begin(), set.warnings.end(), w) == set.warnings.end()) {
      set.warnings.push_back(w);
    }
  }

  const bool abstract = set.profile_kind == ProfileKind::kAbstract;
  if (abstract) {
    // Calibrated motors are the physics profile's: the original ARGoS e-puck, which the abstract
    // profile is, has none (docs/physics.md, "Motors"). Said once, whichever robots have them.
    auto calibrated = [](const epuck::EpuckModel& r) {
      return r.speed_factor != 1.0 || r.motor_time_constant != 0.0 || r.lateral_slip != 0.0;
    };
    bool motors = calibrated(set.robot);
    for (const auto& r : set.robot_models) motors = motors || calibrated(r);
    if (motors) {
      set.warnings.push_back(
          set.documents[kRobot].file() +
          ": <motor> (speed_factor, time_constant, lateral_slip) is not simulated by the "
          "abstract profile: the original ARGoS e-puck has no equivalent; use the physics "
          "profile to run calibrated motors");
    }
  }

  const auto hex = [](std::uint64_t v) { return core::hex64(v); };
  std::uint64_t h = core::fnv1a64("habanero-model-v1");
  for (int k = kPhysics; k <= kArena; ++k) {
    if (abstract && (k == kMaterial || k == kUv || k == kCamera)) continue;
    const auto& d = set.documents[static_cast<std::size_t>(k)];
    const std::string canonical = d.canonical();
    h = core::fnv1a64(canonical, h);
    std::error_code ec;
    auto file = std::filesystem::absolute(d.file(), ec);
    set.files.push_back({d.root_name(),
                         (ec ? std::filesystem::path(d.file()) : file).lexically_normal().string(),
                         hex(core::fnv1a64(canonical))});
  }
  // The per-robot models after the others (a folder without them hashes as before).
  for (const auto& [name, canonical] : robot_records) {
    h = core::fnv1a64(canonical, h);
    std::error_code ec;
    auto file = std::filesystem::absolute(name, ec);
    set.files.push_back({"epuck",
                         (ec ? std::filesystem::path(name) : file).lexically_normal().string(),
                         hex(core::fnv1a64(canonical))});
  }
  set.hash = hex(h);
  return set;
}

}  // namespace habanero::app
