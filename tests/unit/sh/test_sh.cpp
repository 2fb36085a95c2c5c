// Spherical-harmonic shapes: basis, fitting, mass properties, evaluator, stretch, table.
// Every expected value comes from a formula (docs/validation.md), never from a run.
#include <reef/private/sheval.hpp>
#include <reef/sh.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>

using namespace reef;

namespace {

// Ellipsoid surface area from Legendre's elliptic-integral form (a >= b >= c).
double EllipsoidArea(double a, double b, double c)
{
  if (a - c < 1e-15 * a) return 4 * M_PI * a * a;
  const double ph = std::acos(c / a), k = std::sqrt(a * a * (b * b - c * c) / (b * b * (a * a - c * c)));
  return 2 * M_PI * c * c + 2 * M_PI * a * b / std::sin(ph) * (std::ellint_2(k, ph) * std::sin(ph) * std::sin(ph) + std::ellint_1(k, ph) * std::cos(ph) * std::cos(ph));
}

// Radial function of an axis-aligned ellipsoid about its centre.
double EllipsoidR(const double ax[3], const double u[3])
{
  double s = 0;
  for (int i = 0; i < 3; ++i) s += u[i] * u[i] / (ax[i] * ax[i]);
  return 1 / std::sqrt(s);
}

SHCoeffs FitEllipsoid(const double ax[3], int N, int nq = 0)
{
  SHCoeffs    c;
  SHFitReport rep;
  auto        f = [&](const double u[3]) { return SHRaySample{EllipsoidR(ax, u), 1}; };
  EXPECT_EQ(SHFitRadial(f, N, nq, &c, &rep), 0);
  return c;
}

SHGeometry Geometry(const SHCoeffs &c, const double *A = nullptr, const double *o = nullptr, bool table = false, int nt = 96)
{
  SHGeometry        G;
  SHGeometryOptions go;
  go.table = table, go.table_ntheta = nt;
  EXPECT_EQ(SHGeometryCreate(c, A, o, go, &G), 0);
  return G;
}

double Norm3Test(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// A direction drawn uniformly on the unit sphere.
void RandomUnit(std::mt19937 &rng, double u[3])
{
  std::normal_distribution<double> N01;
  for (int a = 0; a < 3; ++a) u[a] = N01(rng);
  const double l = Norm3Test(u);
  for (int a = 0; a < 3; ++a) u[a] /= l;
}

double Factorial(int n) { return std::tgamma(n + 1.0); }

// K_n^m P_n^m from std::assoc_legendre (no Condon-Shortley phase) and eq. 16-17.
double RefLegendre(int n, int m, double x)
{
  const double K = std::sqrt((2 * n + 1) / (4 * M_PI) * std::exp(std::lgamma(n - m + 1.0) - std::lgamma(n + m + 1.0)));
  return (m % 2 ? -1 : 1) * K * std::assoc_legendre(n, m, x);
}

} // namespace

TEST(SHBasis, LegendreMatchesEq17UpToDegree30)
{
  const int           N = 30;
  std::vector<double> P((N + 1) * (N + 2) / 2);
  double              worst = 0;
  for (double x : {-0.999, -0.7, -0.1, 0.0, 0.3, 0.8, 0.9999}) {
    SHLegendre(N, x, P.data());
    for (int n = 0; n <= N; ++n)
      for (int m = 0; m <= n; ++m) {
        const double ref = RefLegendre(n, m, x), got = P[n * (n + 1) / 2 + m];
        worst = std::max(worst, std::fabs(got - ref) / std::max(1.0, std::fabs(ref)));
      }
  }
  EXPECT_LT(worst, 1e-10);
  // Closed forms of eq. 17 at low degree: P_1^1 = -sqrt(1-x^2), P_2^1 = -3 x sqrt(1-x^2), P_2^2 = 3 (1-x^2).
  const double x = 0.37, s = std::sqrt(1 - x * x);
  SHLegendre(2, x, P.data());
  EXPECT_NEAR(P[2], std::sqrt(3 / (4 * M_PI) / 2) * -s, 1e-14);
  EXPECT_NEAR(P[4], std::sqrt(5 / (4 * M_PI) / 6) * -3 * x * s, 1e-14);
  EXPECT_NEAR(P[5], std::sqrt(5 / (4 * M_PI) / 24) * 3 * s * s, 1e-14);
  (void)Factorial;
}

TEST(SHBasis, OrthogonalWithEq16Normalisation)
{
  const int           N = 16, K = SHCount(N), nq = N + 1, np = 2 * N + 2;
  std::vector<double> gx, gw, Y(K);
  GaussLegendre(nq, gx, gw);
  std::vector<double> G((size_t)K * K, 0.0);
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < np; ++j) {
      SHBasisAngles(N, std::acos(gx[i]), 2 * M_PI * j / np, Y.data());
      const double w = gw[i] * 2 * M_PI / np;
      for (int a = 0; a < K; ++a)
        for (int b = 0; b <= a; ++b) G[(size_t)a * K + b] += w * Y[a] * Y[b];
    }
  double worst = 0;
  for (int n = 0; n <= N; ++n)
    for (int m = -n; m <= n; ++m) {
      const int a = SHIndex(n, m);
      for (int b = 0; b <= a; ++b) {
        const int    nb = (int)std::sqrt((double)b), mb = b - nb * nb - nb;
        const double expect = a == b ? SHNorm2(m) : 0.0;
        worst = std::max(worst, std::fabs(G[(size_t)a * K + b] - expect));
        (void)mb;
      }
    }
  EXPECT_LT(worst, 1e-12);
  // sin for m < 0, cos for m > 0 (eq. 16): Y_1^1 ~ x, Y_1^-1 ~ y.
  SHBasisAngles(1, M_PI / 2, 0.0, Y.data());
  EXPECT_NEAR(Y[SHIndex(1, -1)], 0.0, 1e-15);
  EXPECT_LT(Y[SHIndex(1, 1)], 0.0); // P_1^1 = -sin(theta) with the phase of eq. 17
}

