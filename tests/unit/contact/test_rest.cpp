// Grains at rest stay at rest, and friction is what -contact_mu says: one
// grain on a floor plane against the closed forms of rigid-body mechanics
// (docs/contact.md). Level-set cubes of half side 4.5 mm (rho 2780, m 2.03 g),
// kn 2e5, kt 1e5 N/m, damping ratio 0.3, dt 1e-5 s, as the column-collapse scene.
#include "single.hpp"

#include <gtest/gtest.h>
#include "options_guard.hpp"

#include <cstring>

using namespace reeftest;

namespace {

const double g = 9.81, h = 0.0045;

Opts Cube(const char *nodes) { return {{"-shape_type", "ls"}, {"-shape_ls_from", "box"}, {"-shape_ls_axes", "0.0045,0.0045,0.0045"}, {"-shape_ls_nodes", nodes}}; }
// A degree-10 SH fit of the same cube: rounded edges and faces that ripple by
// about 1 % of h, so it settles onto three of its ripples (a geometric roll of a
// few um) before it rests. (A grain with a curved underside, e.g. an ellipsoid,
// rocks about its lowest point like a pendulum: with no rolling resistance in
// the model only the contacts of a pile damp that; see docs/contact.md.)
Opts SHCube() { return {{"-shape_type", "sh"}, {"-shape_sh_from", "ls"}, {"-shsrc_shape_ls_from", "box"}, {"-shsrc_shape_ls_axes", "0.0045,0.0045,0.0045"}, {"-shape_sh_nodes", "2000"}}; }
Opts Law(const char *type, double mu, double zeta = 0.3)
{
  return {{"-contact_type", type}, {"-contact_kn", "2e5"}, {"-contact_kt", "1e5"}, {"-contact_mu", std::to_string(mu)}, {"-contact_damping_ratio", std::to_string(zeta)}};
}
// linear with -contact_point_depth smooth (a conservative pair potential; the deepest-node
// depth of the default rocks and creeps on a face under shear, docs/contact.md).
Opts Smooth(Opts shape)
{
  shape.push_back({"-contact_point_depth", "smooth"});
  return shape;
}
// Gravity tilted by atan(tan_theta) about y: the floor is an incline rising along -x.
void Tilt(Single &s, double tan_theta)
{
  const double c = 1 / std::sqrt(1 + tan_theta * tan_theta);
  s.gravity[0] = g * tan_theta * c, s.gravity[1] = 0, s.gravity[2] = -g * c;
}

// Least-squares slope of v_x(t) over samples with t in [t0, t1].
double Acceleration(const std::vector<Sample> &o, double t0, double t1)
{
  double st = 0, sv = 0, stt = 0, stv = 0, n = 0;
  for (auto &s : o)
    if (s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9) st += s.t, sv += s.v[0], stt += s.t * s.t, stv += s.t * s.v[0], n += 1;
  return (n * stv - st * sv) / (n * stt - st * st);
}

} // namespace

class Rest : public ::testing::Test {
protected:
  reef::test::OptionsGuard opts_; // each test in a database of its own
  void SetUp() override { ASSERT_EQ(reef::ReefInitializePackage(), 0); }
};

// Set down 1 um above the floor: the landing is damped at the face's own
// stiffness and nothing is left to rock or drift. Without a tangential load
// the only sideways motion is round-off: the grain must not wander.
static void SetDown(const Opts &shape, const char *law, double ke_max, double drift_max, double turn_max = 1e-3)
{
  Single s;
  s.shape = shape, s.law = Law(law, 0.5), s.gap = 1e-6, s.t_final = 0.3;
  std::vector<Sample> o;
  Info                info;
  ASSERT_EQ(RunSingle(s, 1000, o, &info), 0);
  const Sample &e = o.back();
  double       kmax_late = 0, wmax_late = 0;
  for (auto &x : o)
    if (x.t >= 0.2) kmax_late = std::max(kmax_late, x.ke), wmax_late = std::max(wmax_late, Norm3(x.w));
  const double drift = std::hypot(e.x[0] - o[0].x[0], e.x[1] - o[0].x[1]);
  printf("%s: KE after 0.2 s <= %.3g J (m g 1um = %.3g J), |w| <= %.3g rad/s, sideways drift %.3g m, turned %.3g rad\n", law, kmax_late, info.mass * g * 1e-6, wmax_late, drift,
         TurnAngle(o[0].q, e.q));
  EXPECT_LT(kmax_late, ke_max);
  EXPECT_LT(drift, drift_max);
  EXPECT_LT(TurnAngle(o[0].q, e.q), turn_max);
}

