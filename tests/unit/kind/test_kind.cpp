// A shape kind added from the test tree (roundbox/): registered by one call, it goes
// through Sim, the pair pipeline and the shape-library reader, writer and loader, none
// of which names it. Physics: a tilted rounded box dropped on a wall comes to rest on its
// largest face at the height its SDF gives; two of them in contact feel equal and
// opposite forces and torques that conserve angular momentum; a library holding it
// round-trips and builds the same template.
#include <gtest/gtest.h>
#include "options_guard.hpp"
#include "roundbox/roundbox.hpp"
#include "testfiles.hpp"

#include <reef/private/rigid.hpp>
#include <reef/reef.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace reef;

namespace {

const double H[3] = {4e-3, 3e-3, 2e-3}, R = 1e-3; // a 10 x 8 x 6 mm rounded box

void Set(const char *k, const std::string &v) { ASSERT_EQ(PetscOptionsSetValue(NULL, k, v.c_str()), 0); }

// Options of a small scene under the linear law (no gravity unless given).
void Scene(const char *gravity, const char *mu)
{
  Set("-contact_type", "linear");
  Set("-contact_kn", "2e4");
  Set("-contact_mu", mu);
  Set("-contact_damping_ratio", "0.5");
  Set("-material_density", "2500");
  Set("-gravity", gravity);
  Set("-dt", "2e-5");
  Set("-dt_quiet", "1");
  Set("-domain_lo", "-0.05,-0.05,-0.01");
  Set("-domain_hi", "0.05,0.05,0.05");
}

// Body z axis in the world: the third column of R(q).
double UpZ(const double q[4])
{
  double M[9];
  QuatToMatrix(q, M);
  return M[8];
}

// The test's box as a template of the run.
PetscErrorCode AddBox(Sim &sim, std::shared_ptr<ShapeTemplate> *t)
{
  PetscFunctionBegin;
  PetscCall(roundbox::TemplateCreate(H, R, 5e-4, t));
  PetscCall(sim.AddShape(*t, nullptr));
  PetscFunctionReturn(0);
}

} // namespace

TEST(Kind, RegisteredFromOutsideTheCore)
{
  ShapeKind k1, k2;
  ASSERT_EQ(ReefInitializePackage(), 0); // the built-in kinds, as any program has them
  ASSERT_EQ(roundbox::RoundBoxRegister(&k1), 0);
  ASSERT_EQ(roundbox::RoundBoxRegister(&k2), 0); // again: the same id
  EXPECT_EQ(k1, k2);
  EXPECT_GT((int)k1, (int)ShapeKind::Plane); // not a built-in id
  EXPECT_GE(ShapeKindCount(), (PetscInt)k1 + 1);
  // The pair table: its own kernel as the SDF owner, the wall's against its nodes, the
  // sphere's against its nodes; no exact pair with itself or a sphere.
  EXPECT_EQ(NarrowPhasePairKernel(k1, k1), (IntrudeKernelFn)IntrudeKernel<roundbox::RoundBoxEval>);
  EXPECT_EQ(NarrowPhasePairKernel(ShapeKind::Plane, k1), (IntrudeKernelFn)IntrudeKernel<PlaneEval>);
  EXPECT_EQ(NarrowPhasePairKernel(ShapeKind::Sphere, k1), NarrowPhaseGetKernel(ShapeKind::Sphere));
  EXPECT_EQ(NarrowPhaseExactPair(k1, k1), nullptr);
  EXPECT_EQ(NarrowPhaseExactPair(ShapeKind::Sphere, k1), nullptr);
  EXPECT_FALSE(ShapeKindIsotropic(k1));
  // The SDF: zero on the faces, r - |d| off an edge, positive inside.
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(roundbox::TemplateCreate(H, R, 5e-4, &t), 0);
  const double face[3] = {0, 0, H[2] + R}, edge[3] = {H[0] + 2 * R, H[1] + 0, 0}, centre[3] = {0, 0, 0};
  EXPECT_NEAR(t->sdf(*t, face, nullptr), 0, 1e-15);
  EXPECT_NEAR(t->sdf(*t, edge, nullptr), -R, 1e-15);
  EXPECT_NEAR(t->sdf(*t, centre, nullptr), R + H[2], 1e-15);
  // Mass properties: the node areas sum to the surface area; the quadrature's inertia is a
  // box's within a few per mille where the rounding is thin.
  EXPECT_NEAR(t->contact_area / t->surface_area, 1, 2e-3);
  EXPECT_GT(t->inertia[2], t->inertia[1]);
  EXPECT_GT(t->inertia[1], t->inertia[0]); // long x: the smallest moment
}