TEST(SHFit, SphereGivesOnlyA00)
{
  for (double R : {1.0, 0.0035}) {
    const double ax[3] = {R, R, R};
    SHCoeffs     c = FitEllipsoid(ax, 12);
    EXPECT_NEAR(c.a[0], 2 * std::sqrt(M_PI) * R, 1e-13 * R);
    double worst = 0;
    for (size_t k = 1; k < c.a.size(); ++k) worst = std::max(worst, std::fabs(c.a[k]));
    EXPECT_LT(worst, 1e-12 * R);
  }
}

TEST(SHFit, SphereFromPointsGivesOnlyA00)
{
  // Least squares from surface points (a voxel-like point cloud): Fibonacci points on the sphere.
  const double        R = 2.0;
  std::vector<double> x, y, z, p;
  SphereDirections(6000, x, y, z);
  for (size_t i = 0; i < x.size(); ++i) p.insert(p.end(), {R * x[i] + 0.1, R * y[i] - 0.2, R * z[i] + 0.3});
  const double o[3] = {0.1, -0.2, 0.3};
  SHCoeffs     c;
  SHFitReport  rep;
  ASSERT_EQ(SHFitPoints(p, o, 8, &c, &rep), 0);
  EXPECT_NEAR(c.a[0], 2 * std::sqrt(M_PI) * R, 1e-11 * R);
  for (size_t k = 1; k < c.a.size(); ++k) EXPECT_LT(std::fabs(c.a[k]), 1e-10 * R) << k;
}

