// Helpers shared by the level-set unit tests.
#pragma once

#include <gtest/gtest.h>
#include "options_guard.hpp"
#include <reef/ls.hpp>
#include <reef/private/lseval.hpp>

#include <memory>
#include <string>

namespace reef {

// An LS template from an analytic shape ("sphere" of radius R, "ellipsoid" or "box" of semi-axes axes).
inline std::shared_ptr<ShapeTemplate> Template(const std::string &from, double R, PetscInt nodes, Vec3 axes = Vec3::Zero(), PetscInt cells = 20)
{
  LSBuildSpec sp;
  sp.from = from, sp.radius = R, sp.cells = cells, sp.nodes.n = nodes;
  if (axes.norm() > 0) sp.axes = axes;
  std::shared_ptr<ShapeTemplate> t;
  EXPECT_EQ(LSTemplateCreate(PETSC_COMM_SELF, sp, &t), 0);
  return t;
}

// A feng law under its own prefix (kn N/m, friction mu, damping ratio zeta).
inline std::unique_ptr<ContactLaw> Feng(const char *prefix, double kn, double mu, double zeta)
{
  static bool reg = false;
  if (!reg) {
    EXPECT_EQ(ContactLawRegister(CONTACT_FENG, ContactLawCreate_Feng), 0);
    reg = true;
  }
  test::OptionsGuard opts; // the law's options are read here and gone after
  char               opt[64], val[64];
  auto set = [&](const char *name, double v) {
    snprintf(opt, sizeof(opt), "-%s%s", prefix, name), snprintf(val, sizeof(val), "%.17g", v);
    PetscOptionsSetValue(NULL, opt, val);
  };
  snprintf(opt, sizeof(opt), "-%scontact_type", prefix);
  PetscOptionsSetValue(NULL, opt, "feng");
  set("contact_kn", kn), set("contact_mu", mu), set("contact_damping_ratio", zeta);
  std::unique_ptr<ContactLaw> law;
  EXPECT_EQ(ContactLawCreate(PETSC_COMM_SELF, prefix, &law), 0);
  EXPECT_EQ(law->SetUp(), 0);
  return law;
}

} // namespace reef
