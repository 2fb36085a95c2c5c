// Package-level pieces: PETSc includes, version shims, log events, initialisation.
#pragma once

#include <petscsys.h>
#include <petscviewer.h>
#include <petscversion.h>

#include <string>

#if PETSC_VERSION_LT(3, 19, 0) && !defined(PETSC_SUCCESS)
  #define PETSC_SUCCESS 0
#endif

namespace reef {

extern PetscClassId REEF_CLASSID;
// One event per phase of the step (names <= 16 characters for -log_view).
extern PetscLogEvent REEF_Migrate, REEF_Ghosts, REEF_BroadPhase, REEF_NarrowPhase,
  REEF_ContactLaw, REEF_Walls, REEF_Integrate, REEF_Output, REEF_Setup;

// Registers classes, events and every built-in type; idempotent. Called by ReefInitialize.
PetscErrorCode ReefInitializePackage();
// PetscInitialize + ReefInitializePackage. Tutorials call this first, ReefFinalize last.
PetscErrorCode ReefInitialize(int *argc, char ***argv, const char file[], const char help[]);
// Reports options that were set but never used (an error with -options_left_error),
// then PetscFinalize.
PetscErrorCode ReefFinalize();

// Writes text to path atomically (temporary file + rename) on rank 0 of comm.
PetscErrorCode WriteFileAtomic(MPI_Comm comm, const std::string &path, const std::string &text);

// Parses "a,b,c" style real lists from an option; n in: capacity, out: count read.
PetscErrorCode OptionsGetRealArray(const char prefix[], const char name[], PetscReal v[], PetscInt *n, PetscBool *set);

} // namespace reef