TEST(SHFit, EllipsoidConvergesAndHasOnlyEvenDegrees)
{
  for (auto axr : {std::array<double, 3>{1, 0.8, 0.6}, std::array<double, 3>{1, 0.5, 0.4}}) {
    const double ax[3] = {axr[0], axr[1], axr[2]};
    const double V = 4 * M_PI / 3 * ax[0] * ax[1] * ax[2], A = EllipsoidArea(ax[0], ax[1], ax[2]);
    SHCoeffs     c20 = FitEllipsoid(ax, 20);
    double       odd = 0;
    for (int n = 1; n <= 20; n += 2)
      for (int m = -n; m <= n; ++m) odd = std::max(odd, std::fabs(c20.get(n, m)));
    EXPECT_LT(odd, 1e-12);
    double ev_prev = 1e300, ea_prev = 1e300;
    for (int N : {2, 4, 6, 8, 10}) {
      SHGeometry       G = Geometry(c20.truncated(N));
      SHMassProperties mp;
      ASSERT_EQ(SHComputeMassProperties(G, 0, &mp), 0);
      const double ev = std::fabs(mp.volume / V - 1), ea = std::fabs(mp.area / A - 1);
      EXPECT_LT(ev, ev_prev) << "axes 1:" << ax[1] << ":" << ax[2] << " degree " << N;
      EXPECT_LT(ea, ea_prev) << "axes 1:" << ax[1] << ":" << ax[2] << " degree " << N;
      ev_prev = ev, ea_prev = ea;
      if (N == 10) {
        EXPECT_LT(ev, 0.005);
        EXPECT_LT(ea, 0.01);
      }
    }
  }
}

TEST(SHMass, AffineSphereIsExactEllipsoid)
{
  // The unit sphere mapped by y = A x with A = diag(1/a, 1/b, 1/c) is the ellipsoid (a, b, c):
  // V = 4 pi abc / 3, I_x = m (b^2 + c^2)/5, A from Legendre's form (2,1,1): 21.478435, (3,2,1): 48.882146.
  for (auto axr : {std::array<double, 3>{2, 1, 1}, std::array<double, 3>{3, 2, 1}}) {
    SHCoeffs c;
    c.degree = 0, c.a = {2 * std::sqrt(M_PI)};
    const double Am[9] = {1 / axr[0], 0, 0, 0, 1 / axr[1], 0, 0, 0, 1 / axr[2]};
    SHGeometry   G = Geometry(c, Am);
    SHMassProperties mp;
    ASSERT_EQ(SHComputeMassProperties(G, 64, &mp), 0);
    const double a = axr[0], b = axr[1], cc = axr[2], V = 4 * M_PI / 3 * a * b * cc;
    EXPECT_NEAR(mp.volume, V, 1e-12 * V);
    EXPECT_NEAR(mp.area, EllipsoidArea(a, b, cc), 1e-8 * EllipsoidArea(a, b, cc));
    EXPECT_NEAR(mp.inertia[0], V * (b * b + cc * cc) / 5, 1e-11 * V);
    EXPECT_NEAR(mp.inertia[4], V * (a * a + cc * cc) / 5, 1e-11 * V);
    EXPECT_NEAR(mp.inertia[8], V * (a * a + b * b) / 5, 1e-11 * V);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.centroid[k], 0.0, 1e-14);
  }
  EXPECT_NEAR(EllipsoidArea(2, 1, 1), 21.478435, 1e-6);
  EXPECT_NEAR(EllipsoidArea(3, 2, 1), 48.882146, 1e-6);
}

TEST(SHMass, CurvaturesOfSphereAndEllipsoid)
{
  SHCoeffs c;
  c.degree = 0, c.a = {2 * std::sqrt(M_PI) * 0.5};
  SHGeometry   S = Geometry(c);
  double       k1, k2;
  const double u[3] = {0.48, -0.6, 0.64};
  SHPrincipalCurvatures(S, u, &k1, &k2);
  EXPECT_NEAR(k1, 2.0, 1e-12);
  EXPECT_NEAR(k2, 2.0, 1e-12);
  // Ellipsoid (a, b, c) = (3, 2, 1) through the affine map: at the tip of the a axis k = a/b^2, a/c^2.
  c.a = {2 * std::sqrt(M_PI)};
  const double Am[9] = {1 / 3.0, 0, 0, 0, 1 / 2.0, 0, 0, 0, 1};
  SHGeometry   E = Geometry(c, Am);
  const double ux[3] = {1, 0, 0}, uz[3] = {0, 0, 1};
  SHPrincipalCurvatures(E, ux, &k1, &k2);
  EXPECT_NEAR(k1, 3.0 / 1.0, 1e-10);
  EXPECT_NEAR(k2, 3.0 / 4.0, 1e-10);
  SHPrincipalCurvatures(E, uz, &k1, &k2); // tip of c: c/a^2 and c/b^2
  EXPECT_NEAR(k1, 1.0 / 4.0, 1e-10);
  EXPECT_NEAR(k2, 1.0 / 9.0, 1e-10);
  // A fitted SH ellipsoid (1, 0.8, 0.6) at degree 20: curvature at the x tip within 1 %.
  const double ax[3] = {1, 0.8, 0.6};
  SHGeometry   F = Geometry(FitEllipsoid(ax, 20));
  SHPrincipalCurvatures(F, ux, &k1, &k2);
  EXPECT_NEAR(k1, 1 / 0.36, 0.01 / 0.36);
  EXPECT_NEAR(k2, 1 / 0.64, 0.01 / 0.64);
}

