// The narrow phase's node lists (-narrow_coherence, docs/contact-cost.md) are
// exact: along any motion, a pair side served from its list gives the records
// of the full scan, bit for bit. Two elongated level-set grains are moved
// through and out of contact with steps from a few microns to half a
// millimetre and turns of up to 0.1 rad, so that lists are served, used up,
// remade and their clearances renewed; once sliding, once turning. A third
// grain spins in place so that its tips sweep into the other's tip: only the
// rotational part of the lists' motion bound covers that.
#include <gtest/gtest.h>
#include <reef/ls.hpp>
#include <reef/private/lseval.hpp>

#include <cmath>
#include <cstdint>

using namespace reef;

namespace {

std::shared_ptr<ShapeTemplate> Ellipsoid(double a, double b, double c, PetscInt nodes)
{
  LSBuildSpec sp;
  sp.from = "ellipsoid", sp.axes = Vec3(a, b, c), sp.cells = 24, sp.nodes.n = nodes;
  std::shared_ptr<ShapeTemplate> t;
  EXPECT_EQ(LSTemplateCreate(PETSC_COMM_SELF, sp, &t), 0);
  return t;
}

BodyState State(const ShapeTemplate &t, const Vec3 &x, const Mat3 &R, const Vec3 &v, const Vec3 &w)
{
  BodyState s;
  for (int a = 0; a < 3; ++a) s.x[a] = x[a], s.v[a] = v[a], s.w[a] = w[a];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) s.R[3 * a + b] = R(a, b);
  s.mass = 1, s.shape = &t, s.size = t.equivalent_diameter, s.radius = 0.5 * s.size, s.E = s.nu = 0;
  return s;
}

bool SameRecords(const Intrusions &a, const Intrusions &b)
{
  return a.node == b.node && a.d == b.d && a.n == b.n && a.p == b.p && a.w == b.w && a.g == b.g; // exact comparison
}

// Every node of each body evaluated in the other's grid, with the kernel's placement
// (q = M x + t): its records' nodes and depths, in the kernel's order. The full scan's
// culls and its skip of nodes off the grid box must leave exactly these.
void EveryNode(const std::vector<BodyState> &bodies, std::vector<PetscInt> &node, std::vector<double> &depth)
{
  node.clear(), depth.clear();
  for (int dir = 0; dir < 2; ++dir) {
    const BodyState &O = bodies[dir], &I = bodies[1 - dir];
    const auto      &g = *static_cast<const LSGeometry *>(O.shape->geometry.get())->gd;
    double           M[9], t[3];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) M[3 * a + b] = O.R[0 + a] * I.R[0 + b] + O.R[3 + a] * I.R[3 + b] + O.R[6 + a] * I.R[6 + b];
      t[a] = O.R[0 + a] * (I.x[0] - O.x[0]) + O.R[3 + a] * (I.x[1] - O.x[1]) + O.R[6 + a] * (I.x[2] - O.x[2]);
    }
    const SurfaceNodes &nd = I.shape->nodes;
    for (PetscInt i = 0; i < nd.size(); ++i) {
      const double x = nd.x[i], y = nd.y[i], z = nd.z[i];
      const double q[3] = {M[0] * x + M[1] * y + M[2] * z + t[0], M[3] * x + M[4] * y + M[5] * z + t[1], M[6] * x + M[7] * y + M[8] * z + t[2]};
      double       gr[3];
      const double phi = g.Eval(q, gr);
      if (phi > 0 && gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2] > 0) node.push_back(dir == 0 ? i : -1 - i), depth.push_back(phi);
    }
  }
}

// One step of a pair side by side through its lists and through the full scan:
// the number of records, or -1 (with the failure reported) when they differ.
PetscInt ListsAgainstFullScan(const std::vector<BodyState> &bodies, NarrowCache &cache, NarrowStats &st_list, NarrowStats &st_full, double dt, PetscInt step)
{
  const PetscInt           jobs[2] = {0, 1};
  std::vector<ContactPair> p_list(1), p_full(1);
  p_list[0].cache = &cache;
  Intrusions  r_list, r_full;
  NarrowInput in_list{&p_list, &bodies, &st_list, dt}, in_full{&p_full, &bodies, &st_full, dt};
  LSIntrudeKernel(in_list, jobs, 2, r_list);
  LSIntrudeKernel(in_full, jobs, 2, r_full);
  bool same = SameRecords(r_list, r_full);
  for (int k = 0; k < 2; ++k) same = same && p_list[0].end[k] - p_list[0].begin[k] == p_full[0].end[k] - p_full[0].begin[k];
  EXPECT_TRUE(same) << "step " << step << ": " << r_list.size() << " records from the lists, " << r_full.size() << " from the full scan";
  if (step % 8 == 0) { // and the full scan's are those of evaluating every node
    std::vector<PetscInt> node;
    std::vector<double>   depth;
    EveryNode(bodies, node, depth);
    const bool every = node == r_full.node && depth == r_full.d;
    EXPECT_TRUE(every) << "step " << step << ": " << r_full.size() << " records from the full scan, " << node.size() << " from every node";
    same = same && every;
  }
  return same ? r_full.size() : -1;
}

} // namespace

