// SimImpl: the body of a Sim (reef/sim.hpp is its facade). Its data is SimState
// (reef/private/simstate.hpp); its methods are Sim's, implemented in src/sim (options,
// set-up, the step), src/swarm (decomposition, ghosts, migration), src/io (snapshots,
// checkpoints) and src/sim/runcontrol.cpp (run control and signals).
#pragma once

#include <reef/private/simstate.hpp>
#include <reef/sim.hpp>

namespace reef {

class SimImpl : public SimState {
public:
  explicit SimImpl(MPI_Comm comm);
  ~SimImpl();
  SimImpl(const SimImpl &) = delete;
  SimImpl &operator=(const SimImpl &) = delete;

  // Sim's interface, each call documented in reef/sim.hpp.

  PetscErrorCode SetFromOptions();
  PetscErrorCode AddShapeFromOptions(const char prefix[], PetscInt *index);
  PetscErrorCode AddShapesFromOptions(const char prefix[], std::unique_ptr<Shape> fallback = nullptr);
  PetscErrorCode AddShape(std::shared_ptr<const ShapeTemplate> t, PetscInt *index);
  PetscErrorCode AddParticles(const std::vector<ParticleRecord> &parts);
  PetscErrorCode SetUp();
  PetscErrorCode Step();
  PetscErrorCode Run();
  PetscErrorCode View(PetscViewer) const;

  MPI_Comm         Comm() const { return comm_; }
  double           Time() const { return time_; }
  PetscInt         StepIndex() const { return step_; }
  double           Dt() const { return dt_; }
  PetscInt         StepsToRun() const;
  double           CriticalTimeStep() const { return dt_crit_; }
  void             Gravity(double g[3]) const { for (int k = 0; k < 3; ++k) g[k] = gravity_[k]; }
  double           LocalDamping() const;
  const ShapeLibrary &Shapes() const { return lib_; }
  const Material  &Mat() const { return mat_; } // the default material (-material_*)
  const Material  &ShapeMaterial(PetscInt s) const { return (size_t)s < tmat_.size() ? mats_[tmat_[s]] : mat_; }
  void             SetShapeMaterial(PetscInt s, const std::string &name);
  ContactLaw      &Law() { return *law_; }
  const std::vector<std::unique_ptr<Wall>> &Walls() const { return walls_; }
  std::array<double, 3> DomainLo() const { return lo_; }
  std::array<double, 3> DomainHi() const { return hi_; }
  PetscErrorCode   Stats(SimStats *s);
  PetscErrorCode   Gather(std::vector<ParticleRecord> &parts);
  PetscErrorCode   Contacts(std::vector<PairReport> &pairs);
  void             SetRecordContacts(bool on) { record_contacts_ = on; }
  void             RequestStop() { stop_ = true; }
  PetscErrorCode   SetParticleVelocity(int64_t gid, const double v[3], const double w[3]);
  PetscErrorCode   WakeAll(PetscInt *n);
  void SetDefaultTimeStepFraction(double f) { default_dt_fraction_ = f; }
  void SetDefaultSteps(PetscInt n) { if (steps_ < 0 && t_final_ < 0) steps_ = n; }
  void SetStepHook(std::function<PetscErrorCode(Sim &)> hook) { hook_ = std::move(hook); }
  PetscInt Removed() const { return removed_; }
  bool     HasHistory() const { return use_history_; }
  double   WallSeconds() const { return wall_seconds_; }
  PetscErrorCode WriteSnapshot();
  PetscErrorCode WriteCheckpoint(const std::string &path);
  PetscErrorCode AllowRestartChanges(const std::string &parts);
  PetscErrorCode SceneDescription(std::vector<std::pair<std::string, std::string>> *parts) const;
  PetscErrorCode WriteStateCSV(const std::string &path);
  PetscInt StepsTaken() const { return steps_taken_; }
  void SetResumeNote(const std::string &note) { out_.resume_note = note; }
  bool     Interrupted() const { return InterruptSignal() != 0; }

