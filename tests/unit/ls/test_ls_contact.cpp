// The feng contact law on level-set particles: stiffness, pair symmetry,
// convergence in the node count, energy conservation and stress cases.
#include "lstest.hpp"

#include <cmath>

using namespace reef;

namespace {

struct Body {
  Vec3                 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  Mat3                 R = Mat3::Identity();
  double               m = 1;
  Vec3                 I = Vec3::Ones(); // principal moments
  const ShapeTemplate *t = nullptr;
  BodyState            State() const
  {
    BodyState s;
    for (int a = 0; a < 3; ++a) s.x[a] = x[a], s.v[a] = v[a], s.w[a] = w[a];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.R[3 * a + b] = R(a, b);
    s.mass = m, s.shape = t;
    s.size = t ? t->equivalent_diameter : 0, s.radius = 0.5 * s.size, s.E = s.nu = 0;
    return s;
  }
};

struct PairOut {
  Vec3   f, ta, tb;
  double pe;
  PetscInt nrec;
};

// One pair through the LS narrow phase and the law. Returns nonzero on a law error.
PetscErrorCode PairForce(const ContactLaw &law, const Body &A, const Body &B, PairOut *o, ContactHistory *hist = nullptr, double dt = 0, PetscInt step = 0)
{
  std::vector<ContactPair> pairs(1);
  pairs[0].gid_a = 0, pairs[0].gid_b = 1;
  std::vector<BodyState> st{A.State(), B.State()};
  Intrusions             rec;
  NarrowInput            in{&pairs, &st};
  const PetscInt         jobs[2] = {0, 1};
  LSIntrudeKernel(in, jobs, 2, rec);
  ContactWork wk;
  wk.pairs = &pairs, wk.rec = &rec, wk.state = &st, wk.history = hist, wk.dt = dt, wk.step = step;
  PetscErrorCode ierr = law.ComputeForces(wk);
  if (ierr) return ierr;
  o->f = Vec3(pairs[0].f), o->ta = Vec3(pairs[0].ta), o->tb = Vec3(pairs[0].tb), o->pe = wk.potential_energy, o->nrec = rec.size();
  return 0;
}

Mat3 Rodrigues(const Vec3 &th)
{
  const double a = th.norm();
  if (a == 0) return Mat3::Identity();
  return Eigen::AngleAxisd(a, th / a).toRotationMatrix();
}

// Velocity Verlet for two free bodies (rotation: kick-drift with the world inertia).
struct TwoBody {
  Body                        b[2];
  const ContactLaw           *law;
  double                      dt;
  PairOut                     o;
  PetscInt                    step = 0;
  PetscErrorCode Forces() { return PairForce(*law, b[0], b[1], &o, nullptr, dt, step); }
  Vec3 Alpha(int i, const Vec3 &tq) const
  {
    const Mat3 Iw = b[i].R * b[i].I.asDiagonal() * b[i].R.transpose();
    return Iw.inverse() * (tq - b[i].w.cross(Iw * b[i].w));
  }
  PetscErrorCode Step()
  {
    const Vec3 F[2] = {-o.f, o.f}, T[2] = {o.ta, o.tb};
    for (int i = 0; i < 2; ++i) {
      b[i].v += 0.5 * dt * F[i] / b[i].m;
      b[i].w += 0.5 * dt * Alpha(i, T[i]);
      b[i].x += dt * b[i].v;
      b[i].R = Rodrigues(dt * b[i].w) * b[i].R;
    }
    ++step;
    PetscErrorCode ierr = Forces();
    if (ierr) return ierr;
    const Vec3 G[2] = {-o.f, o.f}, U[2] = {o.ta, o.tb};
    for (int i = 0; i < 2; ++i) b[i].v += 0.5 * dt * G[i] / b[i].m, b[i].w += 0.5 * dt * Alpha(i, U[i]);
    return 0;
  }
  double Energy() const
  {
    double e = o.pe;
    for (int i = 0; i < 2; ++i) {
      const Mat3 Iw = b[i].R * b[i].I.asDiagonal() * b[i].R.transpose();
      e += 0.5 * b[i].m * b[i].v.squaredNorm() + 0.5 * b[i].w.dot(Iw * b[i].w);
    }
    return e;
  }
};

const double kRho = 2650, kDiam = 0.0096; // the paper's single-contact grains: 0.96 cm

} // namespace

