// Morphology descriptors against shapes whose values follow from formulas.
#include <gtest/gtest.h>
#include <reef/morph.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <functional>

using namespace reef;

namespace {

// Voxelises inside(x, y, z) (voxel-centre coordinates relative to the grid centre, in voxels).
Mask Voxelise(std::int64_t n, const std::function<bool(double, double, double)> &inside, double h = 1e-4)
{
  Mask m;
  m.resize({n, n, n}, 0);
  m.h        = h;
  const double c = 0.5 * (n - 1);
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t i = 0; i < n; ++i) m.v[(size_t)m.idx(i, j, k)] = inside(i - c, j - c, k - c);
  return m;
}

Morphology Describe(const Mask &m)
{
  Morphology   d;
  MorphOptions o;
  EXPECT_EQ(MorphCompute(m, nullptr, o, &d, nullptr), 0);
  return d;
}

} // namespace

TEST(Morph, SphereSphericityAndRoundness)
{
  const double R = 20;
  Mask         m = Voxelise(48, [&](double x, double y, double z) { return x * x + y * y + z * z <= R * R; });
  Morphology   d = Describe(m);
  const double h = m.h;
  std::printf("sphere: S=%.4f R=%.4f rins=%.3f ncorn=%d V=%.4g (%.4g) A=%.4g (%.4g) ayx %.4f azx %.4f\n", d.sphericity, d.roundness, d.r_ins / h, d.ncorners,
              d.volume, 4 * M_PI / 3 * std::pow(R * h, 3), d.area, 4 * M_PI * std::pow(R * h, 2), d.a_yx, d.a_zx);
  EXPECT_GT(d.sphericity, 0.97);
  EXPECT_NEAR(d.roundness, 1.0, 0.05);
}

TEST(Morph, CubeSphericityAndRoundness)
{
  const double a = 24; // half side in voxels
  Mask m = Voxelise(60, [&](double x, double y, double z) { return std::fabs(x) < a && std::fabs(y) < a && std::fabs(z) < a; });
  Morphology d = Describe(m);
  const double psi = std::cbrt(36 * M_PI) / 6; // (36 pi V^2)^(1/3) / A for V = s^3, A = 6 s^2
  std::printf("cube: S=%.4f (%.4f) R=%.4f rins=%.3f ncorn=%d\n", d.sphericity, psi, d.roundness, d.r_ins / m.h, d.ncorners);
  EXPECT_NEAR(d.sphericity, psi, 0.02);
  EXPECT_LT(d.roundness, 0.3);
}

TEST(Morph, RoundedCubeRoundness)
{
  const double hs = 18, r = 8; // half side and edge radius (voxels): Wadell roundness r / hs
  Mask m = Voxelise(48, [&](double x, double y, double z) {
    double q[3] = {std::fabs(x) - (hs - r), std::fabs(y) - (hs - r), std::fabs(z) - (hs - r)};
    double s = 0;
    for (double v : q) s += v > 0 ? v * v : 0;
    return std::max({q[0], q[1], q[2]}) <= r && s <= r * r;
  });
  Morphology d = Describe(m);
  std::printf("rounded cube: R=%.4f (%.4f) rins=%.3f ncorn=%d\n", d.roundness, r / hs, d.r_ins / m.h, d.ncorners);
  EXPECT_NEAR(d.roundness, r / hs, 0.06);
}

TEST(Morph, EllipsoidAspectRatios)
{
  const double a = 24, b = 15, c = 9;
  Eigen::Matrix3d Q = (Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  Mask m = Voxelise(56, [&](double x, double y, double z) {
    Eigen::Vector3d p = Q.transpose() * Eigen::Vector3d(x, y, z);
    return (p(0) / a) * (p(0) / a) + (p(1) / b) * (p(1) / b) + (p(2) / c) * (p(2) / c) <= 1;
  });
  Morphology d = Describe(m);
  std::printf("ellipsoid: ayx %.4f (%.4f) azx %.4f (%.4f) L %.2f %.2f %.2f S=%.4f R=%.4f\n", d.a_yx, b / a, d.a_zx, c / a, d.L[0] / m.h, d.L[1] / m.h,
              d.L[2] / m.h, d.sphericity, d.roundness);
  EXPECT_NEAR(d.a_yx, b / a, 0.02 * b / a);
  EXPECT_NEAR(d.a_zx, c / a, 0.02 * c / a);
}

TEST(Morph, ProlateSpheroidRoundness)
{
  const double a = 15, c = 32; // (a, a, c): Wadell roundness a / c
  Mask m = Voxelise(74, [&](double x, double y, double z) { return (x * x + y * y) / (a * a) + z * z / (c * c) <= 1; });
  Morphology d = Describe(m);
  std::printf("prolate: R=%.4f (%.4f) rins=%.3f ncorn=%d\n", d.roundness, a / c, d.r_ins / m.h, d.ncorners);
  EXPECT_NEAR(d.roundness, a / c, 0.12); // the tip's curvature is estimated after smoothing over 2.5 voxels
}