// The landing's drift (0.15 um) is the round-off of the node layout's tangential springs, now
// k_t/k_n of the face's normal stiffness (docs/contact.md "Friction"); 25 nm with the pair's k_t.
TEST_F(Rest, FengCubeSetDownComesToRest) { SetDown(Cube("2000"), "feng", 1e-12, 3e-7); }
TEST_F(Rest, LinearCubeSetDownComesToRest) { SetDown(Cube("2000"), "linear", 1e-12, 1e-7); }
TEST_F(Rest, FengSHGrainSetDownComesToRest) { SetDown(SHCube(), "feng", 1e-12, 1e-3 * h, 1e-3); }

// A 3 mm cube dropped tilted lands on an edge, topples onto a face and must
// then rest. Face down it is ~80 kn stiff (c_s 100), so omega dt = 1.66 at
// dt 1e-5 s: a dashpot of ratio 0.3 at that stiffness is beyond what the
// explicit step carries (stable while sqrt(1 + zeta^2) - zeta >= omega dt / 2)
// and the cube chattered for ever (KE 1e-12 to 1e-7 J, contacts coming and
// going). The dashpot is capped where the step would not carry it.
TEST_F(Rest, FengSmallCubeDroppedTiltedComesToRest)
{
  Single s;
  s.shape = {{"-shape_type", "ls"}, {"-shape_ls_from", "box"}, {"-shape_ls_axes", "0.003,0.003,0.003"}, {"-shape_ls_nodes", "600"}};
  s.law   = Law("feng", 0.7);
  // dt 6e-6 s: the face's sliding-rocking mode under the ratio tangential stiffness makes its
  // critical step on a wall 9.7e-6 s (6.8e-6 s face to face), and 1e-5 s is refused.
  s.x[2] = 0.008, s.t_final = 1.0, s.dt = 6e-6;
  const double h = 0.5 * std::acos(-1.0) / 5, n[3] = {0.6, 0.8, 0}; // 36 degrees about a horizontal axis
  for (int k = 0; k < 3; ++k) s.q[k] = std::sin(h) * n[k];
  s.q[3] = std::cos(h);
  std::vector<Sample> o;
  ASSERT_EQ(RunSingle(s, 1000, o), 0);
  double kmax_late = 0, zmin = 1;
  for (auto &x : o)
    if (x.t >= 0.8) kmax_late = std::max(kmax_late, x.ke), zmin = std::min(zmin, x.x[2]);
  printf("3 mm cube dropped tilted: KE over the last 0.2 s <= %.3g J, centroid at %.6g m\n", kmax_late, zmin);
  EXPECT_LT(kmax_late, 1e-20);
  EXPECT_NEAR(zmin, 0.003, 1e-5); // on a face
}

// On an incline below the friction angle (tan theta 0.4, mu 0.5) the cube sticks:
// once it has landed it moves by less than the elastic tangential deflection
// m g sin(theta) / kt = 0.07 um, at 2,000 and 6,000 nodes alike.
static void Sticks(const Opts &shape, const char *law, double landing_max)
{
  Single s;
  s.shape = shape, s.law = Law(law, 0.5), s.gap = 0, s.t_final = 0.3;
  Tilt(s, 0.4);
  std::vector<Sample> o;
  Info                info;
  ASSERT_EQ(RunSingle(s, 1000, o, &info), 0);
  const double elastic = info.mass * g * 0.4 / std::sqrt(1.16) / 1e5;
  double       x10 = 0;
  for (auto &x : o)
    if (std::fabs(x.t - 0.1) < 1e-9) x10 = x.x[0];
  const double slip = o.back().x[0] - o[0].x[0], creep = std::fabs(o.back().x[0] - x10);
  printf("%s: slip while landing %.3g m, creep from 0.1 to 0.3 s %.3g m (elastic deflection %.3g m), KE at the end %.3g J\n", law, slip, creep, elastic, o.back().ke);
  EXPECT_LT(std::fabs(slip), landing_max); // landing on the incline (an SH grain rolls onto its ripples first)
  EXPECT_LT(creep, elastic);                 // and then no creep at all
}

