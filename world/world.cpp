#include "world/world.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>

namespace habanero::world {

namespace {

// The world stepping on this thread: ODE's message handler is process-wide, its messages come
// from the solver of the step in progress.
thread_local World* stepping = nullptr;

// ODE's non-fatal messages (e.g. "LCP internal error, s <= 0": the dense solver met a
// degenerate pivot and dropped the remaining contact forces of that sub-step) go to the world
// that caused them: a sub-step it redoes successfully (World::substep) drops them, otherwise
// they become warnings, counted in a run's `warnings`, instead of lines on stderr. Outside a
// step they are printed as ODE would.
void ode_message(int num, const char* msg, va_list ap) {
  char text[512];
  std::vsnprintf(text, sizeof text, msg, ap);
  if (stepping != nullptr) {
    stepping->solver_message(num, text);
  } else {
    std::fprintf(stderr, "ODE Message %d: %s\n", num, text);
  }
}

}  // namespace

void ensure_ode_ready() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&ode_message);
  });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

namespace {

const Surface* surface_of(dGeomID g) { return static_cast<const Surface*>(dGeomGetData(g)); }

}  // namespace

World::World(const PhysicsModel& physics, const ArenaModel& arena,
             const photochromic::PhotochromicMaterial* floor)
    : physics_(physics), arena_(arena) {
  if (floor) {
    floor_field_ = std::make_unique<photochromic::PhotochromicField>(
        *floor, arena_.floor_x_min, arena_.floor_x_max, arena_.floor_y_min, arena_.floor_y_max,
        physics_.floor_cell_size);
    floor_field_->set_release(physics_.floor_white_fraction, physics_.floor_release_interval);
  }
  ensure_ode_ready();
  world_.reset(dWorldCreate());
  threading_.reset(dThreadingAllocateSelfThreadedImplementation());
  dWorldSetStepThreadingImplementation(
      world_.get(), dThreadingImplementationGetFunctions(threading_.get()), threading_.get());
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
  dSpaceSetCleanup(robot_space_.get(), 0);          // the proxies are owned by robot_bodies_
  sensor_space_.reset(dHashSpaceCreate(nullptr));
  dHashSpaceSetLevels(sensor_space_.get(), -6, -2);
  dSpaceSetCleanup(sensor_space_.get(), 0);  // robots own their geoms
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
    statics_.push_back(g);
    dGeomSetPosition(g, b.x, b.y, b.z);
    dMatrix3 r;
    dRFromAxisAndAngle(r, 0, 0, 1, b.yaw);
    dGeomSetRotation(g, r);
    dGeomSetData(g, &static_surface_);
  }
  for (const auto& c : arena_.cylinders) {
    dGeomID g = dCreateCylinder(static_space_.get(), c.radius, c.height);
    statics_.push_back(g);
    dGeomSetPosition(g, c.x, c.y, c.height / 2);
    dGeomSetData(g, &static_surface_);
  }
  for (dGeomID g : statics_) {
    dReal aabb[6];
    dGeomGetAABB(g, aabb);
    static_boxes_.push_back({aabb[0], aabb[1], aabb[2], aabb[3]});
  }
  ray_.reset(dCreateRay(nullptr, 1.0));
  dGeomRaySetClosestHit(ray_.get(), 1);
}

void World::add_robot_body(int robot, dBodyID body, double radius, double height,
                           const Eigen::Vector3d& offset, const Surface* surface) {
  if (robot >= static_cast<int>(robot_bodies_.size())) {
    robot_bodies_.resize(static_cast<std::size_t>(robot) + 1);
  }
  auto& rb = robot_bodies_[static_cast<std::size_t>(robot)];
  rb.body = body;
  rb.radius = radius;
  rb.height = height;
  rb.proxy.reset(dCreateCylinder(robot_space_.get(), radius + physics_.contact_margin,
                                 height + 2 * physics_.contact_margin));
  dGeomSetBody(rb.proxy.get(), body);
  dGeomSetOffsetPosition(rb.proxy.get(), offset.x(), offset.y(), offset.z());
  dGeomSetData(rb.proxy.get(), const_cast<Surface*>(surface));
}

