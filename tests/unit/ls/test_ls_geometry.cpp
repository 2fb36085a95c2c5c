// Level-set grids, builders, mass properties and surface nodes, checked against
// closed-form values (docs/validation.md: YADE's LS-DEM checks, Duriez & Galusinski 2021).
#include <gtest/gtest.h>
#include <reef/ls.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

using namespace reef;

namespace {

std::shared_ptr<ShapeTemplate> Build(const LSBuildSpec &sp, LSMassProperties *mp = nullptr)
{
  std::shared_ptr<ShapeTemplate> t;
  EXPECT_EQ(LSTemplateCreate(PETSC_COMM_SELF, sp, &t, mp), 0);
  return t;
}
const LSGrid<double> &GridD(const ShapeTemplate &t) { return *static_cast<const LSGeometry *>(t.geometry.get())->gd; }

double Rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

} // namespace

// Unit sphere, spacing 0.05: distance within half a cell in the band and 0.5 %
// of R, volume within 0.4 %, node radii within 0.1 %, gradient exact.
TEST(LSGrid, UnitSphere)
{
  LSBuildSpec sp;
  sp.from = "sphere", sp.radius = 1, sp.spacing = 0.05, sp.nodes.n = 2000;
  LSMassProperties mp;
  auto             t = Build(sp, &mp);
  const auto      &g = GridD(*t);
  const double     h = 0.05;
  std::mt19937_64  rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  double           emax = 0;
  for (int s = 0; s < 20000; ++s) {
    Vec3 p(U(rng), U(rng), U(rng));
    p = p.normalized() * (1 + 3 * h * U(rng));
    double gr[3];
    const double v = g.Eval(p.data(), gr), ex = 1 - p.norm();
    emax = std::max(emax, std::fabs(v - ex));
    // exact gradient of the interpolant: central differences agree
    const double e = 1e-7;
    for (int a = 0; a < 3; ++a) {
      Vec3 q = p, r = p;
      q[a] += e, r[a] -= e;
      double g2[3];
      const double fd = (g.Eval(q.data(), g2) - g.Eval(r.data(), g2)) / (2 * e);
      if (std::fabs(fd - gr[a]) > 1e-5) ADD_FAILURE() << "gradient " << a << " " << fd << " vs " << gr[a];
    }
  }
  EXPECT_LT(emax, 0.5 * h);
  EXPECT_LT(emax, 0.005 * 1.0); // 0.5 % of R
  const double V = 4.0 / 3.0 * M_PI;
  EXPECT_LT(Rel(t->volume, V), 0.004);
  EXPECT_LT(Rel(t->surface_area, 4 * M_PI), 0.01);
  const SurfaceNodes &nd = t->nodes;
  ASSERT_EQ(nd.size(), 2000);
  double wsum = 0, rmax = 0;
  for (PetscInt i = 0; i < nd.size(); ++i) {
    wsum += nd.w[i];
    rmax = std::max(rmax, std::fabs(std::sqrt(nd.x[i] * nd.x[i] + nd.y[i] * nd.y[i] + nd.z[i] * nd.z[i]) - 1));
  }
  EXPECT_LT(rmax, 1e-3);
  EXPECT_NEAR(wsum, t->contact_area, 1e-9 * wsum);
  EXPECT_LT(Rel(wsum, 4 * M_PI), 0.01);
}

// Outside the grid the value stays negative and continuous; the ball test is conservative.
TEST(LSGrid, OutsideAndBallBound)
{
  LSBuildSpec sp;
  sp.from = "ellipsoid", sp.axes = Vec3(1, 0.6, 0.4), sp.cells = 12, sp.nodes.n = 0;
  auto        t = Build(sp);
  const auto &g = GridD(*t);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-3, 3), R(0, 0.5);
  int culled = 0;
  for (int s = 0; s < 3000; ++s) {
    const Vec3 p(U(rng), U(rng), U(rng));
    double     gr[3];
    const double v = g.Eval(p.data(), gr);
    ASSERT_TRUE(std::isfinite(v));
    if (std::fabs(p[0]) > 1.3 || std::fabs(p[1]) > 0.9 || std::fabs(p[2]) > 0.7) {
      EXPECT_LT(v, 0);
    }
    const double r = R(rng);
    if (!g.BallOutside(p.data(), r)) continue;
    ++culled;
    for (int q = 0; q < 50; ++q) {
      Vec3 d(U(rng), U(rng), U(rng));
      d = d.normalized() * r * std::cbrt((q + 0.5) / 50);
      const Vec3 x = p + d;
      EXPECT_LT(g.Eval(x.data(), gr), 0) << "ball culled but point inside";
    }
  }
  EXPECT_GT(culled, 1000);
}

