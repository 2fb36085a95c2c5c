// Sim: owns the particle swarm, the shape library, the walls and the objects
// that act on them (Detector -> Interactions: narrow phase and ContactLaw ->
// Integrator), and steps and writes output.
#pragma once

#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/generator.hpp>
#include <reef/integrator.hpp>
#include <reef/shape.hpp>
#include <reef/wall.hpp>

#include <petscdmda.h>
#include <petscdmswarm.h>
#include <petscsf.h>

#include <array>
#include <functional>
#include <set>

namespace reef {

// Swarm field names (the coordinate field keeps DMSwarm's name so that DMView finds it).
namespace field {
inline constexpr const char *X      = DMSwarmPICField_coor;
inline constexpr const char *V      = "velocity";
inline constexpr const char *W      = "omega";
inline constexpr const char *Q      = "quaternion";
inline constexpr const char *F      = "force";
inline constexpr const char *T      = "torque";
inline constexpr const char *XREF   = "x_at_rebuild";
inline constexpr const char *SHAPE  = "shape";
inline constexpr const char *FLAGS  = "flags";
inline constexpr const char *GID    = "gid";
inline constexpr const char *CALM   = "calm";
} // namespace field

// Particle flags.
enum : PetscInt { PARTICLE_FIXED = 1 }; // velocities prescribed: not changed by forces

// One particle, for adding particles and gathering them (small scenes, tests).
struct ParticleRecord {
  int64_t  gid = -1;
  PetscInt shape = 0;
  PetscInt flags = 0;
  PetscInt calm  = 0; // steps in a row at rest (-sleep_*): asleep from -sleep_steps on
  double   x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
  double   q[4] = {0, 0, 0, 1};
  double   f[3] = {0, 0, 0}, t[3] = {0, 0, 0}; // contact + wall force and torque of the last step (gravity excluded)
};

// Material and PairReport (a contact of the last step) are in reef/contact.hpp.

// Global quantities of the current state (collective).
struct SimStats {
  PetscInt n_particles = 0;
  PetscInt n_contacts = 0;      // pairs in contact (particle-particle + particle-wall)
  double   kinetic = 0;         // translational + rotational kinetic energy (J)
  double   potential_gravity = 0;
  double   potential_contact = 0;
  double   max_speed = 0;
  // Narrow phase since SetUp: node evaluations, and node lists made / pair sides served from one (-narrow_coherence).
  double   narrow_evals = 0, narrow_lists_built = 0, narrow_lists_served = 0;
  PetscInt n_asleep = 0;        // particles asleep (-sleep_velocity): frozen, their mutual pairs not recomputed
  double   sleep_pairs_skipped = 0; // pair evaluations saved since SetUp
  std::vector<PetscInt> rank_particles; // particles owned by each rank
};

// Values per particle of an -output_fields name (0: not a field).
PetscInt OutputFieldWidth(const std::string &field);
// Viewer surface of a template: a closed triangle mesh in its body frame (principal axes,
// centroid at the origin), the zero level of its SDF sampled about `cells` grid cells across
// its bounding sphere. ReefInitializePackage installs the geometry module's extractor; without
// one (the core alone) snapshots hold no surfaces.
using ShapeSurfaceFn = PetscErrorCode (*)(const ShapeTemplate &t, PetscInt cells, std::vector<double> *x, std::vector<std::uint32_t> *tri);
void           SetShapeSurfaceFunction(ShapeSurfaceFn fn);
ShapeSurfaceFn GetShapeSurfaceFunction();
// Content hash (FNV-1a 64, hex) of a template: type, mass properties, nodes and SDF samples.
std::string ShapeTemplateHash(const ShapeTemplate &t);

// Sim's data and its parts (the swarm fields, the objects, the pair pipeline, the run
// state) are in SimImpl (reef/private/simimpl.hpp), which no public header includes:
// the class shows its interface only.
class SimImpl;

class Sim {
public:
  explicit Sim(MPI_Comm comm);
  ~Sim();
  Sim(const Sim &) = delete;
  Sim &operator=(const Sim &) = delete;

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
  PetscErrorCode View(PetscViewer v) const;

