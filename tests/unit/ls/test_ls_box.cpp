// A whole simulation of level-set grains through Sim: 100 frictionless,
// undamped ellipsoids bouncing in a box under gravity with the feng law. With
// no dissipation the total energy (kinetic + gravity + the contact potential
// the law reports) is a constant of the motion; velocity Verlet keeps it to
// O((omega dt)^2) without drift, so a 1 s run must stay within 1e-2.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/reef.hpp>

#include <chrono>
#include <cmath>

using namespace reef;

namespace {

// Sets options in the database of the test's OptionsGuard.
void SetOptions(std::initializer_list<std::pair<const char *, const char *>> opts)
{
  for (auto &o : opts) PetscOptionsSetValue(NULL, o.first, o.second);
}

double Total(const SimStats &s) { return s.kinetic + s.potential_gravity + s.potential_contact; }

} // namespace

TEST(LSBox, EnergyConservedOverOneSecond)
{
  test::OptionsGuard opts;
  ASSERT_EQ(ReefInitializePackage(), 0); // registers ls and feng
  // Ellipsoids 3 x 2.4 x 2 mm (semi-axes), 12 cells across the short axis, 300
  // nodes in clusters of 16: coarse on purpose, the node force is the exact
  // derivative of the reported potential on any grid. kn 2e3 N/m: a 4 cm fall
  // at 0.9 m/s overlaps by about v sqrt(m*/kn) = 0.18 mm, 4 % of the size.
  // dt = 0.07 of the critical step. The error is velocity Verlet's per-impact
  // restitution error, ~ (dt/tc)^3: over the same second, 3.3e-3 at 0.07 and
  // 1.4e-3 at 0.05 of the critical step (7.7e-3 at 0.1 with 8 cells).
  SetOptions({{"-shape_type", "ls"}, {"-shape_ls_from", "ellipsoid"}, {"-shape_ls_axes", "0.003,0.0024,0.002"}, {"-shape_ls_cells", "12"}, {"-shape_ls_nodes", "300"}, {"-shape_ls_cluster", "16"},
              {"-contact_type", "feng"}, {"-contact_kn", "2e3"}, {"-contact_kt", "0"}, {"-contact_mu", "0"}, {"-contact_damping_ratio", "0"},
              {"-wall_type", "box"}, {"-wall_box_lo", "0,0,0"}, {"-wall_box_hi", "0.034,0.034,0.05"}, {"-generator_type", "lattice"}, {"-generator_n", "100"},
              {"-generator_lo", "0.001,0.001,0.001"}, {"-generator_hi", "0.033,0.033,0.049"}, {"-generator_jitter", "0.5"}, {"-generator_random_orientation", "1"},
              {"-generator_velocity", "0.2,-0.1,-0.3"}, {"-t_final", "1"}});
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  std::unique_ptr<Generator> gen;
  ASSERT_EQ(GeneratorCreate(PETSC_COMM_WORLD, NULL, &gen), 0);
  ASSERT_EQ(gen->Generate(sim), 0);
  sim.SetDefaultTimeStepFraction(0.07);
  ASSERT_EQ(sim.SetUp(), 0);
  EXPECT_FALSE(sim.HasHistory());
  SimStats s0;
  ASSERT_EQ(sim.Stats(&s0), 0);
  ASSERT_EQ(s0.n_particles, 100);
  const double   E0    = Total(s0);
  const PetscInt steps = (PetscInt)std::ceil(1.0 / sim.Dt());
  double         maxdev = 0, pemax = 0;
  PetscInt       contacts = 0;
  const auto     t0 = std::chrono::steady_clock::now();
  for (PetscInt k = 0; k < steps; ++k) {
    ASSERT_EQ(sim.Step(), 0) << "step " << k;
    if (k % 50 == 49 || k == steps - 1) {
      SimStats st;
      ASSERT_EQ(sim.Stats(&st), 0);
      ASSERT_TRUE(std::isfinite(Total(st)));
      contacts = std::max(contacts, st.n_contacts);
      pemax    = std::max(pemax, st.potential_contact);
      maxdev   = std::max(maxdev, std::fabs(Total(st) - E0) / E0);
    }
  }
  SimStats s1;
  ASSERT_EQ(sim.Stats(&s1), 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printf("LS box: %d steps of dt %.3g s (%.3g of the critical step), %.1f s; up to %d contacts; peak contact energy %.3g of E0 %.4g J; "
         "max relative energy error %.3g, final %.3g\n",
         (int)steps, sim.Dt(), sim.Dt() / sim.CriticalTimeStep(), wall, (int)contacts, pemax / E0, E0, maxdev, std::fabs(Total(s1) - E0) / E0);
  EXPECT_GE(sim.Time(), 1.0 - 1e-12);
  EXPECT_GT(contacts, 10);     // grains hit each other and the walls (without damping they never settle)
  EXPECT_GT(pemax, 1e-3 * E0); // and the contact potential takes part in the balance
  EXPECT_LT(maxdev, 1e-2);
  EXPECT_LT(std::fabs(Total(s1) - E0) / E0, 1e-2);
}