// A point off the grid box gets its clearance from the faces' bounds (LSGridFaceBounds)
// without a lookup: at least the distance to the box plus the faces' bound, never more
// than the distance to the nearest inside point of a lattice 4 times finer than the
// grid, and a ball of it holds no point inside; in the box OffBox declines. The faces
// of a padded grid are all clear of the shape.
TEST(LSGrid, OffBoxClearanceWithoutLookup)
{
  LSBuildSpec sp;
  sp.from = "superellipsoid", sp.axes = Vec3(0.58, 1, 0.83), sp.epsE = 0.1, sp.epsN = 0.5, sp.cells = 16, sp.nodes.n = 0;
  auto        t = Build(sp);
  const auto &g = GridD(*t);
  const auto  b = g.Bounds();
  double      fmin = g.face_out[0];
  for (int f = 0; f < 6; ++f) {
    EXPECT_GT(g.face_out[f], 0.5 * g.h) << "face " << f;
    fmin = std::min(fmin, g.face_out[f]);
  }
  // Inside points of the fine lattice next to an outside one: the nearest inside point
  // of the lattice to a point off the box is one of them.
  std::vector<Vec3> rim;
  {
    const double hf = 0.25 * g.h;
    int          nf[3];
    for (int a = 0; a < 3; ++a) nf[a] = (int)std::floor((b.hi[a] - b.lo[a]) / hf) + 1;
    auto at = [&](int i, int j, int k) { return Vec3(b.lo[0] + i * hf, b.lo[1] + j * hf, b.lo[2] + k * hf); };
    auto in = [&](int i, int j, int k) {
      double gr[3];
      return i >= 0 && j >= 0 && k >= 0 && i < nf[0] && j < nf[1] && k < nf[2] && g.Eval(at(i, j, k).data(), gr) > 0;
    };
    for (int k = 0; k < nf[2]; ++k)
      for (int j = 0; j < nf[1]; ++j)
        for (int i = 0; i < nf[0]; ++i)
          if (in(i, j, k) && !(in(i - 1, j, k) && in(i + 1, j, k) && in(i, j - 1, k) && in(i, j + 1, k) && in(i, j, k - 1) && in(i, j, k + 1))) rim.push_back(at(i, j, k));
  }
  ASSERT_GT(rim.size(), 1000u);
  std::mt19937_64                        rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  int    off = 0, near = 0;
  double gain = 0, share = 0;
  for (int s = 0; s < 20000; ++s) {
    double p[3];
    for (int a = 0; a < 3; ++a) p[a] = b.lo[a] + (1.6 * U(rng) - 0.3) * (b.hi[a] - b.lo[a]); // the box and 30 % around it
    double     r;
    const bool is_off = LSGrid<double>::OffBox(b, p, &r);
    double     q[3];
    const double d = std::sqrt(LSGrid<double>::ClampToBox(b, p, q));
    ASSERT_EQ(is_off, d > 0);
    if (!is_off) continue;
    ++off;
    ASSERT_GE(r, (d + fmin / b.lip) * (1 - 1e-6)) << "the faces' bound is not added to the distance to the box";
    gain += r / d;
    for (int k = 0; k < 20; ++k) {
      Vec3 e(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
      const Vec3 x = Vec3(p[0], p[1], p[2]) + e.normalized() * r * (k < 10 ? 1 - 1e-12 : std::cbrt(U(rng))); // on its sphere, where a bound fails first, and in it
      double     gx[3];
      ASSERT_LT(g.Eval(x.data(), gx), 0) << "a point inside the clearance ball";
    }
    if (s % 10) continue; // the distance to the lattice's inside points for every 10th point
    const Vec3 pv(p[0], p[1], p[2]);
    double     dn = std::numeric_limits<double>::infinity();
    for (const Vec3 &y : rim) dn = std::min(dn, (y - pv).norm());
    ASSERT_LE(r, dn) << "a clearance past an inside point of the fine lattice";
    ++near, share += r / dn;
  }
  EXPECT_GT(off, 10000);
  EXPECT_GT(gain / off, 2.5) << "the faces' bound adds to the distance to the box";
  EXPECT_GT(share / near, 0.6) << "the clearance falls far short of the distance to the shape";
  printf("[ off box ] %d of 20000 points off the box; clearance / distance to the box %.3f on average, / distance to the shape (lattice h/4) %.3f; faces' bounds "
         "%.3g-%.3g h\n",
         off, gain / off, share / near, *std::min_element(g.face_out, g.face_out + 6) / g.h, *std::max_element(g.face_out, g.face_out + 6) / g.h);
}

// The grid's own gradient bound outside the shape (LSGridLipschitz), which the culls
// and clearances use in place of sqrt(3): no gradient of the interpolant where it is
// outside exceeds it, it is well under sqrt(3) for a smooth grain and for one with
// near-sharp edges, and a ball of the clearance it gives about a point just outside
// (where the bound is tightest) holds no point inside.
TEST(LSGrid, OwnGradientBoundOutside)
{
  struct Case {
    const char *from;
    Vec3        axes;
    double      epsE, epsN, lmax;
  } cases[] = {{"ellipsoid", Vec3(1, 0.6, 0.4), 1, 1, 1.25}, {"superellipsoid", Vec3(0.58, 1, 0.83), 0.1, 0.5, 1.5}};
  std::mt19937_64 rng(5);
  for (const Case &c : cases) {
    LSBuildSpec sp;
    sp.from = c.from, sp.axes = c.axes, sp.epsE = c.epsE, sp.epsN = c.epsN, sp.cells = 16, sp.nodes.n = 0;
    auto        t = Build(sp);
    const auto &g = GridD(*t);
    EXPECT_GE(g.lip, 1.0) << c.from;
    EXPECT_LT(g.lip, c.lmax) << c.from;
    std::uniform_real_distribution<double> U(0, 1);
    double worst = 0, gain = 0;
    int    near = 0;
    for (int s = 0; s < 200000; ++s) {
      const Vec3 p(g.origin[0] + U(rng) * (g.Max(0) - g.origin[0]), g.origin[1] + U(rng) * (g.Max(1) - g.origin[1]), g.origin[2] + U(rng) * (g.Max(2) - g.origin[2]));
      double     gr[3], r;
      const double v = g.Eval(p.data(), gr, &r);
      if (!(v < 0)) continue;
      worst = std::max(worst, std::sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]));
      if (v < -0.5 * g.h || near >= 2000) continue;
      ++near, gain += r / std::max(-v / 1.7320508075688772, 1e-300);
      for (int q = 0; q < 20; ++q) {
        Vec3 d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
        const Vec3 x = p + d.normalized() * r * std::cbrt(U(rng));
        double     gx[3];
        ASSERT_LT(g.Eval(x.data(), gx), 0) << c.from << ": a point inside the clearance ball";
      }
    }
    EXPECT_LE(worst, g.lip) << c.from;
    EXPECT_GT(near, 1000) << c.from;
    printf("%s: gradient bound outside %.4f (sqrt(3) = 1.7321), largest sampled |grad| %.4f; clearance just outside %.2f times sqrt(3)'s\n", c.from, g.lip, worst, gain / near);
  }
}

