// Integrator "euler": explicit (forward) Euler with Euler's rigid-body
// equations in the body frame. First order; a reference for convergence studies.
#include <reef/integrator.hpp>
#include <reef/private/rigid.hpp>

namespace reef {
namespace {

class IntegratorEuler : public Integrator {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Forward Euler options");
    PetscCall(LocalDampingOption(PetscOptionsObject));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Integrator euler (first order): local damping %g\n", local_damping_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Predict(ParticleArrays &p, double dt, bool rotate) const override
  {
    PetscFunctionBegin;
    for (PetscInt i = 0; i < p.n; ++i) {
      if (p.frozen && p.frozen[i]) continue;
      double *x = p.x + 3 * i, *v = p.v + 3 * i, *w = p.w + 3 * i, *q = p.q + 4 * i;
      const double m = p.mass[i];
      for (int k = 0; k < 3; ++k) x[k] += dt * v[k];
      if (m > 0)
        for (int k = 0; k < 3; ++k) v[k] += dt * p.f[3 * i + k] / m;
      if (!rotate) continue;
      if (p.round && p.round[i]) {
        if (m > 0)
          for (int k = 0; k < 3; ++k) w[k] += dt * p.t[3 * i + k] / p.inertia[3 * i];
        continue;
      }
      const double w0[3] = {w[0], w[1], w[2]};
      if (m > 0) {
        const double *I = p.inertia + 3 * i;
        double        R[9], wb[3], tb[3];
        QuatToMatrix(q, R);
        MatTVec(R, w, wb);
        MatTVec(R, p.t + 3 * i, tb);
        const double L[3] = {I[0] * wb[0], I[1] * wb[1], I[2] * wb[2]};
        const double g[3] = {wb[1] * L[2] - wb[2] * L[1], wb[2] * L[0] - wb[0] * L[2], wb[0] * L[1] - wb[1] * L[0]};
        for (int k = 0; k < 3; ++k) wb[k] += dt * (tb[k] - g[k]) / I[k];
        MatVec(R, wb, w);
      }
      QuatRotateWorld(q, w0, dt);
    }
    PetscFunctionReturn(0);
  }
  PetscErrorCode Correct(ParticleArrays &, double, bool) const override { return 0; }
};

} // namespace

PetscErrorCode IntegratorCreate_Euler(std::unique_ptr<Integrator> *integ)
{
  PetscFunctionBegin;
  PetscCallCXX(*integ = std::make_unique<IntegratorEuler>());
  PetscFunctionReturn(0);
}

} // namespace reef
