// Integrator "verlet": velocity Verlet for translation; for rotation, half
// kicks of the body angular momentum with the torque and an exact-momentum
// free rotation in between (Dullweber-Leimkuhler-McLachlan splitting), so
// that torque-free asymmetric bodies keep energy and angular momentum.
#include <reef/integrator.hpp>
#include <reef/private/rigid.hpp>

namespace reef {
namespace {

class IntegratorVerlet : public Integrator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Velocity Verlet options");
    PetscCall(LocalDampingOption(PetscOptionsObject));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Integrator verlet: local damping %g\n", local_damping_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Predict(ParticleArrays &p, double dt, bool rotate) const override
  {
    PetscFunctionBegin;
    for (PetscInt i = 0; i < p.n; ++i) {
      if (p.frozen && p.frozen[i]) continue;
      double *x = p.x + 3 * i, *v = p.v + 3 * i, *w = p.w + 3 * i, *q = p.q + 4 * i;
      const double m = p.mass[i];
      if (m > 0) // mass 0 marks a particle whose velocities are prescribed
        for (int k = 0; k < 3; ++k) v[k] += 0.5 * dt * p.f[3 * i + k] / m;
      for (int k = 0; k < 3; ++k) x[k] += dt * v[k];
      if (!rotate) continue;
      const double *I = p.inertia + 3 * i;
      if (p.round && p.round[i]) {
        if (m > 0)
          for (int k = 0; k < 3; ++k) w[k] += 0.5 * dt * p.t[3 * i + k] / I[0];
        continue;
      }
      if (!(m > 0)) {
        QuatRotateWorld(q, w, dt);
        continue;
      }
      double        R[9], pi[3], tb[3];
      QuatToMatrix(q, R);
      MatTVec(R, w, pi);
      MatTVec(R, p.t + 3 * i, tb);
      for (int k = 0; k < 3; ++k) pi[k] = I[k] * pi[k] + 0.5 * dt * tb[k];
      FreeRotate(I, pi, q, dt);
      QuatToMatrix(q, R);
      const double wb[3] = {pi[0] / I[0], pi[1] / I[1], pi[2] / I[2]};
      MatVec(R, wb, w);
    }
    PetscFunctionReturn(0);
  }
  PetscErrorCode Correct(ParticleArrays &p, double dt, bool rotate) const override
  {
    PetscFunctionBegin;
    for (PetscInt i = 0; i < p.n; ++i) {
      const double m = p.mass[i];
      if (!(m > 0) || (p.frozen && p.frozen[i])) continue;
      double *v = p.v + 3 * i, *w = p.w + 3 * i;
      for (int k = 0; k < 3; ++k) v[k] += 0.5 * dt * p.f[3 * i + k] / m;
      if (!rotate) continue;
      const double *I = p.inertia + 3 * i;
      if (p.round && p.round[i]) {
        for (int k = 0; k < 3; ++k) w[k] += 0.5 * dt * p.t[3 * i + k] / I[0];
        continue;
      }
      double R[9], pi[3], tb[3];
      QuatToMatrix(p.q + 4 * i, R);
      MatTVec(R, w, pi);
      MatTVec(R, p.t + 3 * i, tb);
      const double wb[3] = {pi[0] + 0.5 * dt * tb[0] / I[0], pi[1] + 0.5 * dt * tb[1] / I[1], pi[2] + 0.5 * dt * tb[2] / I[2]};
      MatVec(R, wb, w);
    }
    PetscFunctionReturn(0);
  }
};

} // namespace

PetscErrorCode IntegratorCreate_Verlet(std::unique_ptr<Integrator> *integ)
{
  PetscFunctionBegin;
  PetscCallCXX(*integ = std::make_unique<IntegratorVerlet>());
  PetscFunctionReturn(0);
}

} // namespace reef