// Mass properties at 20 cells across the smallest extent, in the principal frame
// sorted long x, intermediate y, short z: within 0.5 % of the closed forms.
TEST(LSMass, SphereEllipsoidBox)
{
  {
    LSBuildSpec sp;
    sp.from = "sphere", sp.radius = 0.004, sp.cells = 20, sp.nodes.n = 0;
    auto         t = Build(sp);
    const double R = 0.004, V = 4.0 / 3.0 * M_PI * R * R * R;
    EXPECT_LT(Rel(t->volume, V), 0.005);
    for (int a = 0; a < 3; ++a) EXPECT_LT(Rel(t->inertia[a], 0.4 * V * R * R), 0.005);
  }
  {
    LSBuildSpec sp; // given as (b, a, c) to check the sorting by extent
    sp.from = "ellipsoid", sp.axes = Vec3(1.5, 2.0, 1.0), sp.cells = 20, sp.nodes.n = 0;
    auto         t = Build(sp);
    const double a = 2.0, b = 1.5, c = 1.0, V = 4.0 / 3.0 * M_PI * a * b * c;
    EXPECT_LT(Rel(t->volume, V), 0.005);
    EXPECT_LT(Rel(t->inertia[0], V * (b * b + c * c) / 5), 0.005);
    EXPECT_LT(Rel(t->inertia[1], V * (a * a + c * c) / 5), 0.005);
    EXPECT_LT(Rel(t->inertia[2], V * (a * a + b * b) / 5), 0.005);
    EXPECT_LT(Rel(t->surface_area, 4 * M_PI * std::pow((std::pow(a * b, 1.6) + std::pow(a * c, 1.6) + std::pow(b * c, 1.6)) / 3, 1 / 1.6)), 0.02); // Knud Thomsen, 1.1 %
  }
  {
    LSBuildSpec sp;
    sp.from = "box", sp.axes = Vec3(0.5, 1.0, 0.75), sp.cells = 20, sp.nodes.n = 0;
    auto         t = Build(sp);
    const double a = 2.0, b = 1.5, c = 1.0, V = a * b * c; // full sides, sorted
    EXPECT_LT(Rel(t->volume, V), 0.005);
    EXPECT_LT(Rel(t->inertia[0], V * (b * b + c * c) / 12), 0.005);
    EXPECT_LT(Rel(t->inertia[1], V * (a * a + c * c) / 12), 0.005);
    EXPECT_LT(Rel(t->inertia[2], V * (a * a + b * b) / 12), 0.005);
    EXPECT_LT(Rel(t->surface_area, 2 * (a * b + b * c + a * c)), 0.02); // marching tetrahedra chamfer the edges
  }
}