World::~World() {
  // Contacts reference bodies: empty the group before the world (and its bodies) goes.
  if (contacts_) dJointGroupEmpty(contacts_.get());
  // Proxies belong to bodies of this world: destroy them while the world exists.
  robot_bodies_.clear();
  if (world_) dWorldSetStepThreadingImplementation(world_.get(), nullptr, nullptr);
}

void World::add_floor_geom(dGeomID geom) {
  floor_geoms_.push_back(geom);
  if (const Surface* s = surface_of(geom); s && s->drive) has_drive_ = true;
  dBodyID b = dGeomGetBody(geom);
  if (b && std::find(floor_bodies_.begin(), floor_bodies_.end(), b) == floor_bodies_.end()) {
    floor_bodies_.push_back(b);
  }
}

void World::warn(const std::string& what) {
  ++warnings_;
  if (warning_messages_.size() < 100) {
    warning_messages_.push_back("t=" + std::to_string(time_) + " s: " + what);
  }
}

namespace {

// The contact wheel model's drive (Surface::drive): friction direction 1 along the wheel's
// rolling direction, the body's x axis projected on the floor, with the tyre's surface moving
// at the wheel's rim speed, so the solver drives the chassis at that speed where the wheel
// touches the floor.
//
// A chassis on two wheels and two skids has more floor rows than degrees of freedom (four
// normals on three), and the two wheels' sideways rows are one and the same row (both read the
// chassis' sideways speed at the axle's height). ODE's Dantzig solver meets degenerate pivots
// in such sets ("LCP internal error, s <= 0") and then drops the sub-step's remaining contact
// forces, which threw robots over. Two bounds of the tyre's friction fail in different
// configurations (tests EpuckMotion.FullSpeedStarts...; docs/physics.md):
// - Coulomb (the default): along the rolling direction mu times the normal force of the same
//   solve (dContactApprox1_1); sideways a fixed mu times the wheel's static load
//   (Surface::side_grip), zero while the wheel is clear of the floor. (With both rows
//   proportional to the normal force the solver failed on a robot at rest.)
// - box: both rows bounded by mu times the static load.
// Of 336 runs of random FSMs in RENDEZVOUS POINT, Coulomb first needed a redo in 114 (about one
// sub-step in 3,000), box first in 16; but box first made 8 robots pushing into a pile 4.5
// times dearer (bench_physics: 47 against 10.5 us per robot-step), so Coulomb comes first.
// World::substep redoes a failed sub-step with the other bound. In both, a
// force-dependent slip of kTyreSideSlip m/s per newton (ODE's default CFM in single precision)
// regularises the sideways pair.
constexpr double kTyreSideSlip = 1e-5;
constexpr double kWheelTouch = 1e-5;  // m

void set_drive(dContact& c, const Surface* s, dBodyID body, bool touching, bool box) {
  if (!s || !s->drive || !body) return;
  const dReal* r = dBodyGetRotation(body);  // row-major 3x4: the x axis is (r[0], r[4], r[8])
  const double n = std::hypot(r[0], r[4]);
  if (!(n > 1e-6)) return;
  c.fdir1[0] = r[0] / n;
  c.fdir1[1] = r[4] / n;
  c.fdir1[2] = 0;
  c.surface.mode &= ~dContactApprox1;
  c.surface.mode |= dContactMu2 | dContactMotion1 | dContactFDir1 | dContactSlip2;
  if (!box) c.surface.mode |= dContactApprox1_1;
  c.surface.motion1 = s->drive_speed;
  // Coulomb's bound is the normal force's, zero until the wheel lands within the sub-step; the
  // fixed bounds are zero while it is clear of the floor.
  c.surface.mu = box ? (touching ? s->side_grip : 0.0) : s->friction;
  c.surface.mu2 = touching ? s->side_grip : 0.0;
  c.surface.slip2 = kTyreSideSlip;
  // ODE's second friction direction is normal x fdir1: the body's y axis (its left) on the
  // floor for the upward normal of a wheel's floor contact. Only a non-zero skid sets the mode,
  // so a robot without one is solved exactly as before.
  if (s->lateral_speed != 0) {
    c.surface.mode |= dContactMotion2;
    c.surface.motion2 = s->lateral_speed;
  }
}

}  // namespace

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
  // Only the floor contact of a driven wheel drives: geom a is the wheel (collide_pair passes
  // the floor second), its normal points up into it.
  if (geom.normal[2] > 0.5) set_drive(c, surface_of(a), dGeomGetBody(a), true, box_drive_);
  dJointID j = dJointCreateContact(world_.get(), contacts_.get(), &c);
  dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
  ++last_contacts_;
}