TEST(SHEval, GradientMatchesFiniteDifferencesIncludingPolesAndStretch)
{
  const double ax[3] = {1, 0.7, 0.5};
  SHCoeffs     c = FitEllipsoid(ax, 10);
  // A general affine map: rotation x shear x stretch, and an offset.
  const double Am[9] = {0.5, 0.1, 0.0, -0.05, 0.9, 0.2, 0.1, 0.0, 1.1}, o[3] = {0.05, -0.02, 0.03};
  for (int pass = 0; pass < 2; ++pass) {
    SHGeometry G = pass ? Geometry(c, Am, o) : Geometry(c);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.2, 1.2);
    std::vector<std::array<double, 3>> pts = {{1e-9, 2e-9, 0.8}, {0, 0, -0.6}, {3e-8, 0, 0.5}};
    for (int k = 0; k < 200; ++k) pts.push_back({U(rng), U(rng), U(rng)});
    double worst = 0;
    for (auto &p : pts) {
      double       g[3], gp[3], gm[3];
      SHSdf(G, p.data(), g);
      for (int a = 0; a < 3; ++a) {
        const double h = 1e-6;
        double       pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
        pp[a] += h, pm[a] -= h;
        const double fd = (SHSdf(G, pp, gp) - SHSdf(G, pm, gm)) / (2 * h);
        worst = std::max(worst, std::fabs(fd - g[a]));
      }
    }
    EXPECT_LT(worst, 2e-6) << (pass ? "affine" : "plain");
  }
}

TEST(SHEval, BroadSenseSdfAndProjection)
{
  // Phi = r - |x| (eq. 20) decreases by exactly 1 per unit length along every ray,
  // also with the stretch kept inside the shape; projection (eq. 18-19) lands on Phi = 0.
  const double ax[3] = {1, 0.7, 0.5};
  SHCoeffs     c = FitEllipsoid(ax, 10);
  const double Am[9] = {0.4, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0.1, 0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    SHGeometry   G = pass ? Geometry(c, Am, o) : Geometry(c);
    const double v[3] = {0.6, 0.64, -0.48};
    double       g[3], xq[3];
    const double f1 = SHSdf(G, (std::array<double, 3>{G.o[0] + 0.2 * v[0], G.o[1] + 0.2 * v[1], G.o[2] + 0.2 * v[2]}).data(), g);
    const double f2 = SHSdf(G, (std::array<double, 3>{G.o[0] + 0.5 * v[0], G.o[1] + 0.5 * v[1], G.o[2] + 0.5 * v[2]}).data(), g);
    EXPECT_NEAR(f1 - f2, 0.3, 1e-12);
    const double p[3] = {0.3, -0.2, 0.9};
    SHProjectToSurface(G, p, xq);
    EXPECT_NEAR(SHSdf(G, xq, g), 0.0, 1e-12);
  }
}