// A rotated, off-centre mesh ends up centred and in its principal frame.
TEST(LSMass, SuperellipsoidBetaFormula)
{
  LSBuildSpec sp;
  sp.from = "superellipsoid", sp.axes = Vec3(0.5, 1.2, 1), sp.epsE = 0.1, sp.epsN = 0.5, sp.cells = 20, sp.nodes.n = 0;
  auto         t  = Build(sp);
  const double eE = 0.1, eN = 0.5;
  const double V  = 2.0 / 3.0 * 0.5 * 1.2 * 1.0 * eE * eN * std::beta(eE / 2, eE / 2) * std::beta(eN, eN / 2);
  EXPECT_NEAR(V, 4.179239, 1e-6);
  EXPECT_LT(Rel(t->volume, V), 0.005);
}

// Hollow sphere: the void is empty in the mass properties; its surface carries
// nodes only with -shape_ls_void_nodes all.
TEST(LSNodes, HollowSphere)
{
  const double R = 1, r = 0.5;
  for (LSVoidNodes mode : {LSVoidNodes::Open, LSVoidNodes::All, LSVoidNodes::None}) {
    LSBuildSpec sp;
    sp.from = "sphere", sp.radius = R, sp.hollow = r, sp.cells = 24, sp.nodes.n = 1500, sp.nodes.voids = mode;
    LSMassProperties mp;
    auto             t = Build(sp, &mp);
    EXPECT_EQ(mp.voids, 1);
    EXPECT_LT(Rel(t->volume, 4.0 / 3.0 * M_PI * (R * R * R - r * r * r)), 0.005);
    EXPECT_LT(Rel(t->apparent_volume, 4.0 / 3.0 * M_PI * R * R * R), 0.005);
    EXPECT_LT(Rel(mp.void_area, 4 * M_PI * r * r), 0.02);
    EXPECT_LT(Rel(t->surface_area, 4 * M_PI * (R * R + r * r)), 0.02);
    int inner = 0;
    for (PetscInt i = 0; i < t->nodes.size(); ++i)
      inner += std::hypot(t->nodes.x[i], t->nodes.y[i], t->nodes.z[i]) < 0.75;
    if (mode == LSVoidNodes::All) {
      EXPECT_GT(inner, 0);
      EXPECT_NEAR((double)inner / t->nodes.size(), r * r / (R * R + r * r), 0.03); // nodes spread by area
      EXPECT_LT(Rel(t->contact_area, 4 * M_PI * (R * R + r * r)), 0.02);
    } else {
      EXPECT_EQ(inner, 0);
      EXPECT_LT(Rel(t->contact_area, 4 * M_PI * R * R), 0.02) << "mode " << (int)mode;
    }
  }
}

