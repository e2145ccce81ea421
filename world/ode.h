#pragma once
// RAII around the parts of ODE's C API that Habanero owns.
#include <ode/ode.h>

#include <memory>

namespace habanero::world {

/// Initialises ODE once per process and its per-thread data once per thread; call before any
/// ODE object is created on a thread. dInitODE2/dAllocateODEDataForThread are idempotent here.
void ensure_ode_ready();

struct WorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct SpaceDeleter {
  void operator()(dxSpace* s) const { dSpaceDestroy(s); }
};
struct JointGroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};
struct GeomDeleter {
  void operator()(dxGeom* g) const { dGeomDestroy(g); }
};

struct ThreadingDeleter {
  void operator()(dxThreadingImplementation* t) const { dThreadingFreeImplementation(t); }
};

using OdeThreading = std::unique_ptr<dxThreadingImplementation, ThreadingDeleter>;
using OdeWorld = std::unique_ptr<dxWorld, WorldDeleter>;
using OdeSpace = std::unique_ptr<dxSpace, SpaceDeleter>;
using OdeJointGroup = std::unique_ptr<dxJointGroup, JointGroupDeleter>;
using OdeGeom = std::unique_ptr<dxGeom, GeomDeleter>;

}  // namespace habanero::world
