// Time integration: a torque-free asymmetric rigid body keeps its energy and
// its angular momentum (Euler's equations in the body frame), and a harmonic
// contact has bounded energy error of order (omega dt)^2 with velocity Verlet.
#include <gtest/gtest.h>
#include <reef/integrator.hpp>
#include <reef/private/rigid.hpp>

#include <cmath>

using namespace reef;

namespace {

void Invariants(const double I[3], const double q[4], const double w[3], double *E, double L[3])
{
  double R[9], wb[3], pb[3];
  QuatToMatrix(q, R);
  MatTVec(R, w, wb);
  for (int k = 0; k < 3; ++k) pb[k] = I[k] * wb[k];
  *E = 0.5 * (pb[0] * wb[0] + pb[1] * wb[1] + pb[2] * wb[2]);
  MatVec(R, pb, L);
}

} // namespace

TEST(Integrator, TorqueFreeAsymmetricBodyConservesEnergyAndMomentum)
{
  std::unique_ptr<Integrator> in;
  PetscOptionsClear(NULL);
  ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
  // Spin near the unstable intermediate axis: the hardest case (Dzhanibekov flips).
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0.05, 10.0, 0.05}, q[4] = {0, 0, 0, 1}, f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
  const double m = 1, I[3] = {1.0, 2.0, 3.0};
  ParticleArrays a;
  a.n = 1, a.x = x, a.v = v, a.w = w, a.q = q, a.f = f, a.t = t, a.mass = &m, a.inertia = I;
  double E0, L0[3];
  Invariants(I, q, w, &E0, L0);
  const double dt = 1e-3;
  double       maxdE = 0, maxdL = 0, minwy = 1e300;
  for (int s = 0; s < 100000; ++s) {
    ASSERT_EQ(in->Predict(a, dt, true), 0);
    ASSERT_EQ(in->Correct(a, dt, true), 0);
    double E, L[3];
    Invariants(I, q, w, &E, L);
    maxdE = std::max(maxdE, std::fabs(E - E0) / E0);
    maxdL = std::max(maxdL, std::sqrt(std::pow(L[0] - L0[0], 2) + std::pow(L[1] - L0[1], 2) + std::pow(L[2] - L0[2], 2)) / std::sqrt(L0[0] * L0[0] + L0[1] * L0[1] + L0[2] * L0[2]));
    double R[9], wb[3];
    QuatToMatrix(q, R);
    MatTVec(R, w, wb);
    minwy = std::min(minwy, wb[1]);
  }
  EXPECT_LT(maxdE, 1e-3);  // no drift, bounded splitting error
  EXPECT_LT(maxdL, 1e-10); // the splitting conserves L exactly (to round-off)
  EXPECT_LT(minwy, 0.0);   // the body did flip about its intermediate axis: the dynamics is resolved, not frozen
}

TEST(Integrator, VerletHarmonicEnergyErrorIsBounded)
{
  std::unique_ptr<Integrator> in;
  PetscOptionsClear(NULL);
  ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
  const double k = 1e4, m = 0.5, omega = std::sqrt(k / m), dt = 0.05 / omega;
  double x[3] = {1e-3, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, f[3] = {-k * 1e-3, 0, 0}, t[3] = {0, 0, 0};
  const double I[3] = {1, 1, 1};
  ParticleArrays a;
  a.n = 1, a.x = x, a.v = v, a.w = w, a.q = q, a.f = f, a.t = t, a.mass = &m, a.inertia = I;
  const double E0 = 0.5 * k * x[0] * x[0];
  double       maxerr = 0, lateerr = 0;
  for (int s = 0; s < 200000; ++s) {
    ASSERT_EQ(in->Predict(a, dt, false), 0);
    f[0] = -k * x[0];
    ASSERT_EQ(in->Correct(a, dt, false), 0);
    const double e = std::fabs(0.5 * m * v[0] * v[0] + 0.5 * k * x[0] * x[0] - E0) / E0;
    maxerr         = std::max(maxerr, e);
    if (s > 190000) lateerr = std::max(lateerr, e);
  }
  const double bound = std::pow(omega * dt, 2) / 4; // amplitude of the shadow-energy oscillation
  EXPECT_LT(maxerr, 1.05 * bound);
  EXPECT_GT(maxerr, 0.5 * bound);       // the error is the expected second-order one, not zero by accident
  EXPECT_LT(lateerr, 1.05 * bound);     // and it does not grow
}

TEST(Integrator, LocalDampingOpposesMotion)
{
  std::unique_ptr<Integrator> in;
  PetscOptionsClear(NULL);
  PetscOptionsSetValue(NULL, "-integrator_local_damping", "0.3");
  ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
  double x[3] = {0, 0, 0}, v[3] = {1, -1, 0}, w[3] = {0, 0, 2}, q[4] = {0, 0, 0, 1}, f[3] = {10, 10, 10}, t[3] = {0, 0, -4};
  const double m = 1, I[3] = {1, 1, 1};
  ParticleArrays a;
  a.n = 1, a.x = x, a.v = v, a.w = w, a.q = q, a.f = f, a.t = t, a.mass = &m, a.inertia = I;
  in->DampForces(a);
  EXPECT_DOUBLE_EQ(f[0], 7.0);  // along the motion: reduced by alpha |f|
  EXPECT_DOUBLE_EQ(f[1], 13.0); // against the motion: increased
  EXPECT_DOUBLE_EQ(f[2], 10.0); // no motion: unchanged
  EXPECT_DOUBLE_EQ(t[2], -4.0 - 0.3 * 4.0);
  PetscOptionsClear(NULL);
}