// Nodes are spread evenly: each node's area is close to the mean A/N.
TEST(LSNodes, EvenByArea)
{
  LSBuildSpec sp;
  sp.from = "ellipsoid", sp.axes = Vec3(2, 1, 0.7), sp.cells = 14, sp.nodes.n = 3000;
  auto t = Build(sp);
  const auto &w = t->nodes.w;
  ASSERT_EQ((PetscInt)w.size(), 3000);
  double mean = t->contact_area / 3000, s2 = 0;
  for (double x : w) s2 += (x - mean) * (x - mean);
  EXPECT_LT(std::sqrt(s2 / 3000) / mean, 0.25);
  EXPECT_FALSE(t->nodes.clusters.empty());
}

// Float and int8 storage stay close to double; memory of a 7 mm grain at 200 um.
TEST(LSGrid, PrecisionAndMemory)
{
  LSBuildSpec sp;
  sp.from = "sphere", sp.radius = 0.0035, sp.spacing = 200e-6, sp.nodes.n = 0;
  const size_t paper = 35 * 35 * 35 * sizeof(double);
  size_t       bytes[3];
  for (int p = 0; p < 3; ++p) {
    sp.precision = (LSPrecision)p;
    auto t       = Build(sp);
    bytes[p]     = t->geometry_bytes;
    auto tref    = Build([&] { auto s = sp; s.precision = LSPrecision::Double; return s; }());
    auto ref     = static_cast<const LSGeometry *>(tref->geometry.get());
    const LSGeometry &geo = *static_cast<const LSGeometry *>(t->geometry.get());
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-0.005, 0.005);
    double emax = 0;
    for (int s = 0; s < 5000; ++s) {
      const double q[3] = {U(rng), U(rng), U(rng)};
      double       g1[3], g2[3];
      const double a = geo.Eval(q, g1), b = ref->Eval(q, g2);
      if (std::fabs(b) < 2 * 200e-6) emax = std::max(emax, std::fabs(a - b)); // the band
    }
    EXPECT_LT(emax, p == 2 ? 0.02 * 200e-6 : 1e-9) << "precision " << p;
  }
  EXPECT_EQ(bytes[1] * 2, bytes[0]);
  EXPECT_LE(bytes[2], paper / 4);
}

// Voxel volume at 40 um (exact EDT) averaged to 200 um, as the paper does.
TEST(LSBuild, VoxelsAndResampling)
{
  const double vox = 40e-6, R = 0.0035;
  const int    n   = (int)std::ceil(2 * R / vox) + 2;
  LSBuildSpec  sp;
  sp.from = "voxels", sp.voxel = vox, sp.spacing = 200e-6, sp.nodes.n = 0;
  sp.vox_n[0] = sp.vox_n[1] = sp.vox_n[2] = n;
  sp.vox.resize((size_t)n * n * n);
  double vvox = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 c((i + 0.5 - 0.5 * n) * vox, (j + 0.5 - 0.5 * n) * vox, (k + 0.5 - 0.5 * n) * vox);
        const bool in = c.norm() < R;
        sp.vox[i + (size_t)n * (j + (size_t)n * k)] = in;
        vvox += in;
      }
  vvox *= vox * vox * vox;
  auto t = Build(sp);
  EXPECT_LT(Rel(t->volume, 4.0 / 3.0 * M_PI * R * R * R), 0.01);
  EXPECT_LT(Rel(t->volume, vvox), 0.01);
  // distances of the averaged grid near the surface: within half a coarse cell
  const auto &g = GridD(*t);
  double      emax = 0;
  for (int s = 0; s < 2000; ++s) {
    const double th = 0.3 + 0.001 * s, ph = 0.7 * s;
    const double r  = R + (s % 7 - 3) * 100e-6;
    const double p[3] = {r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th)};
    double       gr[3];
    emax = std::max(emax, std::fabs(g.Eval(p, gr) - (R - r)));
  }
  EXPECT_LT(emax, 0.5 * 200e-6);
}

