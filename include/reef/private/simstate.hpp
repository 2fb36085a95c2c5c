// The data of a Sim: swarm fields, shapes and objects, pair lists between steps,
// and the run state. Sim derives from it privately; only Sim's own sources use it.
#pragma once

#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/integrator.hpp>
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#include <reef/wall.hpp>

#include <petscdmswarm.h>
#include <petscsf.h>

#include <array>
#include <functional>
#include <set>
#include <unordered_map>

namespace reef {

class Sim;

// A pair whose two bodies are asleep: its force at their frozen state, kept
// while both stay asleep (the keys are the steps they fell asleep at), so the
// pair is not recomputed (docs/contact-cost.md, Sleeping grains).
struct FrozenPair {
  bool    valid = false;
  int64_t since_a = 0, since_b = 0;    // walls: since_b only
  double  plane_point[3] = {0, 0, 0};  // walls: where the plane was
  double  f[3] = {0, 0, 0}, ta[3] = {0, 0, 0}, tb[3] = {0, 0, 0};
  bool    touching = false;            // it had records: a contact
  PetscInt nodes = 0;                  // for Contacts()
  double  depth = 0, n[3] = {0, 0, 0};
};

struct SimState {
  struct Fields {
    PetscReal *x = nullptr, *v = nullptr, *w = nullptr, *q = nullptr, *f = nullptr, *t = nullptr, *xref = nullptr;
    PetscInt  *shape = nullptr, *flags = nullptr, *calm = nullptr;
    int64_t   *gid = nullptr;
  };

  MPI_Comm    comm_;
  PetscMPIInt rank_ = 0, size_ = 1;
  DM          da_ = nullptr, sw_ = nullptr;
  PetscSF     ghost_sf_ = nullptr;
  MPI_Datatype real3_ = MPI_DATATYPE_NULL, real4_ = MPI_DATATYPE_NULL;
  Fields      fl_;
  bool        held_ = false;
  PetscInt    n_owned_ = 0, n_ghost_ = 0;

  ShapeLibrary lib_;
  std::vector<std::string> tmat_name_; // per template: its material's name (SetShapeMaterial)
  std::vector<PetscInt>    tmat_;      // per template: index into mats_ (SetUp)
  std::vector<Material>    mats_;      // the default material first, then -materials
  bool     options_wall_made_ = false; // SetWall: the -wall_type wall came from the driver
  double   default_t_final_ = -1;
  std::string  lib_file_, lib_as_; // -shape_library and its representation (empty: shapes added one by one)
  Material     mat_;
  std::unique_ptr<ContactLaw> law_;
  std::unique_ptr<Integrator> integ_;
  std::unique_ptr<Detector>   det_;
  std::vector<std::unique_ptr<Wall>> walls_;
  std::vector<WallPlane>      planes_;
  ContactHistory history_;
  bool use_history_ = false, rotate_ = true, analytic_spheres_ = true;