  void SetContactLaw(std::unique_ptr<ContactLaw> law) { law_ = std::move(law); }
  void SetIntegrator(std::unique_ptr<Integrator> integ) { integ_ = std::move(integ); }
  void SetDetector(std::unique_ptr<Detector> det) { det_ = std::move(det); }
  void AddWall(std::unique_ptr<Wall> wall) { walls_.push_back(std::move(wall)); }
  void SetWall(std::unique_ptr<Wall> wall)
  {
    walls_.push_back(std::move(wall));
    options_wall_made_ = true;
  }
  void SetDefaultGravity(const double g[3])
  {
    for (int k = 0; k < 3; ++k) gravity_[k] = g[k];
  }
  void SetDefaultFinalTime(double t) { default_t_final_ = t; }
  void SetDefaultTimeStep(double dt) { dt_ = dt; }
  void SetDefaultDensity(double rho) { mat_.density = rho; }
  void SetDomain(const double lo[3], const double hi[3])
  {
    for (int a = 0; a < 3; ++a) lo_[a] = lo[a], hi_[a] = hi[a];
    domain_set_ = true;
  }
  void SetRemoveOutside(bool on) { remove_outside_ = on ? PETSC_TRUE : PETSC_FALSE; }
  void SetRestartFile(const std::string &path) { out_.restart_file = path; }
  void SetFinalTime(double t) { t_final_ = t, steps_ = -1; }
  double FinalTime() const { return t_final_; }
  const std::string &OutputFile() const { return out_.output_file; }
  bool Restarted() const { return restarted_; }
  PetscErrorCode RemoveParticles(const std::function<bool(const ParticleRecord &)> &pred, PetscInt *n);
  PetscErrorCode RemoveWallPlane(const std::string &name);

  // Sim's own parts (not forwarded).
  PetscErrorCode AddDriverShape(const char prefix[], std::unique_ptr<Shape> s, PetscInt *index);
  PetscErrorCode GetFields(); // the swarm's fields; an error before SetUp() (there is no swarm yet)
  PetscErrorCode AllGatherSorted(const std::vector<ParticleRecord> &mine, std::vector<ParticleRecord> &parts) const;
  PetscErrorCode RestoreFields();
  PetscErrorCode CreateSwarm();
  PetscErrorCode Rebuild();          // migrate, ghosts, neighbour list
  PetscErrorCode Migrate();
  PetscErrorCode BalanceCuts(); // -domain_balance: cuts at the quantiles of the estimated cost
  PetscErrorCode BuildGhosts();
  PetscErrorCode UpdateGhosts();
  PetscErrorCode MigrateHistory(const std::vector<PetscMPIInt> &dest);
  PetscErrorCode BuildNeighbours();
  PetscErrorCode UpdateSleep();
  bool           Asleep(PetscInt i) const { return sleep_.Asleep(fl_.calm[i]); }
  PetscErrorCode ComputeForces();
  PetscErrorCode CheckState();
  PetscErrorCode CheckTimeStep();
  PetscErrorCode CheckContactNodes(); // every template can carry a contact on the path it takes
  InteractionInput PairInput(); // the particles as the pair pipeline reads them, this step
  void           UpdateDerived();
  ParticleArrays Arrays();
  PetscErrorCode Monitor();
  PetscErrorCode KeepOutputFailure(PetscErrorCode ierr);
  PetscErrorCode WriteSnapshotNow();                          // WriteSnapshot without the named error
  PetscErrorCode WriteCheckpointNow(const std::string &path); // WriteCheckpoint without the named error
  PetscErrorCode ReadCheckpoint(const std::string &path);
  PetscErrorCode CheckCheckpointContents(const std::string &path, const std::vector<double> &st, const std::vector<double> &calm, const std::vector<double> &hs,
                                         const std::vector<double> &fz, double next, double dt, PetscInt nstored);
  PetscErrorCode CheckScene(const std::string &path, const std::vector<std::pair<std::string, std::string>> &stored, PetscInt n_stored);
  PetscErrorCode CheckRunLength();
  PetscErrorCode CatchSignals(bool on);
  PetscErrorCode ReadSnapshotList();
  bool           WantSurfaces() const;
  PetscErrorCode WriteSurfaces(const std::string &group, SnapshotInfo *sn);
  PetscErrorCode WriteXdmf();
  Sim *self_ = nullptr; // the facade, for the step hook
};

} // namespace reef
