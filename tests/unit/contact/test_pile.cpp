// A small pile of level-set grains (cubes of half side 4.5 mm and ellipsoids,
// drawn by weight from a two-template library) poured into a box comes to rest
// under feng with the collapse scene's parameters (mu 0.7, damping ratio 0.3,
// dt 1e-5 s), and no grain creeps once it has settled. The grains are large
// enough for dt 1e-5 s to resolve the stiffness of a face (docs/contact.md: at
// c_s 100 a face is ~80 kn stiff; 3 mm cubes face to face have omega dt > 2 and
// chatter). Without rolling resistance (the paper has none) an ellipsoid rocking
// on its flank is hardly damped, so the creep bound for ellipsoids is a rocking
// amplitude and the pile's energy is not bounded; cubes must not move at all.
// With -contact_rolling_type epsd the rocking is damped too and the whole pile
// must be still.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/reef.hpp>

#include <cmath>

using namespace reef;

static void PourPile(const char *rolling)
{
  ASSERT_EQ(ReefInitializePackage(), 0);
  PetscOptionsClear(NULL);
  const char *opts[][2] = {
    {"-cube_shape_type", "ls"}, {"-cube_shape_ls_from", "box"}, {"-cube_shape_ls_axes", "0.0045,0.0045,0.0045"}, {"-cube_shape_ls_nodes", "600"},
    {"-ell_shape_type", "ls"}, {"-ell_shape_ls_from", "ellipsoid"}, {"-ell_shape_ls_axes", "0.006,0.0045,0.00375"}, {"-ell_shape_ls_nodes", "600"},
    {"-contact_type", "feng"}, {"-contact_kn", "2e5"}, {"-contact_kt", "1e5"}, {"-contact_mu", "0.7"}, {"-contact_damping_ratio", "0.3"},
    {"-material_density", "2780"}, {"-wall_type", "box"}, {"-wall_box_lo", "0,0,0"}, {"-wall_box_hi", "0.051,0.051,0.18"},
    {"-generator_type", "lattice"}, {"-generator_n", "30"}, {"-generator_lo", "0.0015,0.0015,0.0015"}, {"-generator_hi", "0.0495,0.0495,0.1785"},
    {"-generator_jitter", "0.3"}, {"-generator_random_orientation", "1"}, {"-dt", "1e-5"}, {"-t_final", "2"}, {"-dt_quiet", "1"}};
  for (auto &o : opts) PetscOptionsSetValue(NULL, o[0], o[1]);
  const bool rolls = rolling != nullptr;
  if (rolls) PetscOptionsSetValue(NULL, "-contact_rolling_type", "epsd"), PetscOptionsSetValue(NULL, "-contact_rolling_mu", rolling);
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions("cube_", NULL), 0);
  ASSERT_EQ(sim.AddShapeFromOptions("ell_", NULL), 0);
  std::unique_ptr<Generator> gen;
  ASSERT_EQ(GeneratorCreate(PETSC_COMM_WORLD, NULL, &gen), 0);
  ASSERT_EQ(gen->Generate(sim), 0);
  ASSERT_EQ(sim.SetUp(), 0);
  std::vector<ParticleRecord> p0, p1;
  SimStats                    s0, s1;
  const PetscInt              n = sim.StepsToRun();
  double                      ke_peak = 0, mg = 0;
  for (PetscInt k = 0; k < n; ++k) {
    ASSERT_EQ(sim.Step(), 0);
    if (k % 1000 == 0) {
      ASSERT_EQ(sim.Stats(&s0), 0);
      ke_peak = std::max(ke_peak, s0.kinetic);
    }
  }
  // Settled: every cube slower than 1 um/s (the pile may still be rearranging at
  // 2 s; how long it takes depends on the realisation, so wait up to 4 s).
  auto cube_speed = [&](const std::vector<ParticleRecord> &p) {
    double v = 0;
    for (auto &q : p)
      if (q.shape == 0) v = std::max(v, std::hypot(q.v[0], q.v[1], q.v[2]));
    return v;
  };
  double t_rest = 2.0;
  ASSERT_EQ(sim.Gather(p0), 0);
  while (cube_speed(p0) > 1e-6 && t_rest < 4.0) {
    for (PetscInt k = 0; k < 5000; ++k) ASSERT_EQ(sim.Step(), 0);
    t_rest += 0.05;
    ASSERT_EQ(sim.Gather(p0), 0);
  }
  ASSERT_EQ(sim.Stats(&s0), 0);
  int ncube = 0;
  for (auto &p : p0) ncube += p.shape == 0, mg += 2780 * sim.Shapes()[p.shape].volume * 9.81;
  // A further 0.2 s.
  for (PetscInt k = 0; k < 20000; ++k) ASSERT_EQ(sim.Step(), 0);
  ASSERT_EQ(sim.Stats(&s1), 0);
  ASSERT_EQ(sim.Gather(p1), 0);
  double dmax = 0, zmax = 0, dcube = 0;
  for (size_t i = 0; i < p0.size(); ++i) {
    const double d = std::hypot(p1[i].x[0] - p0[i].x[0], p1[i].x[1] - p0[i].x[1], p1[i].x[2] - p0[i].x[2]);
    dmax = std::max(dmax, d);
    if (p1[i].shape == 0) dcube = std::max(dcube, d);
    zmax = std::max(zmax, p1[i].x[2]);
    if (d > 1e-7)
      printf("  grain %d (%s) moved %.3g m: x %.4g y %.4g z %.4g, |v| %.3g m/s, |w| %.3g rad/s\n", (int)i, p1[i].shape ? "ellipsoid" : "cube", d, p1[i].x[0], p1[i].x[1], p1[i].x[2], std::hypot(p1[i].v[0], p1[i].v[1], p1[i].v[2]),
             std::hypot(p1[i].w[0], p1[i].w[1], p1[i].w[2]));
  }
  printf("%s: pile of %zu grains (%d cubes): peak KE %.3g J; cubes under 1 um/s at %.2f s, KE then %.3g J, 0.2 s later %.3g J (weight x 1 mm = %.3g J); largest move in those 0.2 s %.3g m (cubes %.3g m); top grain at %.3g m; %d contacts\n",
         rolls ? "epsd rolling resistance" : "no rolling resistance", p0.size(), ncube, ke_peak, t_rest, s0.kinetic, s1.kinetic, mg * 1e-3, dmax, dcube, zmax, (int)s1.n_contacts);
  ASSERT_EQ(p0.size(), 30u);
  EXPECT_GT(ncube, 5);
  EXPECT_LT(30 - ncube, 25); // both templates drawn
  EXPECT_LT(t_rest, 4.0);              // the cubes come to rest
  EXPECT_GT(s1.n_contacts, 30);        // a pile, not a scatter
  EXPECT_LT(zmax, 0.03);               // every grain has come down
  EXPECT_LT(dcube, 1e-6);  // no cube creeps: under a micron in 0.2 s
  EXPECT_LT(dmax, 2e-4);   // rocking ellipsoids: within 5 % of their short semi-axis
  if (rolls) {
    EXPECT_LT(s1.kinetic, 1e-5 * mg * 1e-3); // 1e-5 of the work of the weight over 1 mm
    EXPECT_LT(s1.kinetic, 1e-5 * ke_peak);
    EXPECT_LT(dmax, 1e-6); // the ellipsoids too
  }
  PetscOptionsClear(NULL);
}

TEST(Pile, LevelSetGrainsComeToRestAndDoNotCreep) { reef::test::OptionsGuard opts; PourPile(nullptr); }
TEST(Pile, WithRollingResistanceTheEllipsoidsStopRockingToo) { reef::test::OptionsGuard opts; PourPile("0.05"); }