// Two LS spheres pushed together: F close to kn delta S(delta); the slope fitted
// over 2-6 % of the size is within 5 % of -contact_kn (paper Fig. 20).
TEST(Feng, SphereStiffness)
{
  const double kn  = 2e4;
  auto         law = Feng("s1_", kn, 0, 0);
  auto         t   = Template("sphere", 0.5 * kDiam, 6000, Vec3::Zero(), 24);
  const double d   = t->equivalent_diameter;
  Body         A, B;
  A.t = B.t = t.get();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int    n  = 0;
  for (double e = 0.02; e <= 0.0601; e += 0.005) {
    const double delta = e * d;
    B.x = Vec3(d - delta, 0, 0);
    PairOut o;
    ASSERT_EQ(PairForce(*law, A, B, &o), 0);
    const double X = 100 * e, model = kn * delta * X / std::sqrt(1 + X * X);
    // model: paraboloid limit; the interpolant of a sphere's distance lies below it,
    // so shallow nodes are a little shallower (-8 % at 2 %, -5 % at 6 % overlap, 24 cells)
    EXPECT_NEAR(o.f[0], model, 0.10 * model) << "overlap " << e;
    EXPECT_LT(std::hypot(o.f[1], o.f[2]), 0.02 * o.f[0]);
    sx += delta, sy += o.f[0], sxx += delta * delta, sxy += delta * o.f[0], ++n;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, kn, 0.05 * kn);
  printf("fitted stiffness %.4g N/m for -contact_kn %.4g (ratio %.4f)\n", slope, kn, slope / kn);
}

// Swapping A and B gives the same pair force to round-off.
TEST(Feng, PairSymmetry)
{
  auto law = Feng("s2_", 1e4, 0.4, 0.2);
  auto ta  = Template("ellipsoid", 0, 2000, Vec3(0.006, 0.004, 0.003), 12);
  auto tb  = Template("box", 0, 2000, Vec3(0.004, 0.003, 0.0025), 12);
  Body A, B;
  A.t = ta.get(), B.t = tb.get();
  A.R = Rodrigues(Vec3(0.3, -0.2, 0.5)), B.R = Rodrigues(Vec3(-0.4, 0.7, 0.1));
  A.x = Vec3(0.001, -0.0005, 0.0002), B.x = A.x + Vec3(0.0085, 0.001, -0.0007);
  A.v = Vec3(0.1, 0, 0.02), B.v = Vec3(-0.2, 0.05, 0), A.w = Vec3(1, 2, 3), B.w = Vec3(-2, 0.5, 1);
  A.m = 2e-3, B.m = 1.5e-3;
  PairOut ab, ba;
  ContactHistory h1, h2;
  ASSERT_EQ(PairForce(*law, A, B, &ab, &h1, 1e-5, 0), 0);
  ASSERT_EQ(PairForce(*law, B, A, &ba, &h2, 1e-5, 0), 0);
  ASSERT_GT(ab.nrec, 10);
  const double s = ab.f.norm();
  EXPECT_GT(s, 0);
  EXPECT_LT((ab.f + ba.f).norm(), 1e-12 * s);
  EXPECT_LT((ab.ta - ba.tb).norm(), 1e-12 * s * 0.01);
  EXPECT_LT((ab.tb - ba.ta).norm(), 1e-12 * s * 0.01);
  EXPECT_NEAR(ab.pe, ba.pe, 1e-12 * ab.pe);
}

