// Whole-simulation checks through the library API: energy conservation,
// what a scene skips, and the errors of bad input.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/reef.hpp>

#include <cmath>

using namespace reef;

namespace {

std::string last_error;
PetscErrorCode Capture(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType, const char *mess, void *)
{
  if (mess && last_error.empty()) last_error = mess;
  return n;
}

// Sets options in the database of the test's OptionsGuard.
void SetOptions(std::initializer_list<std::pair<const char *, const char *>> opts)
{
  for (auto &o : opts) PetscOptionsSetValue(NULL, o.first, o.second);
}

struct ErrorGuard {
  ErrorGuard() { PetscPushErrorHandler(Capture, NULL); last_error.clear(); }
  ~ErrorGuard() { PetscPopErrorHandler(); }
};

double TotalEnergy(Sim &sim)
{
  SimStats s;
  EXPECT_EQ(sim.Stats(&s), 0);
  return s.kinetic + s.potential_gravity + s.potential_contact;
}

} // namespace

// Frictionless, undamped spheres bouncing in a box under gravity: the total
// energy (kinetic + gravity + contact springs) must not drift.
TEST(Sim, EnergyConservedWithoutDampingOrFriction)
{
  test::OptionsGuard opts;
  SetOptions({{"-contact_type", "linear"}, {"-contact_kn", "2e4"}, {"-contact_mu", "0"}, {"-contact_damping_ratio", "0"}, {"-shape_sphere_radius", "0.005"},
              {"-wall_type", "box"}, {"-wall_box_lo", "0,0,0"}, {"-wall_box_hi", "0.06,0.06,0.06"}, {"-generator_n", "27"}, {"-generator_lo", "0.005,0.005,0.005"},
              {"-generator_hi", "0.055,0.055,0.055"}, {"-generator_jitter", "0.8"}, {"-generator_velocity", "0.3,-0.2,-0.4"}, {"-steps", "100000"}});
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  std::unique_ptr<Generator> gen;
  ASSERT_EQ(GeneratorCreate(PETSC_COMM_WORLD, NULL, &gen), 0);
  ASSERT_EQ(gen->Generate(sim), 0);
  sim.SetDefaultTimeStepFraction(0.01);
  ASSERT_EQ(sim.SetUp(), 0);
  EXPECT_FALSE(sim.HasHistory()); // mu = 0: no tangential springs are allocated
  const double E0 = TotalEnergy(sim);
  double       maxdev = 0;
  PetscInt     contacts = 0;
  for (PetscInt s = 0; s < 100000; ++s) {
    ASSERT_EQ(sim.Step(), 0);
    if (s % 1000 == 999) {
      SimStats st;
      ASSERT_EQ(sim.Stats(&st), 0);
      contacts += st.n_contacts;
      maxdev = std::max(maxdev, std::fabs(st.kinetic + st.potential_gravity + st.potential_contact - E0) / E0);
    }
  }
  const double E1 = TotalEnergy(sim);
  EXPECT_GT(contacts, 0);                // collisions did happen
  EXPECT_LT(std::fabs(E1 - E0) / E0, 1e-4);
  EXPECT_LT(maxdev, 1e-4);
}

// A sphere on a 20-degree incline (gravity tilted, floor plane z = 0): with friction the
// tangential springs (contact history) hold the contact point still, so it rolls without
// slipping at a = 5/7 g sin(theta) with omega R = v (tan(theta) < 7/2 mu); without friction
// no history is allocated and it slides at g sin(theta) without turning.
TEST(Sim, FrictionHistoryMakesASphereRollDownAnIncline)
{
  test::OptionsGuard opts;
  const double theta = 20 * M_PI / 180, g = 9.81, R = 0.005, T = 0.1, rho = 2650;
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R, kn = 1e5;
  for (const char *mu : {"0.5", "0"}) {
    char grav[128];
    PetscSNPrintf(grav, sizeof(grav), "%.17g,0,%.17g", g * std::sin(theta), -g * std::cos(theta));
    SetOptions({{"-contact_type", "linear"}, {"-contact_kn", "1e5"}, {"-contact_mu", mu}, {"-contact_damping_ratio", "0.3"}, {"-shape_sphere_radius", "0.005"},
                {"-material_density", "2650"}, {"-gravity", grav}, {"-wall_type", "plane"}, {"-wall_plane_point", "0,0,0"}, {"-wall_plane_normal", "0,0,1"},
                {"-dt", "1e-5"}, {"-t_final", "0.1"}, {"-domain_lo", "-0.1,-0.1,-0.1"}, {"-domain_hi", "0.5,0.1,0.1"}});
    Sim sim(PETSC_COMM_WORLD);
    ASSERT_EQ(sim.SetFromOptions(), 0);
    ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
    std::vector<ParticleRecord> parts;
    PetscMPIInt                 rank;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    if (rank == 0) {
      ParticleRecord p;
      p.x[2] = R - m * g * std::cos(theta) / kn; // at its resting overlap
      parts.push_back(p);
    }
    ASSERT_EQ(sim.AddParticles(parts), 0);
    ASSERT_EQ(sim.SetUp(), 0);
    const bool friction = std::string(mu) != "0";
    EXPECT_EQ(sim.HasHistory(), friction);
    ASSERT_EQ(sim.Run(), 0);
    ASSERT_EQ(sim.Gather(parts), 0);
    ASSERT_EQ(parts.size(), 1u);
    const ParticleRecord &p = parts[0];
    const double          t = sim.Time();
    EXPECT_NEAR(t, T, 1e-9);
    const double a = friction ? 5.0 / 7.0 * g * std::sin(theta) : g * std::sin(theta);
    EXPECT_NEAR(p.v[0], a * t, 2e-3 * a * t) << "mu " << mu;
    EXPECT_NEAR(p.x[0], 0.5 * a * t * t, 2e-3 * 0.5 * a * t * t) << "mu " << mu;
    // No slip at the contact point, but for the undamped oscillation of the tangential spring
    // (kt = 2/7 kn by default) set off at release: slip speed amplitude g sin(theta) / omega_t,
    // omega_t = sqrt(kt / (2/7 m)) for a solid sphere (about 4e-4 m/s here).
    const double omega_t = std::sqrt((2.0 / 7.0 * kn) / (2.0 / 7.0 * m));
    if (friction) EXPECT_NEAR(p.w[1] * R, p.v[0], 1.5 * g * std::sin(theta) / omega_t);
    else EXPECT_EQ(p.w[1], 0.0);                                    // nothing turns it
    EXPECT_NEAR(p.x[2], R - m * g * std::cos(theta) / kn, 1e-8);   // it stays on the floor
  }
}