// hop, hop_turn: the largest jump of B (m) and turn (rad); 5 % of steps jump.
static void Wander(double hop, double hop_turn, double step, double turn)
{
  auto ta = Ellipsoid(0.006, 0.003, 0.002, 2000), tb = Ellipsoid(0.005, 0.0035, 0.0025, 1500);
  const double dt = 1e-5;
  uint64_t     z  = 0x9E3779B97F4A7C15ull;
  auto         U  = [&]() { z ^= z << 13, z ^= z >> 7, z ^= z << 17; return (double)(z >> 11) * (1.0 / 9007199254740992.0); };
  NarrowCache  cache;
  NarrowStats  st_list, st_full;
  Vec3         x = Vec3(0.0105, 0.001, 0.0005), w = Vec3::Zero();
  Vec3         rv = Vec3(0, 0, 0.3);
  Mat3         R  = Eigen::AngleAxisd(0.3, Vec3(0, 0, 1)).toRotationMatrix();
  PetscInt     touching = 0, nsteps = 3000, records = 0;
  for (PetscInt s = 0; s < nsteps; ++s) {
    // B wanders about A's tip: mostly small steps, now and then a jump; pulled back
    // towards a distance where the two surfaces overlap by up to ~0.3 mm.
    const bool   jump = U() < 0.05;
    const double h    = (jump ? hop : step) * U();
    Vec3         d(U() - 0.5, U() - 0.5, U() - 0.5);
    d = h * d.normalized() + 0.02 * (Vec3(0.0105, 0.001, 0.0005) - x);
    // The orientation (a rotation vector) wanders too, pulled back the same way.
    const Vec3 th = (jump ? hop_turn : turn) * Vec3(U() - 0.5, U() - 0.5, U() - 0.5) + 0.02 * (Vec3(0, 0, 0.3) - rv);
    rv += th, x += d, w = th / dt;
    R = Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
    const Vec3             v = d / dt;
    std::vector<BodyState> bodies{State(*ta, Vec3::Zero(), Mat3::Identity(), Vec3::Zero(), Vec3::Zero()), State(*tb, x, R, v, w)};
    const PetscInt n = ListsAgainstFullScan(bodies, cache, st_list, st_full, dt, s);
    ASSERT_GE(n, 0);
    touching += n > 0, records += n;
  }
  // The motion is a real test: contact most of the time, lists served and remade, far fewer
  // evaluations (turning: 2.5e5 against 4.95e5 with the grids' own gradient bound, 2.8e5
  // against 7.0e5 with sqrt(3), which helped the full scan's culls more).
  EXPECT_GT(touching, nsteps / 3) << records << " records";
  EXPECT_GT(st_list.served, nsteps) << "of " << 2 * nsteps << " pair sides";
  EXPECT_GT(st_list.built, 20);
  EXPECT_LT(st_list.evals, 0.6 * st_full.evals) << st_list.evals << " against " << st_full.evals;
  printf("[ lists ] %" PetscInt_FMT " of %" PetscInt_FMT " steps touching, %" PetscInt_FMT " records; sides served %" PetscInt_FMT ", lists made %" PetscInt_FMT "; node evaluations %.3g (full scan %.3g)\n",
         touching, nsteps, records, st_list.served, st_list.built, st_list.evals, st_full.evals);
}

TEST(NarrowLists, RecordsEqualTheFullScanWhenGrainsSlide) { Wander(5e-4, 0.05, 2e-5, 2e-3); }
TEST(NarrowLists, RecordsEqualTheFullScanWhenGrainsTurn) { Wander(1e-4, 0.2, 1e-5, 5e-3); }

