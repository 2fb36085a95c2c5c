// The PETSc options database of a unit test, held for the test's scope.
//
//   TEST(Sim, Something) {
//     reef::test::OptionsGuard opts;          // the test starts from an empty database
//     PetscOptionsSetValue(NULL, "-dt", "1e-5");
//     ...
//   }                                         // its options are gone, pass or fail
//
// Construction pushes a fresh, empty database as the default one
// (PetscOptionsPush), so whatever was set before is kept aside and nothing
// set before is seen; destruction pops and destroys it, so nothing a test sets
// reaches the next test, even when an ASSERT returns from the middle of it.
// Guards nest: an inner guard gives a helper a database of its own.
#pragma once

#include <petscsys.h>

namespace reef {
namespace test {

class OptionsGuard {
public:
  OptionsGuard()
  {
    if (PetscOptionsCreate(&opts_) || PetscOptionsPush(opts_)) ok_ = false;
  }
  ~OptionsGuard()
  {
    if (!opts_) return;
    if (ok_) PetscOptionsPop();
    PetscOptionsDestroy(&opts_);
  }
  OptionsGuard(const OptionsGuard &)            = delete;
  OptionsGuard &operator=(const OptionsGuard &) = delete;
  // False when PETSc refused to create or push the database.
  bool ok() const { return ok_; }

private:
  PetscOptions opts_ = nullptr;
  bool         ok_   = true;
};

} // namespace test
} // namespace reef