  // Per-particle derived values (owned + ghost), rebuilt when fields move.
  std::vector<double> mass_, inertia_, bradius_;
  std::vector<double> tmass_, tinertia_; // per template: mass and principal moments
  // Neighbour list between rebuilds: candidate pairs (A = smaller gid), sorted by (gid A, gid B).
  std::vector<std::pair<PetscInt, PetscInt>> cand_;
  std::vector<ContactHistoryEntry *> cand_hist_, wall_hist_; // springs of each candidate / (particle, plane), looked up once per rebuild
  std::vector<NarrowCache> cand_cache_, wall_cache_; // node lists of each candidate / (particle, plane) between steps (-narrow_coherence), reset at each rebuild
  std::vector<uint64_t>    cache_key_, wall_key_;    // (gid A, gid B) / (wall, gid) of each candidate / (particle, plane) slot, to carry its state across rebuilds
  // Sleeping grains (-sleep_velocity V > 0): a particle calm for sleep_steps_ steps in a row
  // (speed and spin under V, net force and torque under sleep_force_ of its weight) is frozen;
  // pairs of two frozen bodies keep their force (cand_frozen_, wall_frozen_, carried by key
  // across rebuilds like the node lists, slots keyed by cache_key_ / wall_key_); it wakes when its net force passes twice that.
  double   sleep_velocity_ = 0, sleep_force_ = 0.01;
  PetscInt sleep_steps_ = 2000;
  PetscBool sleep_cache_ = PETSC_TRUE;              // off: frozen pairs are still recomputed (a test of the cache)
  std::vector<FrozenPair> cand_frozen_, wall_frozen_;
  std::unordered_map<uint64_t, FrozenPair> frozen_restart_; // read from a checkpoint, taken at the first rebuild
  std::vector<unsigned char> frozen_;               // per owned particle: asleep (the integrator leaves it as it is)
  double   sleep_skipped_ = 0;                      // pair evaluations saved
  std::vector<std::pair<PetscInt, FrozenPair *>> freeze_now_; // pairs of two frozen bodies computed this step, to keep
  std::vector<ShapeTemplate> plane_tpl_;            // per plane: its SDF for the narrow phase (ShapeKind::Plane)
  PetscBool coherence_ = PETSC_TRUE;
  NarrowStats narrow_stats_;
  // The fused sphere path: sphere-sphere candidates (slot s of candidate c: cand_slot_[c]) and sphere-wall pairs.
  bool batch_ = false;
  std::vector<std::pair<PetscInt, PetscInt>> scand_;
  std::vector<PetscInt> cand_slot_, scand_of_;
  std::vector<double>   bf_, bdepth_, bnormal_; // per sphere pair, kept only with SetRecordContacts
  std::vector<PetscInt> bw_particle_, bw_slot_;
  std::vector<std::pair<PetscInt, PetscInt>> wcand_; // (owned particle, plane) near each other at the last rebuild
  std::vector<double>   plane_pts_, plane_vel_;
  double   t_rebuild_ = 0;
  bool     record_contacts_ = false;
  std::vector<PetscInt> jobs_[(int)ShapeKind::Count];
  std::vector<int64_t>  bw_gid_;
  std::vector<double>   bw_point_, bw_normal_, bw_vel_, bw_E_, bw_nu_, bw_f_, bw_depth_;
  std::vector<double>   plane_E_, plane_nu_;
  std::vector<double>   imass_;  // mass seen by the integrator (0: velocity prescribed)
  std::vector<unsigned char> texact_; // per template: exact point contacts of its kind are used (-contact_sphere_analytic)
  std::vector<unsigned char> fused_;  // per particle: its exact pairs run in the law's fused kernel
  std::vector<unsigned char> round_;  // per particle: isotropic kind (orientation not integrated without torque)
  int64_t  next_gid_ = 0;
  bool     domain_set_ = false;
  double   default_dt_fraction_ = 0;
  PetscInt run_total_ = 0;
  std::vector<double> cuts_[3]; // subdomain boundaries along each axis
  PetscInt nproc_[3] = {1, 1, 1};
  bool     restarted_ = false, stop_ = false;
  // surf_nv, surf_nt: vertices and triangles of the snapshot's grain surfaces (0: none).
  struct SnapshotInfo { std::string group; double time; PetscInt n; std::vector<std::string> fields; long long surf_nv = 0, surf_nt = 0; };
  PetscBool output_surfaces_ = PETSC_TRUE;
  PetscInt  surface_cells_   = 12;
  std::vector<std::vector<double>>        surf_x_;   // per template: viewer mesh vertices (body frame), rank 0 only
  std::vector<std::vector<std::uint32_t>> surf_tri_; // per template: its triangles
  std::set<std::string> restart_allow_;
  PetscInt steps_taken_ = 0;
  int      stop_signal_ = 0; // signal seen by any rank at the last step's reduction
  std::vector<SnapshotInfo> snapshot_list_;
  std::vector<double>      rot_; // 9 per particle (owned + ghost): body -> world, this step
  std::vector<ContactPair> pairs_;
  std::vector<BodyState>   bodies_;
  Intrusions               rec_;

  std::vector<ParticleRecord> pending_;
  double   dt_ = 0, dt_crit_ = 0, dt_safety_ = 0.3, time_ = 0, t_final_ = -1;
  double   dt_face_wall_ = 0, dt_face_pair_ = 0; // critical steps of the flattest face on a wall and face to face (law FaceStiffness)
  PetscInt step_ = 0, steps_ = -1, removed_ = 0, rebuilds_ = 0;
  PetscBool dt_force_ = PETSC_FALSE, remove_outside_ = PETSC_FALSE;
  double   gravity_[3] = {0, 0, -9.81};
  std::array<double, 3> lo_{{-1, -1, -1}}, hi_{{1, 1, 1}};
  PetscInt procs_[3] = {0, 1, 1};
  PetscBool balance_ = PETSC_TRUE;
  double   skin_ = 0, skin_factor_ = 0.2, potential_contact_ = 0;
  PetscInt n_contacts_local_ = 0;
  double   max_velocity_ = 1e3;

  PetscInt monitor_interval_ = 0, output_interval_ = 0, checkpoint_interval_ = 0;
  std::string output_file_, checkpoint_file_, restart_file_;
  std::vector<std::string> output_fields_;
  bool     setup_ = false;
  double   wall_seconds_ = 0, monitor_t0_ = 0;
  PetscInt monitor_step0_ = 0;
  std::function<PetscErrorCode(Sim &)> hook_;
};

} // namespace reef
