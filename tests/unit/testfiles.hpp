// Helpers of the unit tests that write files and check error messages.
#pragma once

#include <petscsys.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace reef {
namespace test {

// A path in a temporary folder made once per test program (/tmp/<stem>_XXXXXX).
inline std::string TmpPath(const std::string &stem, const std::string &name)
{
  static std::string dir;
  if (dir.empty()) {
    std::string t = "/tmp/" + stem + "_XXXXXX";
    dir           = mkdtemp(&t[0]);
  }
  return dir + "/" + name;
}

inline void WriteText(const std::string &path, const std::string &s) { std::ofstream(path) << s; }

// The first message of the error f() returns ("" when it returns 0), captured instead of printed.
template <class F>
std::string ErrorOf(F f)
{
  struct Captured {
    std::string msg;
    static PetscErrorCode Handler(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
    {
      auto *c = (Captured *)ctx;
      if (p == PETSC_ERROR_INITIAL && mess && c->msg.empty()) c->msg = mess;
      return n;
    }
  } c;
  PetscPushErrorHandler(Captured::Handler, &c);
  PetscErrorCode ierr = f();
  PetscPopErrorHandler();
  return ierr ? (c.msg.empty() ? std::string("(error without message)") : c.msg) : std::string();
}

} // namespace test
} // namespace reef