TEST_F(Rest, FengCubeSticksOnInclineBelowFrictionAngle) { Sticks(Cube("2000"), "feng", 1e-5); }
TEST_F(Rest, FengCubeSticksOnInclineAt6000Nodes) { Sticks(Cube("6000"), "feng", 1e-5); }
TEST_F(Rest, FengSHGrainSticksOnIncline) { Sticks(SHCube(), "feng", 1e-2 * h); }
TEST_F(Rest, LinearSmoothCubeSticksOnInclineBelowFrictionAngle) { Sticks(Smooth(Cube("2000")), "linear", 1e-5); }
TEST_F(Rest, LinearSmoothCubeSticksOnInclineAt6000Nodes) { Sticks(Smooth(Cube("6000")), "linear", 1e-5); }

// Above the friction angle (tan theta 0.4, mu 0.3) it slides with
// a = g (sin theta - mu cos theta) = 0.911 m/s^2; two node counts agree.
static void SlidesDownIncline(const char *law, Opts (*shape)(const char *), double turn_max = 1e-2)
{
  const double tt = 0.4, mu = 0.3, st = tt / std::sqrt(1 + tt * tt), ct = 1 / std::sqrt(1 + tt * tt), a_exact = g * (st - mu * ct);
  double       a[2];
  const char  *nodes[2] = {"2000", "6000"};
  for (int k = 0; k < 2; ++k) {
    Single s;
    s.shape = shape(nodes[k]), s.law = Law(law, mu), s.gap = 0, s.t_final = 0.2;
    Tilt(s, tt);
    std::vector<Sample> o;
    ASSERT_EQ(RunSingle(s, 1000, o), 0);
    a[k] = Acceleration(o, 0.05, 0.2);
    printf("%s, %s nodes: a = %.5g m/s^2, g (sin - mu cos) = %.5g; turned %.3g rad\n", law, nodes[k], a[k], a_exact, TurnAngle(o[0].q, o.back().q));
    EXPECT_NEAR(a[k], a_exact, 0.02 * a_exact);
    EXPECT_LT(TurnAngle(o[0].q, o.back().q), turn_max);
  }
  EXPECT_NEAR(a[0], a[1], 0.01 * a_exact);
}
static Opts SmoothCube(const char *nodes) { return Smooth(Cube(nodes)); }

TEST_F(Rest, FengCubeSlidesWithCoulombAcceleration) { SlidesDownIncline("feng", Cube); }
// linear (smooth depth) slides at the Coulomb acceleration too, but pitches by 0.08-0.1 rad on
// the way: the smooth potential's node shares w_i (3 d_i - delta) pull (are negative) at nodes
// shallower than delta / 3, so a tilting face is held down at its rising edge. For the same
// reason a cube sliding at mu 1.5 > b/h turns by 0.24 rad and falls back instead of tipping
// (docs/contact.md); feng meets both.
TEST_F(Rest, LinearSmoothCubeSlidesWithCoulombAcceleration) { SlidesDownIncline("linear", SmoothCube, 0.15); }

