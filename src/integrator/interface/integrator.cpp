// Integrator registry, local damping and the free-rotation splitting.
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

// q <- q * rotation about body axis `ax` by angle th; pi <- R_ax(th)^T pi.
static inline void AxisFlow(int ax, double th, double pi[3], double q[4])
{
  const double c = std::cos(th), s = std::sin(th);
  const int    a = (ax + 1) % 3, b = (ax + 2) % 3;
  const double pa = pi[a], pb = pi[b];
  pi[a] = c * pa + s * pb;
  pi[b] = -s * pa + c * pb;
  double r[3] = {0, 0, 0};
  r[ax]          = std::sin(0.5 * th);
  const double rw = std::cos(0.5 * th);
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // (q x r): w = qw rw - qv.rv, v = qw rv + rw qv + qv x rv
  q[0] = w * r[0] + rw * x + (y * r[2] - z * r[1]);
  q[1] = w * r[1] + rw * y + (z * r[0] - x * r[2]);
  q[2] = w * r[2] + rw * z + (x * r[1] - y * r[0]);
  q[3] = w * rw - (x * r[0] + y * r[1] + z * r[2]);
}

void FreeRotate(const double I[3], double pi[3], double q[4], double dt)
{
  AxisFlow(0, 0.5 * dt * pi[0] / I[0], pi, q);
  AxisFlow(1, 0.5 * dt * pi[1] / I[1], pi, q);
  AxisFlow(2, dt * pi[2] / I[2], pi, q);
  AxisFlow(1, 0.5 * dt * pi[1] / I[1], pi, q);
  AxisFlow(0, 0.5 * dt * pi[0] / I[0], pi, q);
  const double nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] /= nq;
}

} // namespace reef