TEST(SHEval, BallOutsideIsConservative)
{
  const double ax[3] = {1, 0.5, 0.4};
  SHCoeffs     c = FitEllipsoid(ax, 10);
  const double Am[9] = {0.5, 0, 0, 0, 1, 0, 0, 0, 1};
  SHGeometry   G = Geometry(c, Am);
  ShapeTemplate t;
  t.geometry = std::shared_ptr<const void>(&G, [](const void *) {});
  SHEval       e(t);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-2.5, 2.5), Ur(0.01, 0.4), Uu(-1, 1);
  int culled = 0;
  for (int k = 0; k < 4000; ++k) {
    const double cc[3] = {U(rng), U(rng), U(rng)}, r = Ur(rng);
    if (!e.BallOutside(cc, r)) continue;
    ++culled;
    for (int s = 0; s < 50; ++s) { // random points of the ball are outside
      double d[3] = {Uu(rng), Uu(rng), Uu(rng)}, g[3];
      const double l = Norm3Test(d);
      (void)l;
      const double p[3] = {cc[0] + r * d[0] / std::sqrt(3), cc[1] + r * d[1] / std::sqrt(3), cc[2] + r * d[2] / std::sqrt(3)};
      ASSERT_LE(SHSdf(G, p, g), 0.0);
    }
  }
  EXPECT_GT(culled, 1000);
  // The bounds are not loose: bounding radius within 5 % of the long semi-axis 2 (= 1 / 0.5).
  EXPECT_LT(G.rbound, 2 * 1.05);
  EXPECT_GT(G.rbound, 2 * 0.99);
}

// The series one column at a time, as SHRadialExact summed it before it ran two
// columns side by side: the same operations in the same order.
static double OneColumnAtATime(const SHGeometry &G, const double u[3], double gR[3])
{
  const int     N = G.coeffs.degree;
  const double  x = u[2], ux = u[0], uy = u[1];
  const double *cc = G.cc.data(), *cs = G.cs.data(), *ra = G.ra.data(), *rab = G.rab.data();
  double        R = 0, gx = 0, gy = 0, gz = 0;
  double        C = 1, S = 0, Cp = 0, Sp = 0; // (ux + i uy)^m and ^(m-1)
  for (int m = 0; m <= N; ++m) {
    const int o = G.off[m];
    double    q0 = G.qmm[m], d0 = 0;
    double    a = cc[o] * q0, b = cs[o] * q0, ad = 0, bd = 0;
    if (m < N) {
      double q1 = ra[o + 1] * x * q0, d1 = ra[o + 1] * q0;
      a += cc[o + 1] * q1, b += cs[o + 1] * q1, ad += cc[o + 1] * d1, bd += cs[o + 1] * d1;
      for (int i = 2; i <= N - m; ++i) {
        const double q2 = ra[o + i] * x * q1 - rab[o + i] * q0;
        const double d2 = ra[o + i] * (q1 + x * d1) - rab[o + i] * d0;
        a += cc[o + i] * q2, b += cs[o + i] * q2, ad += cc[o + i] * d2, bd += cs[o + i] * d2;
        q0 = q1, q1 = q2, d0 = d1, d1 = d2;
      }
    }
    R += a * C + b * S;
    gz += ad * C + bd * S;
    if (m > 0) {
      gx += m * (a * Cp + b * Sp);
      gy += m * (b * Cp - a * Sp);
    }
    Cp = C, Sp = S;
    C = Cp * ux - Sp * uy, S = Cp * uy + Sp * ux;
  }
  gR[0] = gx, gR[1] = gy, gR[2] = gz;
  return R;
}

// SHRadialExact runs columns m and m + 1 side by side with each column's arithmetic
// and the order of the sums unchanged: bit for bit what one column at a time gives,
// at every degree (odd and even: the last column is paired or alone).
TEST(SHEval, SeriesPairsMatchOneColumnBitwise)
{
  const double ax[3] = {1, 0.8, 0.6};
  std::mt19937 rng(2);
  for (int N : {0, 1, 2, 3, 4, 7, 10, 15, 20}) {
    SHCoeffs c = FitEllipsoid(ax, std::max(N, 2));
    c          = c.truncated(N);
    SHGeometry G = Geometry(c);
    long       bad = 0;
    for (int k = 0; k < 5000; ++k) {
      double u[3];
      RandomUnit(rng, u);
      double       g1[3], g2[3];
      const double r1 = SHRadialExact(G, u, g1), r2 = OneColumnAtATime(G, u, g2);
      bad += std::memcmp(&r1, &r2, sizeof r1) != 0 || std::memcmp(g1, g2, sizeof g1) != 0;
    }
    EXPECT_EQ(bad, 0) << "degree " << N;
  }
}

