// Registries and options: every interface creates its registered types by
// name and rejects unknown names with a message listing the valid ones.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/reef.hpp>

using namespace reef;

namespace {

// Captures PETSc error messages instead of printing them.
std::string last_error;
PetscErrorCode Capture(MPI_Comm, int, const char *, const char *, PetscErrorCode, PetscErrorType, const char *mess, void *)
{
  if (mess && last_error.empty()) last_error = mess;
  return PETSC_ERR_ARG_UNKNOWN_TYPE;
}

// The test's own options database, and its errors captured.
struct OptionsGuard {
  test::OptionsGuard opts;
  OptionsGuard() { PetscPushErrorHandler(Capture, NULL); last_error.clear(); }
  ~OptionsGuard() { PetscPopErrorHandler(); }
};

} // namespace

TEST(Registry, CreatesEveryCoreType)
{
  OptionsGuard g;
  ASSERT_EQ(ReefCoreInitialize(), 0);
  for (const char *t : {"linear", "hertz"}) {
    PetscOptionsSetValue(NULL, "-contact_type", t);
    std::unique_ptr<ContactLaw> law;
    ASSERT_EQ(ContactLawCreate(PETSC_COMM_WORLD, NULL, &law), 0);
    EXPECT_EQ(law->Type(), t);
  }
  for (const char *t : {"verlet", "euler"}) {
    PetscOptionsSetValue(NULL, "-integrator_type", t);
    std::unique_ptr<Integrator> in;
    ASSERT_EQ(IntegratorCreate(PETSC_COMM_WORLD, NULL, &in), 0);
    EXPECT_EQ(in->Type(), t);
  }
  std::unique_ptr<Shape> s;
  ASSERT_EQ(ShapeCreate(PETSC_COMM_WORLD, NULL, &s), 0);
  EXPECT_EQ(s->Type(), "sphere");
}

TEST(Registry, UnknownTypeListsValidOnes)
{
  OptionsGuard g;
  PetscOptionsSetValue(NULL, "-contact_type", "nosuch");
  std::unique_ptr<ContactLaw> law;
  EXPECT_NE(ContactLawCreate(PETSC_COMM_WORLD, NULL, &law), 0);
  EXPECT_NE(last_error.find("nosuch"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("-contact_type"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("linear"), std::string::npos) << last_error;
  EXPECT_NE(last_error.find("hertz"), std::string::npos) << last_error;
}

TEST(Registry, PrefixSelectsPerSpecies)
{
  OptionsGuard g;
  PetscOptionsSetValue(NULL, "-glass_contact_type", "hertz");
  PetscOptionsSetValue(NULL, "-glass_contact_E", "4.8e10");
  std::unique_ptr<ContactLaw> a, b;
  ASSERT_EQ(ContactLawCreate(PETSC_COMM_WORLD, "glass_", &a), 0);
  ASSERT_EQ(ContactLawCreate(PETSC_COMM_WORLD, NULL, &b), 0);
  EXPECT_EQ(a->Type(), "hertz");
  EXPECT_EQ(b->Type(), "linear"); // no fallback from prefixed to unprefixed names
}

TEST(Registry, BadParameterNamesOption)
{
  OptionsGuard g;
  PetscOptionsSetValue(NULL, "-contact_kn", "-5");
  std::unique_ptr<ContactLaw> law;
  ASSERT_EQ(ContactLawCreate(PETSC_COMM_WORLD, NULL, &law), 0);
  EXPECT_NE(law->SetUp(), 0);
  EXPECT_NE(last_error.find("-contact_kn"), std::string::npos) << last_error;
}

// The detector's driver life cycle: CreateType gives the driver's default type unless
// -detector_type names another; SetFromOptions then reads its options; the detector
// finds exactly the pairs whose bounding spheres come within the skin.
TEST(Registry, DetectorCreateTypeAndFindPairs)
{
  OptionsGuard g;
  ASSERT_EQ(ReefCoreInitialize(), 0);
  std::unique_ptr<Detector> det;
  ASSERT_EQ(DetectorCreateType(PETSC_COMM_WORLD, NULL, DETECTOR_CELLS, &det), 0);
  ASSERT_TRUE(det);
  EXPECT_EQ(det->Type(), DETECTOR_CELLS);
  ASSERT_EQ(DetectorSetFromOptions(*det), 0);
  // Three unit spheres on the x axis at 0, 2.05, 5: only the first two come within 0.1.
  const PetscReal x[] = {0, 0, 0, 2.05, 0, 0, 5, 0, 0};
  const double    r[] = {1, 1, 1};
  std::vector<std::pair<PetscInt, PetscInt>> pairs;
  ASSERT_EQ(det->FindPairs(3, x, r, 0.1, pairs), 0);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair((PetscInt)0, (PetscInt)1));
  pairs.clear();
  ASSERT_EQ(det->FindPairs(3, x, r, 0.01, pairs), 0); // gap 0.05 > skin 0.01
  EXPECT_TRUE(pairs.empty());
  // An unknown type named by the option is refused with the valid ones listed.
  PetscOptionsSetValue(NULL, "-detector_type", "octree");
  std::unique_ptr<Detector> bad;
  EXPECT_NE(DetectorCreateType(PETSC_COMM_WORLD, NULL, DETECTOR_CELLS, &bad), 0);
  EXPECT_NE(last_error.find("cells"), std::string::npos) << last_error;
}
