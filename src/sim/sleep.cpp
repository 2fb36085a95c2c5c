// SimSleep: sleeping grains (-sleep_velocity, docs/contact-cost.md). A grain that has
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

PetscErrorCode SimSleep::SetFromOptions(MPI_Comm comm)
{
  PetscBool set;
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Sleeping grains", "Sim");
  PetscCall(PetscOptionsReal("-sleep_velocity", "Grains slower than this (m/s, spin times bounding radius too) and in equilibrium for -sleep_steps steps are frozen until their net force changes; 0: off", "Sim",
                             velocity_, &velocity_, &set));
  PetscCheck(velocity_ >= 0 && std::isfinite(velocity_), comm, PETSC_ERR_ARG_OUTOFRANGE, "-sleep_velocity must be a speed >= 0 m/s (0: no sleeping), got %g", velocity_);
  PetscCall(PetscOptionsReal("-sleep_force", "Equilibrium for sleeping: net force under this fraction of the weight (torque: times the bounding radius); it wakes above twice that", "Sim", force_,
                             &force_, NULL));
  PetscCheck(force_ > 0 && std::isfinite(force_), comm, PETSC_ERR_ARG_OUTOFRANGE, "-sleep_force must be a positive fraction of the weight, got %g", force_);
  PetscCall(PetscOptionsBoundedInt("-sleep_steps", "Steps in a row at rest before a grain falls asleep", "Sim", steps_, &steps_, NULL, 2));
  PetscCall(PetscOptionsBool("-sleep_cache", "Keep the forces of pairs of two sleeping grains instead of recomputing them (off: a check of the cache)", "Sim", cache_, &cache_, NULL));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

// After the forces of a step, before its velocities: counts the calm steps of
// each owned grain, freezes those that reach -sleep_steps (velocities to zero:
// the only change sleeping makes to a grain's state) and wakes those whose net
// force has changed. The decision uses the grain's own state alone, so it is the
// same on any number of ranks.
void SimSleep::Update(PetscInt n, double g, const PetscInt *flags, const double *mass, const double *bradius, const double *f3, const double *t3, PetscInt *calms, double *v3, double *w3) const
{
  const double V2 = velocity_ * velocity_;
  for (PetscInt i = 0; i < n; ++i) {
    PetscInt &calm = calms[i];
    if (flags[i] & PARTICLE_FIXED) { // prescribed velocities: never frozen
      calm = 0;
      continue;
    }
    const double *v = v3 + 3 * i, *w = w3 + 3 * i, *f = f3 + 3 * i, *t = t3 + 3 * i;
    const double  r = bradius[i], W = force_ * mass[i] * g;
    const double  F2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2], T2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    if (calm >= steps_) { // asleep: wakes when its net force changes
      if (F2 > 4 * W * W || T2 > 4 * W * W * r * r) calm = 0;
      else ++calm;
      continue;
    }
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2], w2 = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * r * r;
    if (v2 < V2 && w2 < V2 && F2 < W * W && T2 < W * W * r * r) ++calm;
    else calm = 0;
    if (calm >= steps_)
      for (int k = 0; k < 3; ++k) v3[3 * i + k] = 0, w3[3 * i + k] = 0;
  }
}

const unsigned char *SimSleep::Frozen(PetscInt n, const PetscInt *calm)
{
  frozen_.resize(n);
  for (PetscInt i = 0; i < n; ++i) frozen_[i] = Asleep(calm[i]);
  return frozen_.data();
}

PetscErrorCode SimSleep::View(PetscViewer v, double pairs_skipped) const
{
  PetscFunctionBegin;
  if (On())
    PetscCall(PetscViewerASCIIPrintf(v, "sleeping grains: calm for %" PetscInt_FMT " steps under %g m/s and %g of the weight; %.0f pair evaluations saved so far%s\n", steps_, velocity_, force_,
                                     pairs_skipped, cache_ ? "" : " (-sleep_cache 0: frozen pairs recomputed)"));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::UpdateSleep()
{
  PetscFunctionBegin;
  const double g = std::sqrt(gravity_[0] * gravity_[0] + gravity_[1] * gravity_[1] + gravity_[2] * gravity_[2]);
  sleep_.Update(n_owned_, g, fl_.flags, mass_.data(), bradius_.data(), fl_.f, fl_.t, fl_.calm, fl_.v, fl_.w);
  PetscFunctionReturn(0);
}

} // namespace reef