// With area-weighted nodes the pair force converges as the node count grows
// (a fixed stiffness per node would make it grow with N: Feldfogel et al. 2023).
TEST(Feng, NodeConvergence)
{
  auto         law = Feng("s3_", 1e4, 0, 0);
  const PetscInt Ns[3] = {1000, 4000, 16000};
  double       F[3];
  for (int k = 0; k < 3; ++k) {
    auto t = Template("ellipsoid", 0, Ns[k], Vec3(0.006, 0.004, 0.003), 16);
    Body A, B;
    A.t = B.t = t.get();
    B.R       = Rodrigues(Vec3(0, 0, M_PI / 2));
    B.x       = Vec3(0.006 + 0.004 - 0.0004, 0, 0);
    PairOut o;
    ASSERT_EQ(PairForce(*law, A, B, &o), 0);
    F[k] = o.f.norm();
  }
  printf("pair force against nodes: %g (1000) %g (4000) %g (16000) N\n", F[0], F[1], F[2]);
  // The node sets are stratified random draws on the surface, so the error of one
  // count is not always below that of a coarser one; what must hold is that 16x the
  // nodes gives the same force (a fixed per-node stiffness would give 16x the force).
  EXPECT_LT(std::fabs(F[1] - F[2]) / F[2], 0.02);
  EXPECT_LT(std::fabs(F[0] - F[2]) / F[2], 0.10);
}

// Frictionless, undamped, slightly off-centre collision of two LS grains at dt = 1e-5 s:
// total energy (kinetic + rotational + contact potential) within 1e-3 throughout, on
// coarse and fine grids alike. The node force carries |grad Phi_I| (Intrusions::g), so
// it is the exact derivative of the reported potential whatever the spacing; without
// it the error was 3.2e-3 at 16 cells and 8.7e-4 at 32 (it fell as h^2). What remains
// is velocity Verlet's O((omega dt)^2) oscillation and the kinks of the trilinear
// interpolant at cell faces.
TEST(Feng, EnergyConservation)
{
  auto law = Feng("s4_", 2e3, 0, 0);
  for (PetscInt cells : {8, 16, 32}) {
    auto    t = Template("sphere", 0.005, 4000, Vec3::Zero(), cells);
    TwoBody s;
    s.law = law.get(), s.dt = 1e-5;
    for (int i = 0; i < 2; ++i) s.b[i].t = t.get(), s.b[i].m = kRho * t->volume, s.b[i].I = kRho * t->inertia;
    s.b[1].R = Rodrigues(Vec3(0.2, 0.4, -0.3));
    s.b[1].x = Vec3(0.0115, 0.0007, 0);
    s.b[0].v = Vec3(0.1, 0, 0), s.b[1].v = Vec3(-0.1, 0, 0);
    ASSERT_EQ(s.Forces(), 0);
    const double E0 = s.Energy();
    double       err = 0, pemax = 0;
    for (int k = 0; k < 6000; ++k) {
      ASSERT_EQ(s.Step(), 0);
      err   = std::max(err, std::fabs(s.Energy() - E0) / E0);
      pemax = std::max(pemax, s.o.pe);
    }
    printf("energy, %d cells: max relative error %.3g through the collision; peak contact energy %.3g of the total\n", (int)cells, err, pemax / E0);
    EXPECT_GT(pemax, 0.2 * E0) << cells << " cells"; // the collision did happen
    EXPECT_LT(err, 1e-3) << cells << " cells";
    // the bodies separate with the energy they came in with
    EXPECT_GT(s.b[1].v[0] - s.b[0].v[0], 0) << cells << " cells";
  }
}

