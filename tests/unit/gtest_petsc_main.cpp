// GoogleTest entry point that brings PETSc (and MPI) up around the tests.
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char **argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  // PETSc sees no command-line options: tests set what they need in code.
  int pargc = 1;
  if (PetscInitialize(&pargc, &argv, nullptr, nullptr)) return 1;
  int rc = RUN_ALL_TESTS();
  if (PetscFinalize()) return 1;
  return rc;
}