// A cube launched sliding stops after v^2 / (2 mu g) and, with mu < b/h = 1,
// does not tip; with mu = 1.5 > b/h it tips over its front edge.
static void SlideAndStop(const char *law, double mu, double v0, double rtol, double turn_max = 0.01, const Opts &shape = Cube("2000"))
{
  Single s;
  s.shape = shape, s.law = Law(law, mu), s.gap = 0, s.t_final = 1.2 * v0 / (mu * g) + 0.02, s.v[0] = v0;
  std::vector<Sample> o;
  ASSERT_EQ(RunSingle(s, 1000, o), 0);
  const double dist = o.back().x[0] - o[0].x[0], exact = v0 * v0 / (2 * mu * g);
  double       turn = 0;
  for (auto &x : o) turn = std::max(turn, TurnAngle(o[0].q, x.q));
  printf("%s, mu %g: stopped after %.5g m, v^2/(2 mu g) = %.5g m; largest turn %.3g rad; final speed %.3g m/s\n", law, mu, dist, exact, turn, Norm3(o.back().v));
  EXPECT_NEAR(dist, exact, rtol * exact);
  EXPECT_LT(turn, turn_max);
  EXPECT_LT(Norm3(o.back().v), 1e-3);
}

TEST_F(Rest, FengSlidingCubeStopsAfterCoulombDistance) { SlideAndStop("feng", 0.35, 0.5, 0.02); }
TEST_F(Rest, FengSlidingCubeDoesNotTipBelowAspectRatio) { SlideAndStop("feng", 0.6, 0.4, 0.02); }
// linear with the smooth depth stops at the Coulomb distance, but it pitches by about
// 0.1 rad on the way (its rocking mode is under-damped; the no-tip limit 0.01 is not met).
TEST_F(Rest, LinearSmoothSlidingCubeStopsAfterCoulombDistance) { SlideAndStop("linear", 0.35, 0.5, 0.02, 0.2, Smooth(Cube("2000"))); }
TEST_F(Rest, LinearSmoothSlidingCubeDoesNotTipBelowAspectRatio) { SlideAndStop("linear", 0.6, 0.4, 0.02, 0.2, Smooth(Cube("2000"))); }


static void TipsOver(const char *law, const Opts &shape)
{
  Single s;
  s.shape = shape, s.law = Law(law, 1.5), s.gap = 0, s.t_final = 0.1, s.v[0] = 0.5;
  std::vector<Sample> o;
  ASSERT_EQ(RunSingle(s, 1000, o), 0);
  double turn = 0;
  for (auto &x : o) turn = std::max(turn, TurnAngle(o[0].q, x.q));
  printf("%s, mu 1.5 > b/h: largest turn %.3g rad\n", law, turn);
  EXPECT_GT(turn, 0.5 * M_PI / 2); // over the edge: a quarter turn, give or take the landing
}
TEST_F(Rest, FengSlidingCubeTipsAboveAspectRatio) { TipsOver("feng", Cube("2000")); }

// A sphere launched sliding at v0 = 0.5 m/s without spin (mu 0.3) rolls on at
// 5/7 v0 once friction has brought it to rolling. The exact sphere kernels do
// under both dashpots. With point nodes (-contact_node_patches 0) an LS sphere
// rolls on a polyhedron it drops across from node to node; the damped drops lose
// energy in proportion to the node spacing (docs/contact.md), so its deficit must
// fall with the node count -- the velocity dashpot's braking grew with it (0.264 /
// 0.243 / 0.225 m/s at 2,000 / 6,000 / 20,000 nodes). The default node patches
// remove it (below).
static double RollSpeed(const Opts &shape, const char *law, const Opts &extra = {})
{
  Single s;
  s.shape = shape, s.law = Law(law, 0.3), s.gap = 0, s.t_final = 0.4, s.v[0] = 0.5, s.extra = extra;
  std::vector<Sample> o;
  EXPECT_EQ(RunSingle(s, 4000, o), 0);
  return o.empty() ? 0 : o.back().v[0];
}

TEST_F(Rest, SphereRollsOnAtFiveSevenths)
{
  const Opts sphere = {{"-shape_type", "sphere"}, {"-shape_sphere_radius", "0.004"}};
  for (const char *law : {"feng", "linear"}) {
    const double v = RollSpeed(sphere, law);
    printf("sphere, %s: rolls on at %.5g m/s (5/7 v0 = %.5g)\n", law, v, 2.5 / 7);
    EXPECT_NEAR(v, 2.5 / 7, 0.005 * 2.5 / 7);
  }
}

