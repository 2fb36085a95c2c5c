// Detector: broad phase, candidate pairs of particles whose bounding spheres
// come within a skin of each other.
#pragma once

#include <reef/sys.hpp>

#include <utility>
#include <vector>

namespace reef {

inline constexpr const char *DETECTOR_CELLS = "cells";

class Detector : public Object {
public:
  // Candidate pairs (i < j) among n particles with centres x (3 each) and
  // bounding radii r, for separation below r_i + r_j + skin.
  virtual PetscErrorCode FindPairs(PetscInt n, const PetscReal *x, const double *r, double skin, std::vector<std::pair<PetscInt, PetscInt>> &pairs) = 0;
};

using DetectorCreateFn = PetscErrorCode (*)(std::unique_ptr<Detector> *);
PetscErrorCode DetectorRegister(const char name[], DetectorCreateFn create);
PetscErrorCode DetectorCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Detector> *det);
// Driver life cycle (as IntegratorCreateType): the type of -detector_type, else deftype,
// then setters, then DetectorSetFromOptions, whose options override the setters.
PetscErrorCode DetectorCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Detector> *det);
PetscErrorCode DetectorSetFromOptions(Detector &det);
PetscErrorCode DetectorCreate_Cells(std::unique_ptr<Detector> *);

} // namespace reef