TEST(SHEval, TableAgreesWithSeries)
{
  const double ax[3] = {1, 0.8, 0.6};
  SHCoeffs     c = FitEllipsoid(ax, 10);
  SHGeometry   Ge = Geometry(c), Gt = Geometry(c, nullptr, nullptr, true, 96);
  std::mt19937 rng(11);
  double       er = 0, eg = 0;
  for (int k = 0; k < 20000; ++k) {
    double u[3];
    RandomUnit(rng, u);
    double ge[3], gt[3];
    const double re = SHRadial(Ge, u, ge), rt = SHRadial(Gt, u, gt);
    er = std::max(er, std::fabs(re - rt));
    for (int a = 0; a < 3; ++a) eg = std::max(eg, std::fabs(ge[a] - gt[a]));
  }
  // Hermite bicubic with exact nodal derivatives: error O(h^4) on r, O(h^3) on the gradient.
  EXPECT_LT(er, 1e-6);
  EXPECT_LT(eg, 1e-4);
}

// The cube map's seams: directions on and beside the faces' edges and corners, on
// the axes and with negative zeros, pick a face whose patch agrees with the series
// (a wrong face, coordinate or sign would be off by O(1)), and the gradient stays
// tangential. Halving the cells divides the error by ~16 (O(h^4)).
TEST(SHEval, TableSeamsAndConvergence)
{
  const double ax[3] = {1, 0.8, 0.6};
  SHCoeffs     c  = FitEllipsoid(ax, 10);
  SHGeometry   Ge = Geometry(c);
  std::vector<std::array<double, 3>> dirs;
  const double e = 1e-13;
  for (double x : {-1.0, -1 + e, -0.5, -0.0, 0.0, 0.5, 1 - e, 1.0})
    for (double y : {-1.0, -1 - e, -0.3, 0.0, 0.3, 1.0, 1 + e})
      for (double z : {-1.0, -0.0, 0.7, 1.0}) dirs.push_back({x, y, z});
  std::mt19937                     rng(5);
  std::normal_distribution<double> N01;
  for (int k = 0; k < 20000; ++k) dirs.push_back({N01(rng), N01(rng), N01(rng)});
  double err[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    SHGeometry Gt = Geometry(c, nullptr, nullptr, true, pass ? 96 : 48);
    for (auto d : dirs) {
      const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!(l > 0)) continue;
      const double u[3] = {d[0] / l, d[1] / l, d[2] / l};
      double       ge[3], gt[3];
      const double re = SHRadial(Ge, u, ge), rt = SHRadial(Gt, u, gt);
      err[pass]       = std::max(err[pass], std::fabs(re - rt));
      ASSERT_NEAR(u[0] * gt[0] + u[1] * gt[1] + u[2] * gt[2], 0.0, 1e-12);
      for (int a = 0; a < 3; ++a) ASSERT_NEAR(gt[a], ge[a], pass ? 1e-4 : 1e-3) << u[0] << " " << u[1] << " " << u[2];
    }
  }
  // A point so near the centre that 1/|y_k| overflows: the radius along its direction.
  SHGeometry   Gt = Geometry(c, nullptr, nullptr, true, 96);
  const double tiny[3] = {3e-310, -1e-310, 0}, ut[3] = {3 / std::sqrt(10.0), -1 / std::sqrt(10.0), 0};
  double       gt[3];
  EXPECT_NEAR(SHRadiusAt(Gt, tiny, std::sqrt(10.0) * 1e-310), SHRadial(Gt, ut, gt), 1e-12);
  printf("table |dr|: %.3g (48 cells per pi), %.3g (96)\n", err[0], err[1]);
  EXPECT_LT(err[1], 1e-6);
  EXPECT_GT(err[0] / err[1], 8.0);
}