TEST_F(Rest, LevelSetSphereRollingLossFallsWithNodeCount)
{
  auto ls = [](const char *n) { return Opts{{"-shape_type", "ls"}, {"-shape_ls_from", "sphere"}, {"-shape_ls_radius", "0.004"}, {"-shape_ls_nodes", n}}; };
  const Opts   points = {{"-contact_node_patches", "0"}};
  const double v1 = RollSpeed(ls("1000"), "feng", points), v6 = RollSpeed(ls("6000"), "feng", points), ve = 2.5 / 7;
  printf("LS sphere, point nodes, feng, damping ratio 0.3: %.5g m/s at 1,000 nodes, %.5g at 6,000 (5/7 v0 = %.5g)\n", v1, v6, ve);
  // The loss falls with the node spacing (N^-1/2 would halve it from 1,000 to 6,000
  // nodes). Each drop from node to node is a small impact that the dashpot damps;
  // since the dashpot may no longer give energy back (its power is never positive)
  // the loss is about 11 % at 6,000 nodes (docs/contact.md).
  EXPECT_GT(v6, v1);
  EXPECT_LT(ve - v6, 0.6 * (ve - v1));
  EXPECT_LT(ve - v6, 0.13 * ve);
}

// With node patches (-contact_node_patches, the default) a node of a spherical
// surface stands for the patch of its sphere against a wall
// (reef/private/patches.hpp): an LS or SH sphere then rolls as the sphere shape
// does, at every node count, under both laws, where its point nodes lose 11-22 %
// (above).
static const Opts Patches = {{"-contact_node_patches", "1"}};
static Opts LSSphere(const char *n) { return {{"-shape_type", "ls"}, {"-shape_ls_from", "sphere"}, {"-shape_ls_radius", "0.004"}, {"-shape_ls_nodes", n}}; }
static Opts SHSphere(const char *n, const char *eval)
{
  return {{"-shape_type", "sh"}, {"-shape_sh_from", "sphere"}, {"-shape_sh_radius", "0.004"}, {"-shape_sh_degree", "10"}, {"-shape_sh_nodes", n}, {"-shape_sh_eval", eval}};
}

TEST_F(Rest, NodePatchSpheresRollOnAsTheSphereShape)
{
  const Opts sphere = {{"-shape_type", "sphere"}, {"-shape_sphere_radius", "0.004"}};
  for (const char *law : {"feng", "linear"}) {
    const double vs = RollSpeed(sphere, law);
    for (const char *n : {"1000", "2000", "6000"}) {
      const double v = RollSpeed(LSSphere(n), law, Patches);
      printf("LS sphere, %s nodes, %s, node patches: rolls on at %.5g m/s (sphere shape %.5g)\n", n, law, v, vs);
      EXPECT_NEAR(v, vs, 0.005 * vs);
    }
    if (!std::strcmp(law, "feng"))
      for (const char *eval : {"exact", "table"}) {
        const double v = RollSpeed(SHSphere("1000", eval), law, Patches);
        printf("SH sphere (degree 10, %s), 1000 nodes, %s, node patches: rolls on at %.5g m/s (sphere shape %.5g)\n", eval, law, v, vs);
        EXPECT_NEAR(v, vs, 0.005 * vs);
      }
  }
}

// Down an incline below 3.5 mu: no slip, a = 5/7 g sin theta. Point nodes roll
// down 14 % slower at 1,000 nodes (1.18 against 1.374 m/s^2 at tan theta 0.2).
TEST_F(Rest, NodePatchSphereRollsDownAnInclineAtFiveSeventhsGSinTheta)
{
  for (const char *n : {"1000", "6000"}) {
    Single s;
    s.shape = LSSphere(n), s.law = Law("feng", 0.3), s.gap = 0, s.t_final = 0.2, s.extra = Patches;
    Tilt(s, 0.2);
    std::vector<Sample> o;
    ASSERT_EQ(RunSingle(s, 1000, o), 0);
    const double a = Acceleration(o, 0.05, 0.2), ae = 5.0 / 7 * g * 0.2 / std::sqrt(1.04);
    const double slip = o.back().w[1] * 0.004 / o.back().v[0] - 1;
    printf("LS sphere, %s nodes, node patches, tan theta 0.2: a = %.6g m/s^2 (5/7 g sin theta = %.6g), omega R / v - 1 = %.3g\n", n, a, ae, slip);
    EXPECT_NEAR(a, ae, 0.002 * ae);
    EXPECT_LT(std::fabs(slip), 1e-3);
  }
}