// B spins about the world z axis through its centre, 10.7 mm from A's, so that
// each of its tips (5 mm out) sweeps 0.3 mm into A's tip (6 mm out) once a
// turn; no translation. A rotational bound smaller than the true motion of a
// node (half the spectral norm of M - M0, or none) lets a tip node enter A
// unevaluated, and the records differ.
TEST(NarrowLists, RecordsEqualTheFullScanWhenAGrainSpinsInPlace)
{
  auto ta = Ellipsoid(0.006, 0.003, 0.002, 2000), tb = Ellipsoid(0.005, 0.0035, 0.0025, 1500);
  const double dt = 1e-5, dth = 0.01; // rad per step: the tip moves 50 um per step
  NarrowCache  cache;
  NarrowStats  st_list, st_full;
  PetscInt     touching = 0, nsteps = 2500;
  for (PetscInt s = 0; s < nsteps; ++s) {
    const Mat3             R = Eigen::AngleAxisd(0.2 + dth * s, Vec3(0, 0, 1)).toRotationMatrix();
    std::vector<BodyState> bodies{State(*ta, Vec3::Zero(), Mat3::Identity(), Vec3::Zero(), Vec3::Zero()),
                                  State(*tb, Vec3(0.0107, 0, 0), R, Vec3::Zero(), Vec3(0, 0, dth / dt))};
    const PetscInt n = ListsAgainstFullScan(bodies, cache, st_list, st_full, dt, s);
    ASSERT_GE(n, 0);
    touching += n > 0;
  }
  // Each tip pokes in once a turn (about 4 turns): in contact part of the time, lists served.
  EXPECT_GT(touching, 100);
  EXPECT_LT(touching, nsteps / 2);
  EXPECT_GT(st_list.served, nsteps);
  printf("[ lists ] spinning: %" PetscInt_FMT " of %" PetscInt_FMT " steps touching; sides served %" PetscInt_FMT ", lists made %" PetscInt_FMT "; node evaluations %.3g (full scan %.3g)\n", touching, nsteps,
         st_list.served, st_list.built, st_list.evals, st_full.evals);
}

// B approaches A head on from 2 mm apart at up to 4 m/s, presses in and leaves,
// fifteen times, turning slowly: each approach uses up lists made while the facing
// clusters were still out, and the remade lists skip the clusters whose clearance,
// kept across lists, outlasts their reach. (A skip that ignores the new list's
// reach is unsafe in principle but passes here too: a cluster's bound is short of
// its nearest node by the cluster's size, more than a list's reach.)
TEST(NarrowLists, RecordsEqualTheFullScanWhenGrainsApproach)
{
  auto ta = Ellipsoid(0.006, 0.003, 0.002, 2000), tb = Ellipsoid(0.005, 0.0035, 0.0025, 1500);
  const double dt = 1e-5, touch = 0.011; // centres this far apart: the tips touch
  NarrowCache  cache;
  NarrowStats  st_list, st_full;
  PetscInt     touching = 0, nsteps = 3000;
  const double cycle = 200; // steps: up to 4 m/s, so that the lists reach far
  for (PetscInt s = 0; s < nsteps; ++s) {
    // centre offset from +2 mm to -0.6 mm about first touch and back
    const double ph = 2 * M_PI * s / cycle, gap = 0.0007 + 0.0013 * std::cos(ph), speed = -0.0013 * std::sin(ph) * 2 * M_PI / cycle / dt;
    const Mat3   R = Eigen::AngleAxisd(0.1 + 2e-4 * s, Vec3(0.2, 0.3, 1).normalized()).toRotationMatrix();
    std::vector<BodyState> bodies{State(*ta, Vec3::Zero(), Mat3::Identity(), Vec3::Zero(), Vec3::Zero()),
                                  State(*tb, Vec3(touch + gap, 0.0003, 0.0002), R, Vec3(speed, 0, 0), 2e-4 / dt * Vec3(0.2, 0.3, 1).normalized())};
    const PetscInt n = ListsAgainstFullScan(bodies, cache, st_list, st_full, dt, s);
    ASSERT_GE(n, 0);
    touching += n > 0;
  }
  EXPECT_GT(touching, 300);
  EXPECT_LT(touching, nsteps * 2 / 3);
  EXPECT_GT(st_list.built, 20);
  printf("[ lists ] approaching: %" PetscInt_FMT " of %" PetscInt_FMT " steps touching; sides served %" PetscInt_FMT ", lists made %" PetscInt_FMT "; node evaluations %.3g (full scan %.3g)\n", touching, nsteps,
         st_list.served, st_list.built, st_list.evals, st_full.evals);
}