TEST(Kind, RestsFlatOnAWallAtItsHeight)
{
  test::OptionsGuard opts;
  ASSERT_EQ(roundbox::RoundBoxRegister(), 0);
  Scene("0,0,-9.81", "0.5");
  Set("-integrator_local_damping", "0.3");
  Set("-wall_type", "plane");
  Set("-wall_plane_point", "0,0,0");
  Set("-wall_plane_normal", "0,0,1");
  Set("-t_final", "0.6");
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(AddBox(sim, &t), 0);
  // Tilted 0.3 rad about its long axis, its lowest node 0.5 mm above the floor.
  std::vector<ParticleRecord> p(1);
  const double                a = 0.3;
  p[0].q[0] = std::sin(a / 2), p[0].q[3] = std::cos(a / 2);
  double M[9], zmin = 1;
  QuatToMatrix(p[0].q, M);
  for (PetscInt i = 0; i < t->nodes.size(); ++i) zmin = std::min(zmin, M[6] * t->nodes.x[i] + M[7] * t->nodes.y[i] + M[8] * t->nodes.z[i]);
  p[0].x[2] = -zmin + 5e-4;
  ASSERT_EQ(sim.AddParticles(p), 0);
  ASSERT_EQ(sim.SetUp(), 0);
  ASSERT_EQ(sim.Run(), 0);
  std::vector<ParticleRecord> out;
  ASSERT_EQ(sim.Gather(out), 0);
  SimStats st;
  ASSERT_EQ(sim.Stats(&st), 0);
  // At rest on its largest face: the body z axis vertical, the centre h_z + r above the
  // floor less the overlap that carries the weight (under m g / kn, 0.6 um here).
  const double m = 2500 * t->volume, sink = m * 9.81 / 2e4;
  EXPECT_GT(std::fabs(UpZ(out[0].q)), 1 - 1e-6) << "the box did not come to rest on a face normal to its short axis";
  EXPECT_LT(out[0].x[2], H[2] + R) << "the box rests above the height its SDF gives";
  EXPECT_GT(out[0].x[2], H[2] + R - sink) << "the box sinks deeper than its weight presses it";
  EXPECT_LT(st.kinetic, 1e-7 * m * 9.81 * (H[2] + R));
  EXPECT_NEAR(out[0].f[2], m * 9.81, 1e-2 * m * 9.81); // the wall carries its weight
}