// The patch records go through the node lists like node records: the same
// records as a full scan, so the same trajectory to the last bit.
TEST_F(Rest, NodePatchListsGiveTheFullScansTrajectory)
{
  std::vector<Sample> o[2];
  for (int lists = 0; lists < 2; ++lists) {
    Single s;
    s.shape = LSSphere("2000"), s.law = Law("feng", 0.3), s.gap = 0, s.t_final = 0.1, s.v[0] = 0.5, s.w[2] = 20;
    s.extra = {{"-contact_node_patches", "1"}, {"-narrow_coherence", lists ? "1" : "0"}};
    ASSERT_EQ(RunSingle(s, 500, o[lists]), 0);
  }
  ASSERT_EQ(o[0].size(), o[1].size());
  for (size_t k = 0; k < o[0].size(); ++k)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(o[0][k].x[c], o[1][k].x[c]);
      EXPECT_EQ(o[0][k].w[c], o[1][k].w[c]);
    }
}

// Two grains whose every node is a patch of one sphere touch as the analytic
// sphere pair: an oblique, frictional collision of two LS spheres ends the same
// whatever their orientations (with point nodes it depends on which nodes meet),
// and as the same collision of two `sphere` grains of the same masses.
static PetscErrorCode Collide(const Opts &shape, const double qa[4], const double qb[4], const Opts &extra, reef::ParticleRecord out[2])
{
  using namespace reef;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  for (const Opts *o : {&shape, &extra})
    for (auto &kv : *o) PetscCall(PetscOptionsSetValue(NULL, kv.first.c_str(), kv.second.c_str()));
  for (auto &kv : Law("feng", 0.4)) PetscCall(PetscOptionsSetValue(NULL, kv.first.c_str(), kv.second.c_str()));
  PetscCall(PetscOptionsSetValue(NULL, "-gravity", "0,0,0"));
  PetscCall(PetscOptionsSetValue(NULL, "-dt", "1e-5"));
  PetscCall(PetscOptionsSetValue(NULL, "-t_final", "0.01"));
  PetscCall(PetscOptionsSetValue(NULL, "-material_density", "2780"));
  PetscCall(PetscOptionsSetValue(NULL, "-domain_lo", "-0.1,-0.1,-0.1"));
  PetscCall(PetscOptionsSetValue(NULL, "-domain_hi", "0.1,0.1,0.1"));
  PetscCall(PetscOptionsSetValue(NULL, "-dt_quiet", "1"));
  Sim sim(PETSC_COMM_WORLD);
  PetscCall(sim.SetFromOptions());
  PetscCall(sim.AddShapeFromOptions(NULL, NULL));
  std::vector<ParticleRecord> p(2);
  p[0].x[0] = -0.0045, p[0].x[1] = -0.0015, p[0].v[0] = 0.3;
  p[1].x[0] = 0.0045, p[1].x[1] = 0.0015, p[1].v[0] = -0.3, p[1].w[2] = 5;
  for (int k = 0; k < 4; ++k) p[0].q[k] = qa[k], p[1].q[k] = qb[k];
  PetscCall(sim.AddParticles(p));
  PetscCall(sim.SetUp());
  for (PetscInt k = 0, n = sim.StepsToRun(); k < n; ++k) PetscCall(sim.Step());
  PetscCall(sim.Gather(p));
  out[0] = p[0], out[1] = p[1];
  PetscCall(PetscOptionsClear(NULL));
  PetscFunctionReturn(0);
}