void World::add_speculative_contact(dBodyID b1, dBodyID b2, const Eigen::Vector3d& pos,
                                    const Eigen::Vector3d& normal, double depth,
                                    double friction, const Surface* drive) {
  dContact c{};
  for (int k = 0; k < 3; ++k) {
    c.geom.pos[k] = pos[k];
    c.geom.normal[k] = normal[k];
  }
  c.surface.mode = dContactSoftERP | dContactSoftCFM;
  if (friction > 0) {
    c.surface.mode |= dContactApprox1;
    c.surface.mu = friction;
  }
  c.surface.soft_erp = physics_.contact_erp;
  c.surface.soft_cfm = physics_.contact_cfm;
  if (depth >= 0) {
    c.geom.depth = depth;
  } else {
    // A gap: ODE's normal row then reads "separation speed >= motionN" (its error term is zero
    // for a non-positive depth), so the bodies may close at most the gap in this sub-step.
    c.geom.depth = 0;
    c.surface.mode |= dContactMotionN;
    c.surface.motionN = depth / physics_.substep;
  }
  // A wheel resting on the floor hovers or sinks by rounding (1e-10 m); one lifted by a tilt is
  // clear by millimetres. Within kWheelTouch it counts as on the floor for the box bound.
  set_drive(c, drive, b1, depth >= -kWheelTouch, box_drive_);
  dJointID j = dJointCreateContact(world_.get(), contacts_.get(), &c);
  dJointAttach(j, b1, b2);
  ++last_contacts_;
}

namespace {

// Vertical extent [lo, hi] of a (nearly) upright cylinder centred at c.
inline std::pair<double, double> z_range(const dReal* c, double height) {
  return {c[2] - height / 2, c[2] + height / 2};
}

// Where the axis of a body's cylinder (the body's z axis, through c) crosses height z. A tilted
// cylinder's horizontal section at z is then taken as the circle around that point: exact for
// an upright body, an ellipse of axis ratio cos(tilt) otherwise (1e-4 off at 1 degree).
inline Eigen::Vector2d axis_at(const dReal* c, dBodyID body, double z) {
  const dReal* r = dBodyGetRotation(body);
  const double uz = r[10];
  const double t = (z - c[2]) / uz;
  return {c[0] + r[2] * t, c[1] + r[6] * t};
}

}  // namespace

void World::robot_robot(int a, int b) {
  const auto& ra = robot_bodies_[static_cast<std::size_t>(a)];
  const auto& rb = robot_bodies_[static_cast<std::size_t>(b)];
  const dReal* ca = dGeomGetPosition(ra.proxy.get());
  const dReal* cb = dGeomGetPosition(rb.proxy.get());
  const auto [alo, ahi] = z_range(ca, ra.height);
  const auto [blo, bhi] = z_range(cb, rb.height);
  const double lo = std::max(alo, blo), hi = std::min(ahi, bhi);
  if (hi < lo) return;
  // A line contact along the common height, as two points at its ends: the horizontal
  // distance between the axes is linear in height, so the ends bound it. (One point is not
  // enough: a body struck at its top swings its bottom through the other.)
  for (double z : {lo, hi}) {
    const Eigen::Vector2d pa = axis_at(ca, ra.body, z), pb = axis_at(cb, rb.body, z);
    const Eigen::Vector2d d = pa - pb;
    const double dist = d.norm();
    const double depth = ra.radius + rb.radius - dist;
    if (depth < -physics_.contact_margin) continue;
    const Eigen::Vector2d n = dist > 1e-12 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d(1, 0);
    // Midway between the two surfaces along the line of centres.
    const Eigen::Vector2d p = pb + n * (rb.radius + (dist - ra.radius - rb.radius) / 2);
    add_speculative_contact(ra.body, rb.body, {p.x(), p.y(), z}, Eigen::Vector3d(n.x(), n.y(), 0),
                            depth, physics_.robot_robot_friction);
  }
}

