// Node patches (-contact_node_patches): the osculating spheres fitted to an LS
// template, the partition of unity of their weights, and a wall that sees an LS
// sphere as the exact sphere at any orientation (docs/contact.md).
#include <gtest/gtest.h>
#include "lstest.hpp"

#include <reef/private/narrowphase.hpp>

#include <cmath>
#include <random>

using namespace reef;

namespace {

// Sum over every node of omega_i(q).
double WeightSum(const NodePatches &P, const SurfaceNodes &nd, const Vec3 &q)
{
  double s = 0;
  double g[3];
  for (PetscInt i = 0; i < nd.size(); ++i) s += NodePatchWeightGrad(P, nd, i, q.data(), g);
  return s;
}

// The grain t (its patches P, or none) at x with rotation Rot against the floor
// z = 0 through the wall kernel and the law: the force and torque on the grain
// and the contact energy.
struct WallOut {
  Vec3   f, tb;
  double pe;
};
WallOut WallPair(const ContactLaw &law, const ShapeTemplate &t, const NodePatches *P, const Vec3 &x, const Mat3 &Rot)
{
  static const double  nz[3] = {0, 0, 1};
  static ShapeTemplate plane = PlaneTemplate("floor", nz);
  std::vector<ContactPair> pairs(1);
  pairs[0].gid_a = -1, pairs[0].gid_b = 0;
  std::vector<BodyState> st(2);
  BodyState             &A = st[0], &B = st[1];
  for (int c = 0; c < 9; ++c) A.R[c] = (c % 4 == 0) ? 1 : 0;
  A.x[0] = x[0], A.x[1] = x[1], A.x[2] = 0, A.mass = 0, A.size = A.radius = 0, A.shape = &plane; // the plane's origin below the grain
  for (int a = 0; a < 3; ++a) {
    B.x[a] = x[a];
    for (int b = 0; b < 3; ++b) B.R[3 * a + b] = Rot(a, b);
  }
  B.mass = 1e-3, B.size = t.equivalent_diameter, B.radius = 0.5 * B.size, B.shape = &t, B.patches = P;
  Intrusions     rec;
  NarrowInput    in{&pairs, &st};
  const PetscInt jobs[1] = {0};
  IntrudeKernel<PlaneEval>(in, jobs, 1, rec);
  ContactWork wk;
  wk.pairs = &pairs, wk.rec = &rec, wk.state = &st;
  EXPECT_EQ(law.ComputeForces(wk), 0);
  return {Vec3(pairs[0].f), Vec3(pairs[0].tb), wk.potential_energy};
}

} // namespace

// The grid holds the sphere's distance at its nodes, which the fit reproduces:
// every node carries the sphere itself.
TEST(NodePatches, EveryNodeOfASphereCarriesTheSphere)
{
  const double R = 0.004;
  auto         t = Template("sphere", R, 1000);
  NodePatches  P;
  ASSERT_EQ(NodePatchesBuild(*t, &P), 0);
  EXPECT_EQ(P.npatch, t->nodes.size());
  double cmax = 0, kmax = 0;
  for (PetscInt i = 0; i < t->nodes.size(); ++i) cmax = std::max(cmax, Vec3(P.cx[i], P.cy[i], P.cz[i]).norm()), kmax = std::max(kmax, std::fabs(P.kappa[i] * R - 1));
  printf("sphere: centres within %.3g m of the centroid, |kappa R - 1| <= %.3g, margin %.3g m\n", cmax, kmax, P.margin);
  EXPECT_LT(cmax, 1e-9 * R);
  EXPECT_LT(kmax, 1e-9);
  // The margin covers the sag of a support (h^2 / 2R, h = 1.6 node spacings) and the nodes' offset from the sphere.
  EXPECT_GT(P.margin, 0.5 * 1.6 * 1.6 * (4 * M_PI * R * R / 1000) / (2 * R));
  EXPECT_LT(P.margin, 0.1 * R);
}

