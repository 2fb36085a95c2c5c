// Sim's sub-objects, PETSc style (as TS hands work to TSAdapt and TSTrajectory): each
// reads its own options, holds its own state and views itself; SimImpl owns one of
// each and calls them at the points of its step.
//   SimDecomposition  the subdomain boxes of the ranks (-domain_procs, -domain_balance)
//   SimSleep          grains at rest frozen until their net force changes (-sleep_*)
//   SimOutput         progress, snapshots, checkpoints and restarts (-monitor_*, -output_*,
//                     -checkpoint*, -restart*), written in src/io
#pragma once

#include <reef/sys.hpp>

#include <petscdmda.h>

#include <set>
#include <string>
#include <vector>

namespace reef {

class SimDecomposition {
public:
  ~SimDecomposition();
  PetscErrorCode SetFromOptions(MPI_Comm comm);
  // The DMDA over [lo, hi] whose ownership ranges are the first cuts (uniform).
  PetscErrorCode Create(MPI_Comm comm, PetscMPIInt size, const double lo[3], const double hi[3]);
  // The rank whose box holds x.
  PetscInt Owner(const double x[3]) const;
  // Squared distance from x to rank r's box.
  double   Distance2(PetscMPIInt r, const double x[3]) const;
  // Moves the cuts along each split axis to the quantiles of the cost of the n points x
  // (weights w, one per point); the same on every rank (the histogram is summed).
  PetscErrorCode Balance(MPI_Comm comm, const double lo[3], const double hi[3], PetscInt n, const double *x, const double *w);
  PetscErrorCode View(PetscViewer v) const;
  bool Balanced() const { return balance_; }
  DM   Grid() const { return da_; }

private:
  DM                  da_ = nullptr;
  PetscInt            procs_[3] = {0, 1, 1}; // -domain_procs (0 along x: every rank)
  PetscBool           balance_  = PETSC_TRUE;
  std::vector<double> cuts_[3];              // subdomain boundaries along each axis
  PetscInt            nproc_[3] = {1, 1, 1};
};

// A grain calm for `steps` steps in a row (speed and spin under `velocity`, net force
// and torque under `force` of its weight) is frozen; pairs of two frozen grains keep
// their force (Interactions); it wakes when its net force passes twice that.
class SimSleep {
public:
  PetscErrorCode SetFromOptions(MPI_Comm comm);
  bool On() const { return velocity_ > 0; }
  bool Asleep(PetscInt calm) const { return velocity_ > 0 && calm >= steps_; }
  PetscInt  Steps() const { return steps_; }
  bool      Cache() const { return cache_; }
  // One step's calm counts of n owned grains (src/sim/sleep.cpp); g the gravity's magnitude.
  void Update(PetscInt n, double g, const PetscInt *flags, const double *mass, const double *bradius, const double *f, const double *t, PetscInt *calm, double *v, double *w) const;
  // Per grain: asleep (1) or not, for the integrator.
  const unsigned char *Frozen(PetscInt n, const PetscInt *calm);
  PetscErrorCode View(PetscViewer v, double pairs_skipped) const;

private:
  double    velocity_ = 0, force_ = 0.01;
  PetscInt  steps_    = 2000;
  PetscBool cache_    = PETSC_TRUE; // off: frozen pairs are still recomputed (a test of the cache)
  std::vector<unsigned char> frozen_;
};

// What a run writes and what it continues from. The writing itself needs the swarm and
// is SimImpl's (src/io/output.cpp); the options and the restart policy are here.
struct SimOutput {
  PetscErrorCode SetFromOptions(MPI_Comm comm);
  // -restart_allow: the scene parts (SceneParts()) a restart may change, or "all".
  PetscErrorCode AllowRestartChanges(MPI_Comm comm, const std::string &list);
  bool           RestartMayChange(const std::string &part) const { return restart_allow.count("all") || restart_allow.count(part); }
  static const std::vector<std::string> &SceneParts();

  PetscInt monitor_interval = 0, output_interval = 0, checkpoint_interval = 0;
  std::string output_file = "reef_output.h5", checkpoint_file, restart_file;
  std::vector<std::string> output_fields;
  PetscBool output_surfaces = PETSC_TRUE;
  PetscInt  surface_cells   = 12;
  std::set<std::string> restart_allow;
  // The snapshot series: an id in the -output_file root, carried by checkpoints, so that a
  // restart appends only to the file of the run it continues.
  std::string series, restart_series, restart_output;
  std::string resume_note; // Sim::SetResumeNote
};

} // namespace reef
