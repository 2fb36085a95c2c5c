// Integrator registry and local damping.
#include <reef/integrator.hpp>

#include <cmath>

namespace reef {

static Registry IntegratorList;

PetscErrorCode IntegratorRegister(const char name[], IntegratorCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(IntegratorList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode IntegratorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Integrator> *integ)
{ return ObjectCreate(comm, prefix, "-integrator_type", INTEGRATOR_VERLET, "Time integrator", IntegratorList, integ); }

PetscErrorCode IntegratorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Integrator> *integ)
{ return ObjectCreateType(comm, prefix, "-integrator_type", deftype, "Time integrator", IntegratorList, integ); }

PetscErrorCode IntegratorSetFromOptions(Integrator &integ)
{ return ObjectSetFromOptions(integ, "Time integrator"); }

PetscErrorCode Integrator::LocalDampingOption(PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBegin;
  PetscCall(PetscOptionsReal("-integrator_local_damping", "Cundall's non-viscous local damping coefficient (0 <= alpha < 1)", "Integrator", local_damping_, &local_damping_, NULL));
  PetscCheck(local_damping_ >= 0 && local_damping_ < 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sintegrator_local_damping must be in [0, 1), got %g", prefix_.c_str(), local_damping_);
  PetscFunctionReturn(0);
}

void Integrator::DampForces(ParticleArrays &p) const
{
  const double a = local_damping_;
  if (a <= 0) return;
  for (PetscInt i = 0; i < 3 * p.n; ++i) {
    if (p.frozen && p.frozen[i / 3]) continue;
    p.f[i] -= a * std::fabs(p.f[i]) * (p.v[i] > 0 ? 1.0 : (p.v[i] < 0 ? -1.0 : 0.0));
    p.t[i] -= a * std::fabs(p.t[i]) * (p.w[i] > 0 ? 1.0 : (p.w[i] < 0 ? -1.0 : 0.0));
  }
}

} // namespace reef