namespace {

// Signed depth of a circle (centre c, radius) in an oriented rectangle (centre o, axes ex, ey,
// half sizes), with the outward normal and the touching point on the rectangle's boundary.
double circle_in_rectangle(const Eigen::Vector2d& c, double radius, const Eigen::Vector2d& o,
                           const Eigen::Vector2d& ex, const Eigen::Vector2d& ey,
                           const Eigen::Vector2d& half, Eigen::Vector2d* normal,
                           Eigen::Vector2d* point) {
  const Eigen::Vector2d rel = c - o;
  const Eigen::Vector2d local(rel.dot(ex), rel.dot(ey));
  const Eigen::Vector2d q = local.cwiseMax(-half).cwiseMin(half);
  Eigen::Vector2d n_local = Eigen::Vector2d::Zero();
  double depth;
  if (q == local) {
    // Centre inside: leave through the nearest face.
    const Eigen::Vector2d room = half - local.cwiseAbs();
    const int axis = room.x() < room.y() ? 0 : 1;
    n_local[axis] = local[axis] >= 0 ? 1 : -1;
    depth = radius + room[axis];
    Eigen::Vector2d face = local;
    face[axis] = n_local[axis] * half[axis];
    *point = o + face.x() * ex + face.y() * ey;
  } else {
    const Eigen::Vector2d delta = local - q;
    const double dist = delta.norm();
    n_local = delta / dist;
    depth = radius - dist;
    *point = o + q.x() * ex + q.y() * ey;
  }
  *normal = n_local.x() * ex + n_local.y() * ey;
  return depth;
}

}  // namespace

void World::robot_static(int robot, dGeomID other) {
  const auto& rb = robot_bodies_[static_cast<std::size_t>(robot)];
  const dReal* c = dGeomGetPosition(rb.proxy.get());
  const dReal* o = dGeomGetPosition(other);
  const auto [rlo, rhi] = z_range(c, rb.height);
  const int cls = dGeomGetClass(other);
  double olo = 0, ohi = 0;
  dVector3 len{};
  dReal cyl_radius = 0;
  if (cls == dBoxClass) {
    dGeomBoxGetLengths(other, len);
    olo = o[2] - len[2] / 2;
    ohi = o[2] + len[2] / 2;
  } else if (cls == dCylinderClass) {
    dReal length = 0;
    dGeomCylinderGetParams(other, &cyl_radius, &length);
    olo = o[2] - length / 2;
    ohi = o[2] + length / 2;
  } else {
    return;
  }
  const double lo = std::max(rlo, olo), hi = std::min(rhi, ohi);
  if (hi < lo) return;
  // A line contact as two points at the ends of the common height, as in robot_robot().
  for (double z : {lo, hi}) {
    const Eigen::Vector2d axis = axis_at(c, rb.body, z);
    Eigen::Vector2d n, p;
    double depth;
    if (cls == dBoxClass) {
      const dReal* r = dGeomGetRotation(other);  // 3x4 row-major; boxes only turn about z
      depth = circle_in_rectangle(axis, rb.radius, {o[0], o[1]}, {r[0], r[4]}, {r[1], r[5]},
                                  {len[0] / 2, len[1] / 2}, &n, &p);
    } else {
      const Eigen::Vector2d d = axis - Eigen::Vector2d(o[0], o[1]);
      const double dist = d.norm();
      n = dist > 1e-12 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d(1, 0);
      depth = rb.radius + cyl_radius - dist;
      p = Eigen::Vector2d(o[0], o[1]) + n * cyl_radius;
    }
    if (depth < -physics_.contact_margin) continue;
    add_speculative_contact(rb.body, nullptr, {p.x(), p.y(), z}, Eigen::Vector3d(n.x(), n.y(), 0),
                            depth, physics_.robot_wall_friction);
  }
}

