// The data of a Sim: swarm fields, shapes and objects, the pair pipeline
// (Interactions), and the run state. SimImpl (reef/private/simimpl.hpp) derives from it;
// only Sim's own sources use it.
#pragma once

#include <reef/contact.hpp>
#include <reef/detector.hpp>
#include <reef/integrator.hpp>
#include <reef/private/interaction.hpp>
#include <reef/private/simparts.hpp>
#include <reef/sim.hpp> // Material, ParticleRecord
#include <reef/shape.hpp>
#include <reef/wall.hpp>

#include <petscdmswarm.h>
#include <petscsf.h>

#include <array>
#include <functional>
#include <set>

namespace reef {

class Sim;

struct SimState {
  struct Fields {
    PetscReal *x = nullptr, *v = nullptr, *w = nullptr, *q = nullptr, *f = nullptr, *t = nullptr, *xref = nullptr;
    PetscInt  *shape = nullptr, *flags = nullptr, *calm = nullptr;
    int64_t   *gid = nullptr;
  };

  MPI_Comm    comm_;
  PetscMPIInt rank_ = 0, size_ = 1;
  DM          sw_ = nullptr;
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
  bool use_history_ = false, rotate_ = true;

  // Per-particle derived values (owned + ghost), rebuilt when fields move.
  std::vector<double> mass_, inertia_, bradius_;
  std::vector<double> tmass_, tinertia_; // per template: mass and principal moments
  // Pair evaluation: the candidates between rebuilds, what each pair carries between
  // steps (springs pointer, node lists, frozen force) and the scratch of a step.
  Interactions inter_;
  // Sim's sub-objects (reef/private/simparts.hpp): decomposition, sleeping, output.
  SimDecomposition decomp_;
  SimSleep         sleep_;
  SimOutput        out_;
  bool     batch_ = false;                          // the fused sphere path (the law's fused kernel)
  double   t_rebuild_ = 0;
  bool     record_contacts_ = false;
  std::vector<double>   plane_E_, plane_nu_;
  std::vector<double>   imass_;  // mass seen by the integrator (0: velocity prescribed)
  std::vector<unsigned char> round_;  // per particle: isotropic kind (orientation not integrated without torque)
  int64_t  next_gid_ = 0;
  bool     domain_set_ = false;
  double   default_dt_fraction_ = 0;
  PetscInt run_total_ = 0;
  bool     restarted_ = false, stop_ = false;
  // surf_nv, surf_nt: vertices and triangles of the snapshot's grain surfaces (0: none).
  struct SnapshotInfo { std::string group; double time; PetscInt n; std::vector<std::string> fields; long long surf_nv = 0, surf_nt = 0; };
  std::vector<std::vector<double>>        surf_x_;   // per template: viewer mesh vertices (body frame), rank 0 only
  std::vector<std::vector<std::uint32_t>> surf_tri_; // per template: its triangles
  PetscInt steps_taken_ = 0;
  int      stop_signal_ = 0; // signal seen by any rank at the last step's reduction
  std::vector<SnapshotInfo> snapshot_list_;
  bool        options_checked_ = false; // -options_left_error looked at before the first step
  std::vector<double>      rot_; // 9 per particle (owned + ghost): body -> world, this step

  std::vector<ParticleRecord> pending_;
  double   dt_ = 0, dt_crit_ = 0, dt_safety_ = 0.3, time_ = 0, t_final_ = -1;
  double   dt_face_wall_ = 0, dt_face_pair_ = 0; // critical steps of the flattest face on a wall and face to face (law FaceStiffness)
  PetscInt step_ = 0, steps_ = -1, removed_ = 0, rebuilds_ = 0;
  PetscBool dt_force_ = PETSC_FALSE, remove_outside_ = PETSC_FALSE;
  double   gravity_[3] = {0, 0, -9.81};
  std::array<double, 3> lo_{{-1, -1, -1}}, hi_{{1, 1, 1}};
  double   skin_ = 0, skin_factor_ = 0.2, potential_contact_ = 0;
  PetscInt n_contacts_local_ = 0;
  double   max_velocity_ = 1e3;

  bool     setup_ = false;
  double   wall_seconds_ = 0, monitor_t0_ = 0;
  PetscInt monitor_step0_ = 0;
  std::function<PetscErrorCode(Sim &)> hook_;
};

} // namespace reef
