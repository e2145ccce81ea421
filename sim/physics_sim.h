#pragma once
// The physics profile: ODE e-pucks, photochromic floor laid by the UV ring, and the rendered
// omnidirectional camera with the perception pipeline a real robot runs.
#include <memory>

#include "robots/epuck/swarm.h"
#include "sim/simulation.h"

namespace habanero::automode {

struct PhysicsSetup {
  const world::PhysicsModel* physics = nullptr;
  const epuck::EpuckModel* robot = nullptr;
  const photochromic::PhotochromicMaterial* floor = nullptr;
  const optics::UvModuleModel* uv = nullptr;
  const optics::CameraModel* camera = nullptr;
  /// Render and perceive the cameras (controllers that never look can skip them).
  bool cameras = true;
};

class PhysicsSimulation : public SwarmSimulation {
 public:
  PhysicsSimulation(const PhysicsSetup& setup, const world::ArenaModel& arena,
                    const world::StartRegion& start, const epuck::SwarmSetup& swarm);
  // read() hands out pointers to this object (Rm41Input::pending): it stays where it is.
  PhysicsSimulation(const PhysicsSimulation&) = delete;
  PhysicsSimulation& operator=(const PhysicsSimulation&) = delete;
  int robots() const override { return static_cast<int>(swarm_.robots().size()); }
  void read(int i, Rm41Input& in, bool blobs = true) override;
  void write(int i, const Rm41Output& out) override;
  void step() override;
  double time() const override { return swarm_.time(); }
  RobotView view(int i) const override;
  const world::ArenaModel& arena() const override { return swarm_.world().arena(); }
  Eigen::Vector3d floor_rgb(const Eigen::Vector2d& p) const override;
  double floor_coloured_area() const override { return swarm_.coloured_area(); }
  int warnings() const override { return swarm_.world().warnings(); }
  const std::vector<std::vector<core::Pose2>>& last_uv_paths() const override {
    return swarm_.last_uv_paths();
  }
  std::vector<std::string> world_messages() const override {
    return swarm_.world().warning_messages();
  }
  int redone_substeps() const override { return swarm_.world().redone_substeps(); }
  std::size_t floor_cells_stored() const override;
  std::size_t floor_cells_released() const override;

  epuck::Swarm& swarm() { return swarm_; }

 private:
  epuck::Swarm swarm_;
};

}  // namespace habanero::automode