// The pair force and moments are minus the derivatives of the potential the law
// reports, on a coarse grid (8 cells across) where |grad Phi_I| is far from 1:
// central differences of the potential in B's position and orientation against
// the force on B and the torque on B (about its centroid).
TEST(Feng, ForceIsGradientOfPotential)
{
  auto law = Feng("s6_", 1e4, 0, 0);
  auto ta  = Template("ellipsoid", 0, 1500, Vec3(0.006, 0.004, 0.003), 8);
  auto tb  = Template("box", 0, 1500, Vec3(0.004, 0.003, 0.0025), 8);
  Body A, B;
  A.t = ta.get(), B.t = tb.get();
  A.R = Rodrigues(Vec3(0.3, -0.2, 0.5)), B.R = Rodrigues(Vec3(-0.4, 0.7, 0.1));
  B.x = Vec3(0.0088, 0.001, -0.0007);
  PairOut o;
  ASSERT_EQ(PairForce(*law, A, B, &o), 0);
  ASSERT_GT(o.nrec, 10);
  const double ex = 1e-8, eth = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Body    Bp = B, Bm = B;
    PairOut op, om;
    Bp.x[k] += ex, Bm.x[k] -= ex;
    ASSERT_EQ(PairForce(*law, A, Bp, &op), 0);
    ASSERT_EQ(PairForce(*law, A, Bm, &om), 0);
    const double dW = (op.pe - om.pe) / (2 * ex);
    EXPECT_NEAR(-dW, o.f[k], 1e-4 * o.f.norm()) << "force, axis " << k;
    Vec3 th = Vec3::Zero();
    th[k]   = eth;
    Bp = B, Bm = B;
    Bp.R = Rodrigues(th) * B.R, Bm.R = Rodrigues(-th) * B.R;
    ASSERT_EQ(PairForce(*law, A, Bp, &op), 0);
    ASSERT_EQ(PairForce(*law, A, Bm, &om), 0);
    const double dWt = (op.pe - om.pe) / (2 * eth);
    EXPECT_NEAR(-dWt, o.tb[k], 1e-4 * o.tb.norm() + 1e-4 * o.f.norm() * 0.004) << "torque, axis " << k;
  }
}

// Head-on impacts from 0.1 to 10 m/s, and grains released overlapping by 20 %:
// no NaN, never through each other, and they separate. A step far too large is refused.
TEST(Feng, StressImpacts)
{
  const double kn  = 1e5;
  auto         law = Feng("s5_", kn, 0, 0);
  auto         t   = Template("sphere", 0.5 * kDiam, 3000, Vec3::Zero(), 16);
  const double d = t->equivalent_diameter, m = kRho * t->volume;
  const double dtc = law->CriticalTimeStep(m, 0.5 * d, 0, 0, 0);
  for (double v : {0.1, 1.0, 5.0, 10.0, 0.0}) {
    TwoBody s;
    s.law = law.get(), s.dt = std::min(1e-5, 0.1 * dtc);
    for (int i = 0; i < 2; ++i) s.b[i].t = t.get(), s.b[i].m = m, s.b[i].I = kRho * t->inertia;
    s.b[1].x = v > 0 ? Vec3(d * 1.001, 0, 0) : Vec3(0.8 * d, 0, 0); // v = 0: released with 20 % overlap
    s.b[0].v = Vec3(0.5 * v, 0, 0), s.b[1].v = Vec3(-0.5 * v, 0, 0);
    ASSERT_EQ(s.Forces(), 0);
    double gap = 1e300;
    for (int k = 0; k < 4000; ++k) {
      ASSERT_EQ(s.Step(), 0) << "v " << v;
      gap = std::min(gap, s.b[1].x[0] - s.b[0].x[0]);
      ASSERT_TRUE(std::isfinite(s.b[0].x.norm() + s.b[1].v.norm()));
    }
    EXPECT_GT(gap, 0.5 * d) << "v " << v;
    EXPECT_GT(s.b[1].v[0] - s.b[0].v[0], 0) << "v " << v; // separating
  }
  // 5 m/s with a step of 3.6 critical steps, which closes half the size in one step:
  // the law stops with an error naming the time step, not NaN.
  PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
  TwoBody s;
  s.law = law.get(), s.dt = 0.501 * d / 10; // a node of B reaches the centre of A
  EXPECT_GT(s.dt, 3 * dtc);
  for (int i = 0; i < 2; ++i) s.b[i].t = t.get(), s.b[i].m = m, s.b[i].I = kRho * t->inertia;
  s.b[1].x = Vec3(d * 1.001, 0, 0), s.b[0].v = Vec3(5, 0, 0), s.b[1].v = Vec3(-5, 0, 0);
  PetscErrorCode ierr = s.Forces();
  for (int k = 0; k < 200 && !ierr; ++k) ierr = s.Step();
  PetscPopErrorHandler();
  EXPECT_EQ(ierr, PETSC_ERR_NOT_CONVERGED);
}