// The weights of a point add to 1 wherever some node's support holds it: every
// node whose support reaches the point lists every other such node.
TEST(NodePatches, WeightsAreAPartitionOfUnity)
{
  for (const char *from : {"sphere", "ellipsoid"}) {
    auto        t = Template(from, 0.004, 600, std::string(from) == "ellipsoid" ? Vec3(0.006, 0.0045, 0.00375) : Vec3::Zero());
    NodePatches P;
    ASSERT_EQ(NodePatchesBuild(*t, &P), 0);
    std::mt19937                     rng(7);
    std::normal_distribution<double> N01;
    double                           worst = 0;
    int                              covered = 0;
    for (int k = 0; k < 400; ++k) {
      // A point near the surface: a node moved by up to a support radius.
      const PetscInt i = (PetscInt)(rng() % t->nodes.size());
      const Vec3     q = Vec3(t->nodes.x[i], t->nodes.y[i], t->nodes.z[i]) + 0.8 / std::sqrt(P.h2inv[i]) * Vec3(N01(rng), N01(rng), N01(rng)).normalized() * (rng() % 1000) / 1000.0;
      const double   s = WeightSum(P, t->nodes, q);
      if (s == 0) continue;
      ++covered, worst = std::max(worst, std::fabs(s - 1));
    }
    printf("%s: |sum of weights - 1| <= %.3g over %d points\n", from, worst, covered);
    EXPECT_GT(covered, 390);
    EXPECT_LT(worst, 1e-12);
  }
}

// No sphere fits a box's faces (flat) or its edges and corners, nor an
// ellipsoid's anisotropic surface to 1e-6 of its size (neighbouring spheres would
// differ by microns, far more than a resting depth): they keep their point nodes,
// so they behave as without patches. A sphere's grid stored as floats still fits.
TEST(NodePatches, OnlySphericalSurfacesGetPatches)
{
  NodePatches P;
  auto        box = Template("box", 0.004, 2000, Vec3(0.0045, 0.0045, 0.0045), 24);
  ASSERT_EQ(NodePatchesBuild(*box, &P), 0);
  EXPECT_EQ(P.npatch, 0);
  EXPECT_EQ(P.margin, 0);
  auto ell = Template("ellipsoid", 0.004, 2000, Vec3(0.006, 0.0045, 0.00375), 30);
  ASSERT_EQ(NodePatchesBuild(*ell, &P), 0);
  EXPECT_EQ(P.npatch, 0);
  LSBuildSpec sp;
  sp.from = "sphere", sp.radius = 0.004, sp.cells = 20, sp.nodes.n = 1000, sp.precision = LSPrecision::Float;
  std::shared_ptr<ShapeTemplate> fl;
  ASSERT_EQ(LSTemplateCreate(PETSC_COMM_SELF, sp, &fl), 0);
  ASSERT_EQ(NodePatchesBuild(*fl, &P), 0);
  EXPECT_EQ(P.npatch, fl->nodes.size());
}