TEST(Kind, PairForcesEqualAndOpposite)
{
  test::OptionsGuard opts;
  ASSERT_EQ(roundbox::RoundBoxRegister(), 0);
  Scene("0,0,0", "0");
  Set("-steps", "0");
  Sim sim(PETSC_COMM_WORLD);
  ASSERT_EQ(sim.SetFromOptions(), 0);
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(AddBox(sim, &t), 0);
  // B beside A along x, overlapping 0.1 mm, offset in y and turned 0.05 rad about z.
  std::vector<ParticleRecord> p(2);
  p[1].x[0] = 2 * (H[0] + R) - 1e-4, p[1].x[1] = 1e-3, p[1].x[2] = 5e-4;
  p[1].q[2] = std::sin(0.025), p[1].q[3] = std::cos(0.025);
  ASSERT_EQ(sim.AddParticles(p), 0);
  ASSERT_EQ(sim.SetUp(), 0);
  std::vector<ParticleRecord> out;
  ASSERT_EQ(sim.Gather(out), 0);
  ASSERT_EQ(out.size(), 2u);
  const ParticleRecord &A = out[0].gid == 0 ? out[0] : out[1], &B = out[0].gid == 0 ? out[1] : out[0];
  const double f = std::sqrt(B.f[0] * B.f[0] + B.f[1] * B.f[1] + B.f[2] * B.f[2]);
  EXPECT_GT(B.f[0], 0.9 * f) << "B is not pushed away from A along x";
  for (int k = 0; k < 3; ++k) EXPECT_EQ(A.f[k], -B.f[k]) << "component " << k;
  // No torque from outside: the torques and the forces' moments cancel.
  const double L = t->bounding_radius;
  for (int k = 0; k < 3; ++k) {
    const int    i = (k + 1) % 3, j = (k + 2) % 3;
    const double mA = A.x[i] * A.f[j] - A.x[j] * A.f[i], mB = B.x[i] * B.f[j] - B.x[j] * B.f[i];
    EXPECT_NEAR(A.t[k] + B.t[k] + mA + mB, 0, 1e-12 * f * L) << "component " << k;
  }
}

TEST(Kind, LibraryRoundTripAndBuild)
{
  test::OptionsGuard opts;
  ASSERT_EQ(ReefInitializePackage(), 0); // the built-in builders, as any program has them
  ASSERT_EQ(roundbox::RoundBoxRegister(), 0);
  const std::string path = test::TmpPath("reef_kind", "boxes.h5");
  ShapeLibraryEntry ball;
  ball.name = "ball", ball.type = SHAPE_SPHERE, ball.radius = 2e-3, ball.weight = 2;
  ASSERT_EQ(ShapeLibraryWrite(path, {roundbox::Entry("box", H, R), ball}, {{"scheme", "test"}}), 0);
  std::vector<ShapeLibraryEntry> es;
  ASSERT_EQ(ShapeLibraryRead(path, true, &es), 0);
  ASSERT_EQ(es.size(), 2u);
  const ShapeLibraryEntry &box = es[0].name == "box" ? es[0] : es[1];
  EXPECT_EQ(box.type, roundbox::TYPE);
  ASSERT_EQ(box.params.count("roundbox_half"), 1u);
  EXPECT_EQ(box.params.at("roundbox_half"), std::vector<double>(H, H + 3));
  EXPECT_EQ(box.params.at("roundbox_radius"), std::vector<double>(1, R));
  EXPECT_EQ(box.morph.count("roundbox_radius"), 0u); // the type's own attribute, not a descriptor
  // Loaded as it is stored (native): the same template as one built directly.
  ShapeLibrary         lib;
  ShapeLibraryLoadInfo info;
  ASSERT_EQ(ShapeLibraryLoad(PETSC_COMM_WORLD, NULL, path, "native", &lib, &info), 0);
  ASSERT_EQ(lib.Size(), 2);
  const PetscInt                 ib = lib[0].type == roundbox::TYPE ? 0 : 1;
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(roundbox::TemplateCreate(H, R, 5e-4, &t), 0);
  EXPECT_EQ(lib[ib].kind, roundbox::Kind());
  EXPECT_EQ(lib[ib].volume, t->volume);
  EXPECT_EQ(lib[ib].inertia, t->inertia);
  EXPECT_EQ(lib[ib].nodes.size(), t->nodes.size());
  EXPECT_EQ(lib[1 - ib].kind, ShapeKind::Sphere);
  EXPECT_EQ(lib.Weight(1 - ib), 2);
  // Asked as a rounded box, the sphere's group is refused with its name.
  ShapeLibrary bad;
  const std::string why = test::ErrorOf([&]() { return ShapeLibraryLoad(PETSC_COMM_WORLD, NULL, path, roundbox::TYPE, &bad, nullptr); });
  EXPECT_NE(why.find("ball"), std::string::npos) << why;
}