TEST(Sim, MissingTimeStepIsAnError)
{
  test::OptionsGuard opts;
  SetOptions({{"-steps", "10"}});
  ErrorGuard g;
  Sim        sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  EXPECT_NE(sim.SetUp(), 0);
  EXPECT_NE(last_error.find("-dt"), std::string::npos) << last_error;
}

TEST(Sim, MissingRunLengthIsAnError)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "1e-5"}});
  ErrorGuard g;
  Sim        sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  EXPECT_NE(sim.SetUp(), 0);
  EXPECT_NE(last_error.find("-steps"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("-t_final"), std::string::npos) << last_error;
}

TEST(Sim, NegativeTimeStepIsAnError)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "-1e-5"}, {"-steps", "10"}});
  ErrorGuard g;
  Sim        sim(PETSC_COMM_WORLD);
  EXPECT_NE(sim.SetFromOptions(), 0);
  EXPECT_NE(last_error.find("-dt"), std::string::npos) << last_error;
}

TEST(Sim, TooLargeTimeStepIsAnErrorUnlessForced)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "1e-2"}, {"-steps", "10"}, {"-contact_kn", "1e6"}});
  {
    ErrorGuard g;
    Sim        sim(PETSC_COMM_WORLD);
    ASSERT_EQ(sim.SetFromOptions(), 0);
    ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
    EXPECT_NE(sim.SetUp(), 0);
    EXPECT_NE(last_error.find("critical time step"), std::string::npos) << last_error;
  }
  PetscOptionsSetValue(NULL, "-dt_force", "1");
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  EXPECT_EQ(sim.SetUp(), 0);
}

TEST(Sim, ParticleOutsideDomainIsNamed)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "1e-5"}, {"-steps", "10"}, {"-domain_lo", "0,0,0"}, {"-domain_hi", "1,1,1"}});
  ErrorGuard g;
  Sim        sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  std::vector<ParticleRecord> p(1);
  p[0].x[0] = 0.5, p[0].x[1] = 0.5, p[0].x[2] = 2.0;
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank) p.clear();
  ASSERT_EQ(sim.AddParticles(p), 0);
  EXPECT_NE(sim.SetUp(), 0);
  EXPECT_NE(last_error.find("outside the domain"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("Particle 0"), std::string::npos) << last_error;
}

TEST(Sim, RemovedParticlesAreCounted)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "1e-5"}, {"-steps", "2000"}, {"-domain_lo", "0,0,0"}, {"-domain_hi", "1,1,1"}, {"-domain_remove_outside", "1"}, {"-gravity", "0,0,0"}});
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  std::vector<ParticleRecord> p(2);
  p[0].x[0] = 0.5, p[0].x[1] = 0.5, p[0].x[2] = 0.99, p[0].v[2] = 1.0; // leaves through the top
  p[1].x[0] = 0.5, p[1].x[1] = 0.5, p[1].x[2] = 0.5;
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank) p.clear();
  ASSERT_EQ(sim.AddParticles(p), 0);
  ASSERT_EQ(sim.SetUp(), 0);
  ASSERT_EQ(sim.Run(), 0);
  EXPECT_EQ(sim.Removed(), 1);
  SimStats s;
  ASSERT_EQ(sim.Stats(&s), 0);
  EXPECT_EQ(s.n_particles, 1);
}

TEST(Sim, NonFiniteStateStopsWithStepAndParticle)
{
  test::OptionsGuard opts;
  SetOptions({{"-dt", "1e-5"}, {"-steps", "10"}, {"-gravity", "0,0,0"}});
  ErrorGuard g;
  Sim        sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  ASSERT_EQ(sim.AddShapeFromOptions(NULL, NULL), 0);
  std::vector<ParticleRecord> p(1);
  p[0].v[0] = NAN;
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank) p.clear();
  ASSERT_EQ(sim.AddParticles(p), 0);
  ASSERT_EQ(sim.SetUp(), 0);
  EXPECT_NE(sim.Run(), 0);
  EXPECT_NE(last_error.find("step 1"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("particle 0"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("not finite"), std::string::npos) << last_error;
}
