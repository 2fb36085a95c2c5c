// Sim: sleeping grains (-sleep_velocity, docs/contact-cost.md). A grain that has
// been calm for -sleep_steps steps in a row -- slower than V, spinning slower
// than V over its bounding radius, its net force and torque under -sleep_force
// of its weight (and that times the radius) -- is frozen: the integrator leaves
// it exactly as it is, and a pair of two frozen bodies keeps the force it had
// at their frozen state instead of being recomputed. It wakes as soon as its
// net force or torque passes twice the threshold (a grain lands on it, a
// neighbour leaves, a wall goes), or when a driver sets its velocity. The kept
// forces of frozen pairs are the pair pipeline's (Interactions::UseFrozen).
#include <reef/private/simimpl.hpp>

#include <cmath>

namespace reef {

// After the forces of a step, before its velocities: counts the calm steps of
// each owned grain, freezes those that reach -sleep_steps (velocities to zero:
// the only change sleeping makes to a grain's state) and wakes those whose net
// force has changed. The decision uses the grain's own state alone, so it is the
// same on any number of ranks.
PetscErrorCode SimImpl::UpdateSleep()
{
  PetscFunctionBegin;
  const double g = std::sqrt(gravity_[0] * gravity_[0] + gravity_[1] * gravity_[1] + gravity_[2] * gravity_[2]);
  const double V2 = sleep_velocity_ * sleep_velocity_;
  for (PetscInt i = 0; i < n_owned_; ++i) {
    PetscInt &calm = fl_.calm[i];
    if (fl_.flags[i] & PARTICLE_FIXED) { // prescribed velocities: never frozen
      calm = 0;
      continue;
    }
    const double *v = fl_.v + 3 * i, *w = fl_.w + 3 * i, *f = fl_.f + 3 * i, *t = fl_.t + 3 * i;
    const double  r = bradius_[i], W = sleep_force_ * mass_[i] * g;
    const double  F2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2], T2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    if (calm >= sleep_steps_) { // asleep: wakes when its net force changes
      if (F2 > 4 * W * W || T2 > 4 * W * W * r * r) calm = 0;
      else ++calm;
      continue;
    }
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2], w2 = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * r * r;
    if (v2 < V2 && w2 < V2 && F2 < W * W && T2 < W * W * r * r) ++calm;
    else calm = 0;
    if (calm >= sleep_steps_)
      for (int k = 0; k < 3; ++k) fl_.v[3 * i + k] = 0, fl_.w[3 * i + k] = 0;
  }
  PetscFunctionReturn(0);
}

} // namespace reef