TEST(SHFit, ElongatedParticleNeedsTheStretch)
{
  // Superellipsoid stick |x/a|^4 + |y/b|^4 + |z/c|^4 = 1 with aspect c/a = 0.3.
  const double ax[3] = {1.0, 0.35, 0.3};
  auto         rtrue = [&](const double v[3]) {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += std::pow(std::fabs(v[i]) / ax[i], 4);
    return std::pow(s, -0.25);
  };
  SHSource src;
  src.what = "stick";
  src.extent = 0.5;
  src.ray = [&](const double o[3], const double u[3]) { return SHRaySample{rtrue(u), 1}; }; // centre stays at 0
  double err[2];
  for (int pass = 0; pass < 2; ++pass) {
    SHTemplateOptions opt;
    opt.degree = 10, opt.nodes = 0, opt.shrink = pass ? 0 : 1;
    std::shared_ptr<ShapeTemplate> t;
    ASSERT_EQ(SHTemplateCreateFromSource(src, opt, &t, nullptr), 0);
    const SHGeometry &G = *static_cast<const SHGeometry *>(t->geometry.get());
    // Surface error: true radial function against the fitted surface along body-frame rays.
    std::vector<double> x, y, z;
    SphereDirections(4000, x, y, z);
    double s2 = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double v[3] = {x[i], y[i], z[i]}, p[3] = {4 * v[0], 4 * v[1], 4 * v[2]};
      double       q[3];
      SHProjectToSurface(G, p, q);
      const double e = Norm3Test(q) - rtrue(v);
      s2 += e * e;
    }
    err[pass] = std::sqrt(s2 / x.size());
  }
  EXPECT_LT(err[1], 0.5 * err[0]) << "plain " << err[0] << " stretched " << err[1];
}

TEST(SHFit, NotStarShapedIsReported)
{
  // A torus is not star-shaped about any point; the centre search must say so.
  const double R = 1, rr = 0.3;
  SHSource     src;
  src.what = "torus";
  src.extent = 1;
  src.ray = [&](const double o[3], const double u[3]) {
    return SdfRay([&](const double p[3]) { return rr - std::hypot(std::hypot(p[0], p[1]) - R, p[2]); }, o, u, 3, 1e-3);
  };
  src.centre_guess[0] = R; // inside the tube
  SHTemplateOptions opt;
  opt.degree = 6, opt.nodes = 0;
  std::shared_ptr<ShapeTemplate> t;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = SHTemplateCreateFromSource(src, opt, &t, nullptr);
  PetscPopErrorHandler();
  EXPECT_EQ(ierr, PETSC_ERR_ARG_WRONG);
  // Two-layer point clouds (a shell with an inner sheet) are caught by the point fit.
  std::vector<double> x, y, z, p;
  SphereDirections(4000, x, y, z);
  for (size_t i = 0; i < x.size(); ++i) p.insert(p.end(), {x[i], y[i], z[i]});
  for (size_t i = 0; i < x.size(); ++i)
    if (z[i] > 0.5) p.insert(p.end(), {0.5 * x[i], 0.5 * y[i], 0.5 * z[i]});
  const double o[3] = {0, 0, 0};
  SHCoeffs     c;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr2 = SHFitPoints(p, o, 6, &c, nullptr);
  PetscPopErrorHandler();
  EXPECT_EQ(ierr2, PETSC_ERR_ARG_WRONG);
}