void World::collide_pair(dGeomID a, dGeomID b) {
  dBodyID ba = dGeomGetBody(a);
  dBodyID bb = dGeomGetBody(b);
  if (ba == bb) return;  // two static geoms, or parts of one body
  const Surface* sa = surface_of(a);
  const Surface* sb = surface_of(b);
  if (sa && sb && sa->robot >= 0 && sa->robot == sb->robot) return;  // parts of one robot
  if (sa && sa->proxy) {
    if (sb && sb->proxy) return robot_robot(sa->robot, sb->robot);
    return robot_static(sa->robot, b);
  }
  if (sb && sb->proxy) return robot_static(sb->robot, a);
  constexpr int kMaxContacts = 4;
  dContactGeom contacts[kMaxContacts];
  const int n = dCollide(a, b, kMaxContacts, contacts, sizeof(dContactGeom));
  if (n <= 0) return;
  const double friction = std::min(sa ? sa->friction : 0.0, sb ? sb->friction : 0.0);
  for (int i = 0; i < n; ++i) add_contact(a, b, contacts[i], friction);
}

void World::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<World*>(data)->collide_pair(a, b);
}

void World::generate_contacts(bool floor_gaps) {
  last_contacts_ = 0;
  for (dGeomID g : floor_geoms_) {
    if (physics_.floor_margin > 0 && dGeomGetClass(g) == dSphereClass) {
      // Speculative, like the robot bodies' contacts: from floor_margin above the floor on, the
      // wheel or skid may close only the gap in this sub-step. With contacts only on touching,
      // a skid sank up to v h into the floor at each landing and was popped out by the error
      // correction: a robot driving with wheel noise rocked between its skids by up to 5.5
      // degrees at 50 ms sub-steps (0.57 at 20 ms). With the margin it settles on a skid at
      // 0.38 degrees, their catch angle, as at 5 ms (docs/physics.md).
      const dReal* c = dGeomGetPosition(g);
      const double gap = c[2] - dGeomSphereGetRadius(g);
      if (gap < physics_.floor_margin && (floor_gaps || gap <= 0)) {
        const Surface* s = surface_of(g);
        const double friction = std::min(s ? s->friction : 0.0, floor_surface_.friction);
        add_speculative_contact(dGeomGetBody(g), nullptr, Eigen::Vector3d(c[0], c[1], 0),
                                Eigen::Vector3d(0, 0, 1), -gap, friction, s);
      }
      continue;
    }
    collide_pair(g, floor_plane_.get());
  }
  dSpaceCollide(robot_space_.get(), this, &World::near_callback);
  // Robots against the arena: a plain sweep over the static bounding boxes, cheaper than ODE's
  // space-against-space test for the tens of wall blocks of an arena (measured: bench_physics).
  for (std::size_t i = 0; i < robot_bodies_.size(); ++i) {
    const auto& rb = robot_bodies_[i];
    if (!rb.proxy) continue;
    dReal a[6];
    dGeomGetAABB(rb.proxy.get(), a);
    for (std::size_t k = 0; k < statics_.size(); ++k) {
      const auto& b = static_boxes_[k];
      if (a[0] <= b[1] && a[1] >= b[0] && a[2] <= b[3] && a[3] >= b[2]) {
        robot_static(static_cast<int>(i), statics_[k]);
      }
    }
  }
}

void World::solver_message(int num, const char* text) {
  attempt_messages_.push_back("ODE message " + std::to_string(num) + ": " + text);
}

bool World::step_solver() {
  attempt_messages_.clear();
  stepping = this;
  const int ok = physics_.solver == Solver::kStep
                     ? dWorldStep(world_.get(), physics_.substep)
                     : dWorldQuickStep(world_.get(), physics_.substep);
  stepping = nullptr;
  if (!ok) warn("ODE step failed (out of memory)");
  dJointGroupEmpty(contacts_.get());
  return attempt_messages_.empty();
}

