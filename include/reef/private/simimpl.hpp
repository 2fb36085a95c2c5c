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

  // Reads the run options (-dt, -steps, -t_final, -gravity, -domain_lo/hi,
  // -skin, -material_*, -output_*, -monitor_interval) and creates the contact
  // law, integrator, detector and walls from their own options.
  PetscErrorCode SetFromOptions();
  // Creates the shape given by -shape_type and its options, builds it and adds it to the library.
  PetscErrorCode AddShapeFromOptions(const char prefix[], PetscInt *index);
  // The shapes of a run: every template of -shape_library FILE.h5 (built once each as
  // -shape_library_as sh|ls|native, drawn by their weights), or else the one shape of -shape_type.
  // `fallback`, if given, is the driver's shape for the case without a library (made by
  // ShapeCreateType with its setters); its options are read here and it is set up.
  // -shape_material NAME (under prefix) gives the shapes a material of -materials.
  PetscErrorCode AddShapesFromOptions(const char prefix[], std::unique_ptr<Shape> fallback = nullptr);
  PetscErrorCode AddShape(std::shared_ptr<const ShapeTemplate> t, PetscInt *index);
  // Adds the particles given on this rank (collective); global ids follow rank order.
  PetscErrorCode AddParticles(const std::vector<ParticleRecord> &parts);
  // Distributes particles, checks the time step, builds ghosts and neighbour lists, computes initial forces.
  PetscErrorCode SetUp();
  PetscErrorCode Step();
  // Steps to -t_final or -steps with progress, output and the user's per-step hook.
  PetscErrorCode Run();
  PetscErrorCode View(PetscViewer) const;

  // Queries.
  MPI_Comm         Comm() const { return comm_; }
  double           Time() const { return time_; }
  PetscInt         StepIndex() const { return step_; }
  double           Dt() const { return dt_; }
  PetscInt         StepsToRun() const;
  double           CriticalTimeStep() const { return dt_crit_; }
  const ShapeLibrary &Shapes() const { return lib_; }
  const Material  &Mat() const { return mat_; } // the default material (-material_*)
  // The material of template s (after SetUp; before it, the default one).
  const Material  &ShapeMaterial(PetscInt s) const { return (size_t)s < tmat_.size() ? mats_[tmat_[s]] : mat_; }
  // Gives template s the material of that name (-materials), resolved at SetUp; "" is the default.
  void             SetShapeMaterial(PetscInt s, const std::string &name);
  ContactLaw      &Law() { return *law_; }
  const std::vector<std::unique_ptr<Wall>> &Walls() const { return walls_; }
  std::array<double, 3> DomainLo() const { return lo_; }
  std::array<double, 3> DomainHi() const { return hi_; }
  PetscErrorCode   Stats(SimStats *s);
  // All particles on every rank, sorted by global id (small scenes only); before SetUp(),
  // those added so far (AddParticles, a generator).
  PetscErrorCode   Gather(std::vector<ParticleRecord> &parts);
  // Every contact of the last step, on every rank, sorted by (gid_a, gid_b) (small scenes only).
  PetscErrorCode   Contacts(std::vector<PairReport> &pairs);
  // Keep per-contact results of the fused sphere kernel so that Contacts() can report them (small scenes).
  void             SetRecordContacts(bool on) { record_contacts_ = on; }
  // Ends Run() after the current step (from a step hook).
  void             RequestStop() { stop_ = true; }
  // Sets velocities of one particle (by global id) on its owner; no-op elsewhere. It wakes it.
  PetscErrorCode   SetParticleVelocity(int64_t gid, const double v[3], const double w[3]);
  // Drivers may let dt default to this fraction of the critical time step (else -dt is required).
  void SetDefaultTimeStepFraction(double f) { default_dt_fraction_ = f; }
  // Drivers may give a default run length (overridden by -steps / -t_final).
  void SetDefaultSteps(PetscInt n) { if (steps_ < 0 && t_final_ < 0) steps_ = n; }
  // Called after every step inside Run().
  void SetStepHook(std::function<PetscErrorCode(Sim &)> hook) { hook_ = std::move(hook); }
  // Number of particles removed because they left the domain (-domain_remove_outside).
  PetscInt Removed() const { return removed_; }
  // Whether tangential contact history is allocated (it is not with mu = 0).
  bool     HasHistory() const { return use_history_; }
  // Time spent in Run() (s).
  double   WallSeconds() const { return wall_seconds_; }
  // Writes a snapshot now (also done every -output_interval steps).
  PetscErrorCode WriteSnapshot();
  // Writes a checkpoint (-checkpoint FILE) / restarts from one (-restart FILE).
  PetscErrorCode WriteCheckpoint(const std::string &path);
  // A checkpoint records its scene (shapes with content hashes, particle count,
  // contact law and parameters, material, walls, gravity, domain, dt,
  // integrator); a restart refuses any difference except the parts allowed
  // here, a comma-separated list of those names or "all" (option -restart_allow;
  // e.g. "law" for a new -contact_mu, "walls" for new walls). Call before SetUp().
  PetscErrorCode AllowRestartChanges(const std::string &parts);
  // The scene parts as (name, description) pairs, as a checkpoint stores them.
  PetscErrorCode SceneDescription(std::vector<std::pair<std::string, std::string>> *parts) const;
  // CSV of every particle (gid, position, velocity, angular velocity, quaternion x,y,z,w, shape), by gid.
  PetscErrorCode WriteStateCSV(const std::string &path);
  // Steps taken by the last Run() (after a restart: not counting the steps before it).
  PetscInt StepsTaken() const { return steps_taken_; }
  // What a run stopped by a signal continues from, for the message Run() prints then (a
  // driver that keeps its own state, e.g. a fill in progress); default: the -checkpoint file.
  void SetResumeNote(const std::string &note) { out_.resume_note = note; }
  // Whether the last Run() was stopped early by SIGTERM or SIGINT.
  bool     Interrupted() const { return InterruptSignal() != 0; }

  // Scene set-up in code, for drivers (PETSc style: set in code, then
  // SetFromOptions, where the options still override). Call before SetFromOptions:
  // objects given here are used instead of creating them from -contact_type,
  // -integrator_type, -detector_type; walls add to the one -wall_type makes.
  void SetContactLaw(std::unique_ptr<ContactLaw> law) { law_ = std::move(law); }
  void SetIntegrator(std::unique_ptr<Integrator> integ) { integ_ = std::move(integ); }
  void SetDetector(std::unique_ptr<Detector> det) { det_ = std::move(det); }
  void AddWall(std::unique_ptr<Wall> wall) { walls_.push_back(std::move(wall)); }
  // The wall of -wall_type made by the driver with its scene's defaults (WallCreateType,
  // setters, WallSetFromOptions): Sim then makes none from -wall_type itself.
  void SetWall(std::unique_ptr<Wall> wall)
  {
    walls_.push_back(std::move(wall));
    options_wall_made_ = true;
  }
  // Default gravity (-gravity overrides).
  void SetDefaultGravity(const double g[3])
  {
    for (int k = 0; k < 3; ++k) gravity_[k] = g[k];
  }
  // Default run length in simulated time (s), used only when neither -steps nor -t_final is given.
  void SetDefaultFinalTime(double t) { default_t_final_ = t; }
  // Default time step, density and domain (-dt, -material_density, -domain_lo/hi override them).
  void SetDefaultTimeStep(double dt) { dt_ = dt; }
  void SetDefaultDensity(double rho) { mat_.density = rho; }
  void SetDomain(const double lo[3], const double hi[3])
  {
    for (int a = 0; a < 3; ++a) lo_[a] = lo[a], hi_[a] = hi[a];
    domain_set_ = true;
  }
  // Remove (and count) particles that leave the domain (-domain_remove_outside overrides).
  void SetRemoveOutside(bool on) { remove_outside_ = on ? PETSC_TRUE : PETSC_FALSE; }
  // Continue from this checkpoint at SetUp (as -restart FILE).
  void SetRestartFile(const std::string &path) { out_.restart_file = path; }
  // Run length of the next Run(), in simulated time (absolute, s); clears -steps. Any time.
  void SetFinalTime(double t) { t_final_ = t, steps_ = -1; }
  double FinalTime() const { return t_final_; }
  const std::string &OutputFile() const { return out_.output_file; }
  // Whether SetUp restarted from a checkpoint.
  bool Restarted() const { return restarted_; }
  // Removes the particles for which pred is true (collective; pred sees each owned particle
  // once) and recomputes the forces of the remaining state; *n gets the global count removed.
  // Not counted by Removed(), which counts particles that left the domain.
  PetscErrorCode RemoveParticles(const std::function<bool(const ParticleRecord &)> &pred, PetscInt *n);
  // Removes every wall plane named `name` (e.g. "xmax" of a box) from the current time on.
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
