// Time integration: a torque-free asymmetric rigid body keeps its energy and
// its angular momentum (Euler's equations in the body frame), and a harmonic
// contact has bounded energy error of order (omega dt)^2 with velocity Verlet.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/integrator.hpp>
#include <reef/private/rigid.hpp>

#include <algorithm>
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
  test::OptionsGuard opts;
  std::unique_ptr<Integrator> in;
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
  test::OptionsGuard opts;
  std::unique_ptr<Integrator> in;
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
  test::OptionsGuard opts;
  std::unique_ptr<Integrator> in;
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
}

// Forward Euler on a harmonic oscillator: each step multiplies the energy by
// exactly 1 + (omega dt)^2 (x' = x + dt v, v' = v - dt omega^2 x), and the
// position error after one period is first order in dt.
TEST(Integrator, EulerHarmonicEnergyGrowthAndFirstOrderError)
{
  test::OptionsGuard opts;
  std::unique_ptr<Integrator> in;
  PetscOptionsSetValue(NULL, "-integrator_type", "euler");
  ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
  EXPECT_EQ(in->Type(), "euler");
  const double k = 1e4, m = 0.5, omega = std::sqrt(k / m), A = 1e-3, T = 2 * M_PI / omega;
  auto period_error = [&](int nsteps, double *energy_ratio) {
    const double dt = T / nsteps;
    double       x[3] = {A, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, f[3] = {-k * A, 0, 0}, t[3] = {0, 0, 0};
    const double I[3] = {1, 1, 1};
    ParticleArrays a;
    a.n = 1, a.x = x, a.v = v, a.w = w, a.q = q, a.f = f, a.t = t, a.mass = &m, a.inertia = I;
    for (int s = 0; s < nsteps; ++s) {
      EXPECT_EQ(in->Predict(a, dt, false), 0);
      f[0] = -k * x[0]; // forces of the new state, as Sim computes them
      EXPECT_EQ(in->Correct(a, dt, false), 0);
    }
    *energy_ratio = (0.5 * m * v[0] * v[0] + 0.5 * k * x[0] * x[0]) / (0.5 * k * A * A);
    EXPECT_NEAR(*energy_ratio, std::pow(1 + std::pow(omega * dt, 2), nsteps), 1e-9 * *energy_ratio);
    return std::hypot(x[0] - A, v[0] / omega); // phase-space distance from the exact state (back at x = A, v = 0)
  };
  double       r1, r2, r3;
  const double e1 = period_error(2000, &r1), e2 = period_error(4000, &r2), e3 = period_error(8000, &r3);
  // Global error C dt with C = pi omega A (energy growth exp(omega^2 dt T) - 1 ~ 4 pi^2 / n) to leading order.
  EXPECT_NEAR(e1 / e2, 2.0, 0.02);
  EXPECT_NEAR(e2 / e3, 2.0, 0.01);
  EXPECT_NEAR(e3, M_PI * A * (2 * M_PI / 8000), 0.01 * e3);
  EXPECT_GT(r1, r2);
}

// Forward Euler under a constant force: v exact, x behind the exact x0 + g t^2 / 2
// by g dt t / 2 (first order), step by step: x_n = g dt^2 n (n - 1) / 2.
TEST(Integrator, EulerFreeFallIsFirstOrder)
{
  test::OptionsGuard opts;
  std::unique_ptr<Integrator> in;
  PetscOptionsSetValue(NULL, "-integrator_type", "euler");
  ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
  const double m = 2, g = -9.81, dt = 1e-4;
  const int    n = 5000;
  double       x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, f[3] = {0, 0, m * g}, t[3] = {0, 0, 0};
  const double I[3] = {1, 1, 1};
  ParticleArrays a;
  a.n = 1, a.x = x, a.v = v, a.w = w, a.q = q, a.f = f, a.t = t, a.mass = &m, a.inertia = I;
  for (int s = 0; s < n; ++s) {
    ASSERT_EQ(in->Predict(a, dt, true), 0);
    ASSERT_EQ(in->Correct(a, dt, true), 0);
  }
  const double tn = n * dt;
  EXPECT_NEAR(v[2], g * tn, 1e-11);
  EXPECT_NEAR(x[2], g * dt * dt * n * (n - 1) / 2.0, 1e-11);
  EXPECT_NEAR(x[2] - 0.5 * g * tn * tn, -0.5 * g * dt * tn, 1e-10); // the first-order lag (1.2e-4 m here)
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(w[0] + w[1] + w[2], 0.0);
}

// The rotation's sine and cosine (the series below 1/32 rad, the library above)
// agree with libm to rounding on either side of the switch and at its ends.
TEST(Integrator, SinCosAgreesWithLibmToRounding)
{
  double worst_s = 0, worst_c = 0;
  for (int k = -20000; k <= 20000; ++k) {
    const double x = 0.04 * k / 20000.0;
    double       s, c;
    SinCos(x, &s, &c);
    worst_s = std::max(worst_s, std::fabs(s - std::sin(x)) / std::max(std::fabs(std::sin(x)), 1e-300));
    worst_c = std::max(worst_c, std::fabs(c - std::cos(x)));
  }
  for (double x : {1e-300, 1e-8, 0.03125, std::nextafter(0.03125, 1.0), -0.03125, 1.0, 3.0, -2.5}) {
    double s, c;
    SinCos(x, &s, &c);
    worst_s = std::max(worst_s, std::fabs(s - std::sin(x)) / std::fabs(std::sin(x)));
    worst_c = std::max(worst_c, std::fabs(c - std::cos(x)));
  }
  EXPECT_LT(worst_s, 3e-16);
  EXPECT_LT(worst_c, 3e-16);
  double s, c;
  SinCos(0.0, &s, &c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}
