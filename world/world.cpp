#include "world/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace habanero::world {

void ensure_ode_ready() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

namespace {

const Surface* surface_of(dGeomID g) { return static_cast<const Surface*>(dGeomGetData(g)); }

}  // namespace

World::World(const PhysicsModel& physics, const ArenaModel& arena)
    : physics_(physics), arena_(arena) {
  ensure_ode_ready();
  world_.reset(dWorldCreate());
  dWorldSetGravity(world_.get(), 0, 0, -physics_.gravity);
  dWorldSetERP(world_.get(), physics_.erp);
  dWorldSetCFM(world_.get(), physics_.cfm);
  dWorldSetContactSurfaceLayer(world_.get(), physics_.contact_surface_layer);
  dWorldSetContactMaxCorrectingVel(world_.get(), physics_.max_correcting_velocity);
  dWorldSetQuickStepNumIterations(world_.get(), physics_.quickstep_iterations);
  // Bodies never fall asleep: a robot at rest must still answer its motors at once.
  dWorldSetAutoDisableFlag(world_.get(), 0);

  robot_space_.reset(dHashSpaceCreate(nullptr));
  dHashSpaceSetLevels(robot_space_.get(), -6, -2);  // cells of 1/64 m .. 1/4 m
  dSpaceSetCleanup(robot_space_.get(), 0);          // robots own their geoms
  static_space_.reset(dHashSpaceCreate(nullptr));
  dHashSpaceSetLevels(static_space_.get(), -6, 1);
  dSpaceSetCleanup(static_space_.get(), 1);
  contacts_.reset(dJointGroupCreate(0));

  floor_plane_.reset(dCreatePlane(nullptr, 0, 0, 1, 0));
  // The floor's friction is not a limit of its own: the touching surface's coefficient rules.
  floor_surface_.friction = std::numeric_limits<double>::infinity();
  dGeomSetData(floor_plane_.get(), &floor_surface_);
  static_surface_.friction = physics_.robot_wall_friction;

  for (const auto& b : arena_.boxes) {
    dGeomID g = dCreateBox(static_space_.get(), b.size_x, b.size_y, b.size_z);
    dGeomSetPosition(g, b.x, b.y, b.z);
    dMatrix3 r;
    dRFromAxisAndAngle(r, 0, 0, 1, b.yaw);
    dGeomSetRotation(g, r);
    dGeomSetData(g, &static_surface_);
  }
  for (const auto& c : arena_.cylinders) {
    dGeomID g = dCreateCylinder(static_space_.get(), c.radius, c.height);
    dGeomSetPosition(g, c.x, c.y, c.height / 2);
    dGeomSetData(g, &static_surface_);
  }
  ray_.reset(dCreateRay(nullptr, 1.0));
  dGeomRaySetClosestHit(ray_.get(), 1);
}

World::~World() {
  // Contacts reference bodies: empty the group before the world (and its bodies) goes.
  if (contacts_) dJointGroupEmpty(contacts_.get());
}

void World::add_floor_geom(dGeomID geom) { floor_geoms_.push_back(geom); }

void World::warn(const std::string& what) {
  ++warnings_;
  if (warning_messages_.size() < 100) {
    warning_messages_.push_back("t=" + std::to_string(time_) + " s: " + what);
  }
}

void World::add_contact(dGeomID a, dGeomID b, const dContactGeom& geom, double friction) {
  dContact c{};
  c.geom = geom;
  c.surface.mode = dContactSoftERP | dContactSoftCFM;
  if (friction > 0) {
    c.surface.mode |= dContactApprox1;
    c.surface.mu = friction;
  } else {
    c.surface.mu = 0;
  }
  c.surface.soft_erp = physics_.contact_erp;
  c.surface.soft_cfm = physics_.contact_cfm;
  dJointID j = dJointCreateContact(world_.get(), contacts_.get(), &c);
  dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
  ++last_contacts_;
}

void World::collide_pair(dGeomID a, dGeomID b) {
  dBodyID ba = dGeomGetBody(a);
  dBodyID bb = dGeomGetBody(b);
  if (ba == bb) return;  // two static geoms, or parts of one body
  const Surface* sa = surface_of(a);
  const Surface* sb = surface_of(b);
  if (sa && sb && sa->robot >= 0 && sa->robot == sb->robot) return;  // parts of one robot
  constexpr int kMaxContacts = 4;
  dContactGeom contacts[kMaxContacts];
  const int n = dCollide(a, b, kMaxContacts, contacts, sizeof(dContactGeom));
  if (n <= 0) return;
  const double friction = std::min(sa ? sa->friction : 0.0, sb ? sb->friction : 0.0);
  const bool robot_robot = sa && sb && sa->robot >= 0 && sb->robot >= 0;
  const double mu = robot_robot ? physics_.robot_robot_friction : friction;
  for (int i = 0; i < n; ++i) add_contact(a, b, contacts[i], mu);
}

void World::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<World*>(data)->collide_pair(a, b);
}

void World::substep() {
  last_contacts_ = 0;
  for (dGeomID g : floor_geoms_) collide_pair(g, floor_plane_.get());
  dSpaceCollide(robot_space_.get(), this, &World::near_callback);
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space_.get()),
                 reinterpret_cast<dGeomID>(static_space_.get()), this, &World::near_callback);
  const int ok = physics_.solver == Solver::kStep
                     ? dWorldStep(world_.get(), physics_.substep)
                     : dWorldQuickStep(world_.get(), physics_.substep);
  if (!ok) warn("ODE step failed (out of memory)");
  dJointGroupEmpty(contacts_.get());
  ++substeps_;
  time_ = static_cast<double>(substeps_) * physics_.substep;
}

namespace {
struct RayQuery {
  int self;
  double best;
};
void ray_callback(void* data, dGeomID ray, dGeomID other) {
  auto* q = static_cast<RayQuery*>(data);
  const Surface* s = surface_of(other);
  if (s && s->robot == q->self && q->self >= 0) return;
  dContactGeom c;
  if (dCollide(ray, other, 1, &c, sizeof(dContactGeom)) > 0) q->best = std::min(q->best, c.depth);
}
}  // namespace

double World::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double length,
                       int self) const {
  dGeomID ray = ray_.get();
  dGeomRaySetLength(ray, length);
  dGeomRaySet(ray, origin.x(), origin.y(), origin.z(), dir.x(), dir.y(), dir.z());
  RayQuery q{self, length};
  dSpaceCollide2(ray, reinterpret_cast<dGeomID>(static_space_.get()), &q, &ray_callback);
  dSpaceCollide2(ray, reinterpret_cast<dGeomID>(robot_space_.get()), &q, &ray_callback);
  return q.best;
}

}  // namespace habanero::world