TEST_F(Rest, NodePatchSpheresCollideAsSpheresAtAnyOrientation)
{
  const double I[4] = {0, 0, 0, 1}, qa[4] = {0.3, -0.5, 0.1, 0.8}, qb[4] = {-0.7, 0.2, 0.4, 0.3};
  auto         unit = [](const double q[4], double o[4]) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) o[k] = q[k] / n;
  };
  double ua[4], ub[4];
  unit(qa, ua), unit(qb, ub);
  const Opts ls = LSSphere("1000");
  reef::ParticleRecord a[2], b[2], c[2], d[2];
  ASSERT_EQ(Collide(ls, I, I, {}, a), 0);
  ASSERT_EQ(Collide(ls, ua, ub, {}, b), 0);
  ASSERT_EQ(Collide(ls, I, I, {{"-contact_node_patches", "0"}}, c), 0);
  ASSERT_EQ(Collide(ls, ua, ub, {{"-contact_node_patches", "0"}}, d), 0);
  double dpatch = 0, dpoint = 0;
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) dpatch = std::max({dpatch, std::fabs(a[i].v[k] - b[i].v[k]), 0.004 * std::fabs(a[i].w[k] - b[i].w[k])}), dpoint = std::max({dpoint, std::fabs(c[i].v[k] - d[i].v[k]), 0.004 * std::fabs(c[i].w[k] - d[i].w[k])});
  printf("LS spheres after an oblique collision: v = %.6f %.6f m/s, w_z = %.4f rad/s; other orientations differ by %.3g m/s with patches, %.3g with point nodes\n", b[0].v[0], b[0].v[1], b[0].w[2], dpatch, dpoint);
  EXPECT_LT(dpatch, 1e-12);
  EXPECT_GT(dpoint, 1e-4);
}

// The same launch across sizes, grids, node counts, laws and parameters, each
// against the `sphere` shape under the same law and step (docs/contact.md).
TEST_F(Rest, NodePatchSpheresRollAsTheSphereShapeAcrossSizesAndLaws)
{
  struct Case {
    Opts        shape;
    const char *law;
    double      mu, zeta, R, dt;
  };
  auto ls = [](const char *r, const char *n, const char *cells) {
    return Opts{{"-shape_type", "ls"}, {"-shape_ls_from", "sphere"}, {"-shape_ls_radius", r}, {"-shape_ls_nodes", n}, {"-shape_ls_cells", cells}};
  };
  const std::vector<Case> cases = {
    {ls("0.004", "20000", "24"), "feng", 0.3, 0.3, 0.004, 1e-5},
    {ls("0.004", "1500", "16"), "feng", 0.3, 0.3, 0.004, 1e-5},
    {ls("0.002", "3333", "30"), "feng", 0.5, 0.1, 0.002, 2e-6},
    {ls("0.004", "1000", "24"), "hertz", 0.3, 0.3, 0.004, 1e-5},
    {{{"-shape_type", "sh"}, {"-shape_sh_from", "sphere"}, {"-shape_sh_radius", "0.003"}, {"-shape_sh_degree", "5"}, {"-shape_sh_nodes", "2500"}}, "feng", 0.4, 0.5, 0.003, 2e-6},
  };
  for (const Case &c : cases) {
    double v[2];
    for (int k = 0; k < 2; ++k) {
      Single s;
      s.shape = k ? c.shape : Opts{{"-shape_type", "sphere"}, {"-shape_sphere_radius", std::to_string(c.R)}};
      s.law = Law(c.law, c.mu, c.zeta), s.gap = 0, s.t_final = 0.4, s.v[0] = 0.5, s.dt = c.dt;
      if (!std::strcmp(c.law, "hertz")) s.law.push_back({"-contact_E", "1e8"}), s.law.push_back({"-contact_restitution", "0.5"});
      std::vector<Sample> o;
      ASSERT_EQ(RunSingle(s, 4000, o), 0);
      v[k] = o.back().v[0];
    }
    std::string what;
    for (auto &kv : c.shape) what += " " + kv.second;
    printf("%s, %s, mu %g, zeta %g, dt %g: rolls on at %.6g m/s, sphere shape %.6g (%+.2g)\n", what.c_str(), c.law, c.mu, c.zeta, c.dt, v[1], v[0], v[1] / v[0] - 1);
    EXPECT_NEAR(v[1], v[0], 0.005 * v[0]);
  }
}