// An LS sphere pressed delta into a wall, at random orientations and places:
// with patches the feng force and energy are the closed form of a sphere on a
// plane (the law's analytic pair), to round-off, and the force passes through
// the centre; the point nodes give a force that depends on the orientation.
TEST(NodePatches, AWallSeesTheExactSphereAtAnyOrientation)
{
  const double R = 0.004, kn = 2e5, cs = 100, delta = 2e-7;
  auto         t = Template("sphere", R, 1000);
  NodePatches  P;
  ASSERT_EQ(NodePatchesBuild(*t, &P), 0);
  auto          law = Feng("patch_", kn, 0, 0);
  const double  dn = t->equivalent_diameter, X = cs * delta / dn;
  const double  F0 = 4 * R / dn * kn * delta * X / std::sqrt(1 + X * X);
  const double  E0 = 4 * R / dn * kn * (dn / cs) * (dn / cs) * 0.5 * (X * std::sqrt(1 + X * X) - std::asinh(X));
  std::mt19937  rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  double        ferr[2] = {0, 0}, eerr = 0, terr = 0;
  for (int k = 0; k < 50; ++k) {
    const Mat3 Rot = Eigen::AngleAxisd(M_PI * U(rng), Vec3(U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
    const Vec3 x(U(rng) * 0.01, U(rng) * 0.01, R - delta);
    for (int patches = 0; patches < 2; ++patches) {
      const WallOut o = WallPair(*law, *t, patches ? &P : nullptr, x, Rot);
      ferr[patches]   = std::max(ferr[patches], std::fabs(o.f[2] / F0 - 1));
      if (patches) {
        eerr = std::max(eerr, std::fabs(o.pe / E0 - 1));
        terr = std::max(terr, o.tb.norm() / (F0 * R));
        EXPECT_LT(std::hypot(o.f[0], o.f[1]), 1e-12 * F0);
      }
    }
  }
  printf("sphere on a wall, delta %.3g m: |F/F0 - 1| <= %.3g with patches (energy %.3g, torque %.3g F R), %.3g with point nodes\n", delta, ferr[1], eerr, terr, ferr[0]);
  EXPECT_LT(ferr[1], 1e-9);
  EXPECT_LT(eerr, 1e-9);
  EXPECT_LT(terr, 1e-9);
  EXPECT_GT(ferr[0], 0.1); // a polyhedron of nodes: its lowest node, not the sphere
}

// Where patches meet point nodes (here: the nodes of one half of a sphere made
// points) the weights of the patches no longer add to 1 and turn with the grain.
// The force and torque of the law, with the weights' couple, are then still
// the gradient of the energy it reports (central differences), so the contact
// conserves energy.
TEST(NodePatches, ForceAndTorqueAreTheGradientOfTheEnergyWherePatchesMeetPoints)
{
  const double R = 0.004;
  auto         t = Template("sphere", R, 1000);
  NodePatches  P;
  ASSERT_EQ(NodePatchesBuild(*t, &P), 0);
  for (PetscInt i = 0; i < t->nodes.size(); ++i)
    if (t->nodes.z[i] > 0) P.kappa[i] = 0;
  auto law = Feng("grad_", 2e5, 0, 0);
  // Energy, force and torque on the sphere with rotation Rot, centre at height z.
  auto eval = [&](const Mat3 &Rot, double z, Vec3 *F, Vec3 *T) {
    const WallOut o = WallPair(*law, *t, &P, Vec3(0, 0, z), Rot);
    if (F) *F = o.f, *T = o.tb;
    return o.pe;
  };
  double worst = 0;
  int    cases = 0;
  for (double tilt : {1.45, 1.5, 1.55, 1.6, 1.65}) // the boundary between patches and points near the bottom
    for (double depth : {5e-7, 3e-6}) {
      const Mat3   R0 = Eigen::AngleAxisd(tilt, Vec3::UnitX()).toRotationMatrix();
      const double z  = R - depth;
      Vec3         F, T;
      const double E  = eval(R0, z, &F, &T);
      ASSERT_GT(E, 0);
      const double eps = 1e-7, h = 1e-10;
      Vec3         Tfd;
      for (int a = 0; a < 3; ++a) {
        const Mat3 Rp = Eigen::AngleAxisd(eps, Vec3::Unit(a)).toRotationMatrix() * R0, Rm = Eigen::AngleAxisd(-eps, Vec3::Unit(a)).toRotationMatrix() * R0;
        Tfd[a] = -(eval(Rp, z, nullptr, nullptr) - eval(Rm, z, nullptr, nullptr)) / (2 * eps);
      }
      const double Ffd = -(eval(R0, z + h, nullptr, nullptr) - eval(R0, z - h, nullptr, nullptr)) / (2 * h);
      const double scale = F.norm() * R;
      worst = std::max({worst, (T - Tfd).norm() / scale, std::fabs(F[2] - Ffd) / F.norm()});
      ++cases;
      if (tilt == 1.55 && depth == 5e-7) printf("tilt %.2f, depth %.2g: torque %.4g %.4g %.4g, from the energy %.4g %.4g %.4g N m\n", tilt, depth, T[0], T[1], T[2], Tfd[0], Tfd[1], Tfd[2]);
    }
  printf("patches meeting points: force and torque within %.3g (of F and F R) of the energy's gradient over %d cases\n", worst, cases);
  EXPECT_LT(worst, 1e-4);
}

// Every point of a sphere lies in some patch's support: a point no weight
// covers would carry no force, and a grain resting on it would sink through
// the wall. Uneven node sets included (few nodes, coarse grids, SH nodes).
TEST(NodePatches, TheSupportsCoverTheSurface)
{
  for (auto [nodes, cells] : {std::pair<PetscInt, PetscInt>{12, 20}, {60, 8}, {300, 20}, {1000, 20}, {6000, 24}}) {
    auto        t = Template("sphere", 0.004, nodes, Vec3::Zero(), cells);
    NodePatches P;
    ASSERT_EQ(NodePatchesBuild(*t, &P), 0);
    std::mt19937                     rng(5);
    std::normal_distribution<double> N01;
    int                              holes = 0;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 q = 0.004 * Vec3(N01(rng), N01(rng), N01(rng)).normalized();
      if (WeightSum(P, t->nodes, q) == 0) ++holes;
    }
    printf("%d nodes, %d cells: %d of 20000 points on the sphere outside every support\n", (int)nodes, (int)cells, holes);
    EXPECT_EQ(holes, 0);
  }
}
