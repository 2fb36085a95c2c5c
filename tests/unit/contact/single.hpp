// One grain on a floor plane, run through Sim: the harness of the rest and
// friction tests (a cube set down, on an incline, sliding; a rolling sphere).
#pragma once

#include <reef/private/rigid.hpp>
#include <reef/reef.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace reeftest {

using Opts = std::vector<std::pair<std::string, std::string>>;

struct Single {
  Opts   shape, law;             // -shape_* and -contact_* options
  double gravity[3] = {0, 0, -9.81};
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1};
  double dt = 1e-5, t_final = 0.3, density = 2780;
  double gap = -1;               // >= 0: x[2] puts the lowest surface node this far above the floor (unrotated grain)
  Opts   extra;                  // anything else (integrator, ...)
};

struct Sample {
  double t, x[3], v[3], w[3], q[4], ke;
};

// Runs the scene; calls `each` every `every` steps (and at the end) with the
// particle's state. Returns a PETSc error code.
struct Info {
  double bottom = 0; // distance from the centroid to the lowest surface node (m)
  double mass   = 0; // kg
};
inline PetscErrorCode RunSingle(const Single &s, PetscInt every, std::vector<Sample> &out, Info *info = nullptr)
{
  using namespace reef;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  auto set = [](const std::string &k, const std::string &v) { return PetscOptionsSetValue(NULL, k.c_str(), v.c_str()); };
  for (auto &o : s.shape) PetscCall(set(o.first, o.second));
  for (auto &o : s.law) PetscCall(set(o.first, o.second));
  for (auto &o : s.extra) PetscCall(set(o.first, o.second));
  char buf[256];
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "%.17g,%.17g,%.17g", s.gravity[0], s.gravity[1], s.gravity[2]));
  PetscCall(set("-gravity", buf));
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "%.17g", s.dt));
  PetscCall(set("-dt", buf));
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "%.17g", s.t_final));
  PetscCall(set("-t_final", buf));
  PetscCall(PetscSNPrintf(buf, sizeof(buf), "%.17g", s.density));
  PetscCall(set("-material_density", buf));
  PetscCall(set("-wall_type", "plane"));
  PetscCall(set("-wall_plane_point", "0,0,0"));
  PetscCall(set("-wall_plane_normal", "0,0,1"));
  PetscCall(set("-domain_lo", "-1,-1,-0.1"));
  PetscCall(set("-domain_hi", "1,1,1"));
  PetscCall(set("-dt_quiet", "1"));
  Sim sim(PETSC_COMM_WORLD);
  PetscCall(sim.SetFromOptions());
  PetscCall(sim.AddShapeFromOptions(NULL, NULL));
  const ShapeTemplate &t = sim.Shapes()[0];
  double zmin = -t.bounding_radius; // spheres: the analytic surface
  if (t.kind != ShapeKind::Sphere && t.nodes.size()) zmin = *std::min_element(t.nodes.z.begin(), t.nodes.z.end());
  if (info) info->bottom = -zmin, info->mass = s.density * t.volume;
  std::vector<ParticleRecord> parts(1);
  for (int k = 0; k < 3; ++k) parts[0].x[k] = s.x[k], parts[0].v[k] = s.v[k], parts[0].w[k] = s.w[k];
  if (s.gap >= 0) parts[0].x[2] = -zmin + s.gap;
  for (int k = 0; k < 4; ++k) parts[0].q[k] = s.q[k];
  PetscCall(sim.AddParticles(parts));
  PetscCall(sim.SetUp());
  const PetscInt n = sim.StepsToRun();
  out.clear();
  auto record = [&]() -> PetscErrorCode {
    std::vector<ParticleRecord> p;
    SimStats                    st;
    PetscFunctionBeginUser;
    PetscCall(sim.Gather(p));
    PetscCall(sim.Stats(&st));
    Sample sm;
    sm.t = sim.Time(), sm.ke = st.kinetic;
    for (int k = 0; k < 3; ++k) sm.x[k] = p[0].x[k], sm.v[k] = p[0].v[k], sm.w[k] = p[0].w[k];
    for (int k = 0; k < 4; ++k) sm.q[k] = p[0].q[k];
    out.push_back(sm);
    PetscFunctionReturn(0);
  };
  PetscCall(record());
  for (PetscInt k = 0; k < n; ++k) {
    PetscCall(sim.Step());
    if ((k + 1) % every == 0 || k + 1 == n) PetscCall(record());
  }
  PetscCall(PetscOptionsClear(NULL));
  PetscFunctionReturn(0);
}

// Angle (rad) between the body's orientation and its initial one.
inline double TurnAngle(const double q0[4], const double q[4])
{
  const double d = std::fabs(q0[0] * q[0] + q0[1] * q[1] + q0[2] * q[2] + q0[3] * q[3]);
  return 2 * std::acos(std::min(1.0, d));
}
inline double Norm3(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

} // namespace reeftest