void World::substep() {
  // The moving bodies' state before the step, to redo it if the solver fails (set_drive).
  saved_.resize(floor_bodies_.size());
  for (std::size_t i = 0; i < floor_bodies_.size(); ++i) {
    const dBodyID b = floor_bodies_[i];
    BodyState& st = saved_[i];
    std::copy_n(dBodyGetPosition(b), 3, st.position.begin());
    std::copy_n(dBodyGetQuaternion(b), 4, st.quaternion.begin());
    std::copy_n(dBodyGetLinearVel(b), 3, st.linear.begin());
    std::copy_n(dBodyGetAngularVel(b), 3, st.angular.begin());
  }
  generate_contacts(true);
  bool ok = step_solver();
  // A failed solve is redone from the saved state, first with the driven wheels' box bound,
  // then with the Coulomb bound again but without the floor rows of wheels and skids still
  // clear of the floor, which make the degenerate sets (at worst a skid landing in that one
  // sub-step sinks in by its descent). Every robot of the world is redone alike: the solver
  // does not say which island failed. Only the messages of the last attempt are warnings.
  for (int attempt = 1; !ok && has_drive_ && attempt <= 2; ++attempt) {
    for (std::size_t i = 0; i < floor_bodies_.size(); ++i) {
      const dBodyID b = floor_bodies_[i];
      const BodyState& st = saved_[i];
      dBodySetPosition(b, st.position[0], st.position[1], st.position[2]);
      dBodySetQuaternion(b, st.quaternion.data());
      dBodySetLinearVel(b, st.linear[0], st.linear[1], st.linear[2]);
      dBodySetAngularVel(b, st.angular[0], st.angular[1], st.angular[2]);
    }
    ++redone_substeps_;
    box_drive_ = attempt == 1;
    generate_contacts(attempt != 2);
    box_drive_ = false;
    ok = step_solver();
  }
  for (const auto& m : attempt_messages_) warn(m);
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

double World::coloured_fraction(const Eigen::Vector2d& p, double t) const {
  if (!floor_field_) return 0.0;
  const auto cell = floor_field_->cell_at(p);
  return cell ? floor_field_->coloured_fraction(*cell, t) : 0.0;
}

Eigen::Vector3d World::floor_rgb(const Eigen::Vector2d& p, double t) const {
  const double grey = arena_.reflectance_at(p);
  if (!floor_field_) return Eigen::Vector3d::Constant(grey);
  return grey * photochromic::reflectance(floor_field_->material(), coloured_fraction(p, t));
}

bool World::anything_within(int robot, double reach) const {
  const auto& rb = robot_bodies_[static_cast<std::size_t>(robot)];
  const dReal* c = dGeomGetPosition(rb.proxy.get());
  const double r = rb.radius + reach;
  for (const auto& b : static_boxes_) {
    if (c[0] - r <= b[1] && c[0] + r >= b[0] && c[1] - r <= b[3] && c[1] + r >= b[2]) return true;
  }
  for (std::size_t i = 0; i < robot_bodies_.size(); ++i) {
    if (static_cast<int>(i) == robot || !robot_bodies_[i].proxy) continue;
    const dReal* o = dGeomGetPosition(robot_bodies_[i].proxy.get());
    const double lim = r + robot_bodies_[i].radius;
    if ((c[0] - o[0]) * (c[0] - o[0]) + (c[1] - o[1]) * (c[1] - o[1]) <= lim * lim) return true;
  }
  return false;
}

double World::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double length,
                       int self) const {
  dGeomID ray = ray_.get();
  dGeomRaySetLength(ray, length);
  dGeomRaySet(ray, origin.x(), origin.y(), origin.z(), dir.x(), dir.y(), dir.z());
  RayQuery q{self, length};
  dSpaceCollide2(ray, reinterpret_cast<dGeomID>(static_space_.get()), &q, &ray_callback);
  dSpaceCollide2(ray, reinterpret_cast<dGeomID>(sensor_space_.get()), &q, &ray_callback);
  return q.best;
}

}  // namespace habanero::world