  // Queries.
  MPI_Comm Comm() const;
  double Time() const;
  PetscInt StepIndex() const;
  double Dt() const;
  PetscInt StepsToRun() const;
  double CriticalTimeStep() const;
  // Gravity (m/s^2, after SetFromOptions) and the integrator's local damping (0 without one).
  void   Gravity(double g[3]) const;
  double LocalDamping() const;
  const ShapeLibrary &Shapes() const;
  const Material &Mat() const;  // the default material (-material_*)
  // The material of template s (after SetUp; before it, the default one).
  const Material &ShapeMaterial(PetscInt s) const;
  // Gives template s the material of that name (-materials), resolved at SetUp; "" is the default.
  void SetShapeMaterial(PetscInt s, const std::string &name);
  ContactLaw &Law();
  const std::vector<std::unique_ptr<Wall>> &Walls() const;
  std::array<double, 3> DomainLo() const;
  std::array<double, 3> DomainHi() const;
  PetscErrorCode Stats(SimStats *s);
  // All particles on every rank, sorted by global id (small scenes only); before SetUp(),
  // those added so far (AddParticles, a generator).
  PetscErrorCode Gather(std::vector<ParticleRecord> &parts);
  // Every contact of the last step, on every rank, sorted by (gid_a, gid_b) (small scenes only).
  PetscErrorCode Contacts(std::vector<PairReport> &pairs);
  // Keep per-contact results of the fused sphere kernel so that Contacts() can report them (small scenes).
  void SetRecordContacts(bool on);
  // Ends Run() after the current step (from a step hook).
  void RequestStop();
  // Sets velocities of one particle (by global id) on its owner; no-op elsewhere. It wakes it.
  PetscErrorCode SetParticleVelocity(int64_t gid, const double v[3], const double w[3]);
  // Wakes every sleeping grain (-sleep_velocity; collective, *n gets how many slept): the next
  // step recomputes all their pairs. A driver calls it where the scene changes under grains
  // that may sleep (a wall removed, a phase that must start from every grain's own forces).
  PetscErrorCode WakeAll(PetscInt *n = nullptr);
  // Drivers may let dt default to this fraction of the critical time step (else -dt is required).
  void SetDefaultTimeStepFraction(double f);
  // Drivers may give a default run length (overridden by -steps / -t_final).
  void SetDefaultSteps(PetscInt n);
  // Called after every step inside Run().
  void SetStepHook(std::function<PetscErrorCode(Sim &)> hook);
  // Number of particles removed because they left the domain (-domain_remove_outside).
  PetscInt Removed() const;
  // Whether tangential contact history is allocated (it is not with mu = 0).
  bool HasHistory() const;
  // Time spent in Run() (s).
  double WallSeconds() const;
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
  PetscInt StepsTaken() const;
  // What a run stopped by a signal continues from, for the message Run() prints then (a
  // driver that keeps its own state, e.g. a fill in progress); default: the -checkpoint file.
  void SetResumeNote(const std::string &note);
  // Whether the last Run() was stopped early by SIGTERM or SIGINT.
  bool Interrupted() const;

  // Scene set-up in code, for drivers (PETSc style: set in code, then
  // SetFromOptions, where the options still override). Call before SetFromOptions:
  // objects given here are used instead of creating them from -contact_type,
  // -integrator_type, -detector_type (made by *CreateType, setters, *SetFromOptions); walls add to the one -wall_type makes.
  void SetContactLaw(std::unique_ptr<ContactLaw> law);
  void SetIntegrator(std::unique_ptr<Integrator> integ);
  void SetDetector(std::unique_ptr<Detector> det);
  void AddWall(std::unique_ptr<Wall> wall);
  // The wall of -wall_type made by the driver with its scene's defaults (WallCreateType,
  // setters, WallSetFromOptions): Sim then makes none from -wall_type itself.
  void SetWall(std::unique_ptr<Wall> wall);
  // Default gravity (-gravity overrides).
  void SetDefaultGravity(const double g[3]);
  // Default run length in simulated time (s), used only when neither -steps nor -t_final is given.
  void SetDefaultFinalTime(double t);
  // Default time step, density and domain (-dt, -material_density, -domain_lo/hi override them).
  void SetDefaultTimeStep(double dt);
  void SetDefaultDensity(double rho);
  void SetDomain(const double lo[3], const double hi[3]);
  // Remove (and count) particles that leave the domain (-domain_remove_outside overrides).
  void SetRemoveOutside(bool on);
  // Continue from this checkpoint at SetUp (as -restart FILE).
  void SetRestartFile(const std::string &path);
  // Run length of the next Run(), in simulated time (absolute, s); clears -steps. Any time.
  void SetFinalTime(double t);
  double FinalTime() const;
  const std::string &OutputFile() const;
  // Whether SetUp restarted from a checkpoint.
  bool Restarted() const;
  // Removes the particles for which pred is true (collective; pred sees each owned particle
  // once) and recomputes the forces of the remaining state; *n gets the global count removed.
  // Not counted by Removed(), which counts particles that left the domain.
  PetscErrorCode RemoveParticles(const std::function<bool(const ParticleRecord &)> &pred, PetscInt *n);
  // Removes every wall plane named `name` (e.g. "xmax" of a box) from the current time on.
  PetscErrorCode RemoveWallPlane(const std::string &name);


private:
  std::unique_ptr<SimImpl> impl_;
};

} // namespace reef