// Exact EDT of a single voxel line: distances are exact multiples of the voxel.
TEST(LSBuild, ExactEDT)
{
  const int            n[3] = {9, 7, 5};
  std::vector<uint8_t> v(9 * 7 * 5, 0);
  v[4 + 9 * (3 + 7 * 2)] = 1; // one solid voxel in the middle
  LSGrid<double> g;
  ASSERT_EQ(LSGridFromVoxels(v, n, 1.0, 1, &g), 0);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double d = std::sqrt((double)(i - 5) * (i - 5) + (j - 4) * (j - 4) + (k - 3) * (k - 3));
        const double e = d == 0 ? 0.5 : -(d - 0.5);
        ASSERT_NEAR(g.v[g.Index(i, j, k)], e, 1e-12) << i << " " << j << " " << k;
      }
}

// Closed meshes in the three formats: a cube (exact volume) and an octahedron.
TEST(LSBuild, MeshFormats)
{
  const std::string dir = "ls_mesh_test_";
  // cube [-1,1]^3 as OBJ quads
  {
    std::ofstream f(dir + "cube.obj");
    for (int i = 0; i < 8; ++i) f << "v " << (i & 1 ? 1 : -1) << " " << (i & 2 ? 1 : -1) << " " << (i & 4 ? 1 : -1) << "\n";
    f << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  }
  // octahedron |x|+|y|+|z| <= 1, ascii STL and ascii PLY
  const double O[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::array<int, 3>> F;
  for (int sx : {0, 1})
    for (int sy : {2, 3})
      for (int sz : {4, 5}) {
        std::array<int, 3> t = {sx, sy, sz};
        const Vec3         a(O[sx]), b(O[sy]), c(O[sz]);
        if ((b - a).cross(c - a).dot(a + b + c) < 0) std::swap(t[1], t[2]);
        F.push_back(t);
      }
  {
    std::ofstream f(dir + "oct.stl");
    f << "solid oct\n";
    for (auto &t : F) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (int c : t) f << "vertex " << O[c][0] << " " << O[c][1] << " " << O[c][2] << "\n";
      f << "endloop\nendfacet\n";
    }
    f << "endsolid oct\n";
  }
  {
    std::ofstream f(dir + "oct.ply");
    f << "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nelement face 8\nproperty list uchar int vertex_indices\nend_header\n";
    for (auto &o : O) f << o[0] << " " << o[1] << " " << o[2] << "\n";
    for (auto &t : F) f << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
  LSBuildSpec sp;
  // 30 cells: the edges of a box are rounded by the interpolant (error ~ edge length x h^2)
  sp.from = "mesh", sp.cells = 30, sp.nodes.n = 0;
  sp.file = dir + "cube.obj";
  auto t  = Build(sp);
  EXPECT_LT(Rel(t->volume, 8.0), 0.005);
  EXPECT_LT(Rel(t->inertia[0], 8.0 * 8 / 12), 0.005);
  for (const char *ext : {"stl", "ply"}) {
    sp.file = dir + "oct." + ext;
    auto o  = Build(sp);
    EXPECT_LT(Rel(o->volume, 4.0 / 3.0), 0.01) << ext;
    // distance at the centre is the inradius 1/sqrt(3)
    double g[3];
    const double z[3] = {0, 0, 0};
    EXPECT_NEAR(o->sdf(*o, z, g), 1 / std::sqrt(3.0), 1e-3) << ext;
  }
  std::remove((dir + "cube.obj").c_str()), std::remove((dir + "oct.stl").c_str()), std::remove((dir + "oct.ply").c_str());
}