TEST(SHTemplate, PrincipalFrameNodesAndMass)
{
  // A rotated, shifted ellipsoid (1, 0.6, 0.8) given as an SDF: the template must come out
  // centred, with long x, intermediate y, short z, V and inertia of the ellipsoid.
  const double ax[3] = {1.0, 0.6, 0.8};
  const double th = 0.4, cth = std::cos(th), sth = std::sin(th), sh[3] = {0.3, -0.1, 0.2};
  auto         phi = [&](const double p[3]) { // R_z(th) applied to the ellipsoid, then shifted
    const double q[3] = {cth * (p[0] - sh[0]) + sth * (p[1] - sh[1]), -sth * (p[0] - sh[0]) + cth * (p[1] - sh[1]), p[2] - sh[2]};
    return 1 - std::sqrt(q[0] * q[0] / (ax[0] * ax[0]) + q[1] * q[1] / (ax[1] * ax[1]) + q[2] * q[2] / (ax[2] * ax[2]));
  };
  SHSource src;
  src.what = "rotated ellipsoid";
  src.extent = 0.8;
  std::copy(sh, sh + 3, src.centre_guess);
  src.ray = [&](const double o[3], const double u[3]) { return SdfRay(phi, o, u, 2, 1e-4); };
  SHTemplateOptions opt;
  opt.degree = 12, opt.nodes = 1000, opt.nq = 40;
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(SHTemplateCreateFromSource(src, opt, &t, nullptr), 0);
  const double V = 4 * M_PI / 3 * 0.6 * 0.8;
  EXPECT_NEAR(t->volume, V, 2e-3 * V);
  EXPECT_NEAR(t->inertia[0], V * (0.36 + 0.64) / 5, 5e-3 * t->inertia[0]);
  EXPECT_NEAR(t->inertia[1], V * (1 + 0.36) / 5, 5e-3 * t->inertia[1]);
  EXPECT_NEAR(t->inertia[2], V * (1 + 0.64) / 5, 5e-3 * t->inertia[2]);
  const SHGeometry &G = *static_cast<const SHGeometry *>(t->geometry.get());
  SHMassProperties  mp;
  ASSERT_EQ(SHComputeMassProperties(G, 0, &mp), 0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.centroid[k], 0.0, 1e-10);
  EXPECT_NEAR(mp.inertia[1], 0.0, 1e-10 * V);
  EXPECT_NEAR(mp.inertia[2], 0.0, 1e-10 * V);
  EXPECT_NEAR(mp.inertia[5], 0.0, 1e-10 * V);
  // Tips along body x at +-1, z at +-0.6 (short axis): Phi = 0 there.
  double       g[3];
  const double tip[3] = {1.0, 0, 0}, ztip[3] = {0, 0, 0.6};
  EXPECT_NEAR(SHSdf(G, tip, g), 0.0, 2e-3);
  EXPECT_NEAR(SHSdf(G, ztip, g), 0.0, 2e-3);
  // Nodes: on the surface, weights sum to the area, spread evenly.
  const SurfaceNodes &nd = t->nodes;
  ASSERT_GT(nd.size(), 990);
  double sw = 0, sw2 = 0, worst = 0;
  for (PetscInt i = 0; i < nd.size(); ++i) {
    const double p[3] = {nd.x[i], nd.y[i], nd.z[i]};
    worst = std::max(worst, std::fabs(SHSdf(G, p, g)));
    sw += nd.w[i], sw2 += nd.w[i] * nd.w[i];
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_NEAR(sw, t->surface_area, 1e-10 * t->surface_area);
  const double mean = sw / nd.size(), cv = std::sqrt(sw2 / nd.size() - mean * mean) / mean;
  EXPECT_LT(cv, 0.25);
  EXPECT_GE(nd.clusters.size(), (size_t)(nd.size() / opt.per_cluster));
}

TEST(SHIO, CsvRoundTrip)
{
  const double ax[3] = {1, 0.8, 0.6};
  SHCoeffs     c = FitEllipsoid(ax, 6);
  const double Am[9] = {0.5, 0.1, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0.1, 0.2, 0.3};
  SHGeometry   G = Geometry(c, Am, o);
  ASSERT_EQ(SHWriteCSV("sh_roundtrip.csv", G, "ell"), 0);
  SHCoeffs r;
  double   A2[9], o2[3];
  ASSERT_EQ(SHReadCSV("sh_roundtrip.csv", &r, A2, o2), 0);
  ASSERT_EQ(r.degree, 6);
  for (size_t k = 0; k < c.a.size(); ++k) EXPECT_EQ(r.a[k], c.a[k]);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(A2[k], Am[k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(o2[k], o[k]);
}
