// Interactions: pair evaluation between the broad phase and the integrator.
// At a rebuild it takes the candidate pairs (sorted by gid pair) and finds the
// walls each particle may touch; at each step it turns them into forces and
// torques added into the particle arrays: the fused sphere kernel, the node
// path (one registered kernel per SDF kind, each called once per step with
// all of that kind's jobs), the wall planes as bodies of an analytic SDF, the
// contact law, and the kept forces of pairs of two sleeping grains.
//
// It owns what a pair carries between steps -- its springs pointer, node lists
// and frozen force, slot by slot, keyed by the pair's gid pair so that rebuilds
// and migration carry them -- and the scratch of a step. Sim owns the particles,
// the spring table and the walls, and never names a shape kind here.
#pragma once

#include <reef/contact.hpp>
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#include <reef/wall.hpp>

#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

namespace reef {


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

// What the pipeline reads of the scene, fixed from Sim::SetUp on (the pointers
// stay Sim's; planes may be removed during a run, which Active() tells).
struct InteractionSetup {
  const ContactLaw                 *law     = nullptr;
  ContactHistory                   *history = nullptr; // null: no springs kept
  const ShapeLibrary               *lib     = nullptr;
  const std::vector<Material>      *mats    = nullptr; // materials, and the index of each template's
  const std::vector<PetscInt>      *tmat    = nullptr;
  const std::vector<WallPlane>     *planes  = nullptr;
  const std::vector<double>        *plane_E = nullptr, *plane_nu = nullptr; // per plane (0: the particle's)
  double   E = 0, nu = 0;          // the default material: the fused kernel takes one
  bool     batch       = false;    // exact pairs of a fused kind run in the law's fused kernel
  bool     record      = false;    // keep the fused kernel's per-pair results for Reports
  bool     sleep       = false;    // -sleep_velocity > 0
  bool     sleep_cache = true;     // frozen pairs keep their force (off: recomputed)
  PetscInt sleep_steps = 0;        // calm steps from which a grain is asleep
};

// The pipeline's own options (Interactions::SetFromOptions).
struct InteractionOptions {
  PetscBool   analytic     = PETSC_TRUE; // -contact_sphere_analytic: the kinds' exact point contacts, the fused kernel
  PetscBool   node_patches = PETSC_TRUE; // -contact_node_patches
  PetscBool   coherence    = PETSC_TRUE; // -narrow_coherence: node lists between steps
  NarrowReach reach;                     // their reach policy (-narrow_reach_*)
};

// The particles at one step (owned, then ghosts).
struct InteractionInput {
  PetscInt             n_owned = 0, n_ghost = 0;
  const PetscReal     *x = nullptr, *v = nullptr, *w = nullptr;
  const PetscInt      *shape = nullptr, *calm = nullptr;
  const int64_t       *gid = nullptr;
  const double        *mass = nullptr, *radius = nullptr; // radius: bounding radius
  const unsigned char *round = nullptr;                   // isotropic kind
  const double        *rot = nullptr;                     // 9 per particle, body -> world (unset for exact isotropic bodies)
  double               time = 0, dt = 0;
  PetscInt             step = 0;
  PetscReal           *f = nullptr, *t = nullptr;         // in: gravity; out: plus every pair's force and torque
};

struct InteractionResult {
  double   potential = 0; // elastic energy in the contacts
  PetscInt contacts  = 0; // 2 per contact on this rank, 1 for a pair another rank computes too
};

class Interactions {
public:
  // The options of the pipeline: -contact_sphere_analytic, -contact_node_patches and
  // -narrow_coherence inside the caller's options block (Sim's), the node lists' reach
  // policy (-narrow_reach_*) in a block of its own.
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject);
  PetscErrorCode SetFromOptionsReach(MPI_Comm comm);
  const InteractionOptions &Options() const { return opt_; }
  // The kind policy of a library, before SetUp: a template takes its kind's exact point
  // contacts (pairs and walls) when the kind has both and -contact_sphere_analytic is on;
  // the others go through the node path.
  PetscErrorCode SetKinds(const ShapeLibrary &lib);
  bool Exact(PetscInt s) const { return exact_[s] != 0; }
  bool AllExact() const;     // every template an exact point contact
  bool AllIsotropic() const; // every template of an orientation-free kind
  // The law's fused kernel takes the exact pairs of a fused kind (one material for all).
  bool Fused(const ContactLaw &law, bool one_elastic) const { return opt_.analytic && law.HasSphereBatch() && one_elastic; }
  // The node patches of every node-path template (-contact_node_patches).
  PetscErrorCode BuildPatches(const ShapeLibrary &lib);

  void SetUp(const InteractionSetup &s) { set_ = s; }
  // At a rebuild: the candidate pairs (A = smaller gid, sorted by gid pair) and
  // the walls within radius + skin of each owned particle; per-slot state
  // follows its pair's key to the new slot.
  PetscErrorCode Rebuild(const InteractionInput &in, std::vector<std::pair<PetscInt, PetscInt>> &&cand, double skin);
  // One step: every pair's force and torque, added into in.f, in.t in an order
  // that does not depend on the rank count.
  PetscErrorCode Compute(const InteractionInput &in, InteractionResult *res);
  // The contacts of the last step that this rank reports (a pair with a ghost: A's owner).
  PetscErrorCode Reports(const InteractionInput &in, std::vector<PairReport> *out) const;

  const NarrowStats &Narrow() const { return stats_; }
  double             SleepSkipped() const { return sleep_skipped_; } // pair evaluations the frozen pairs saved
  // Checkpoints: the kept frozen pairs with their keys, and those read from one
  // (taken by the first rebuild after a restart).
  template <class F>
  void ForEachFrozen(F &&f) const
  {
    for (size_t c = 0; c < cand_frozen_.size() && c < cand_key_.size(); ++c) f(cand_key_[c], cand_frozen_[c]);
    for (size_t c = 0; c < wall_frozen_.size() && c < wall_key_.size(); ++c) f(wall_key_[c], wall_frozen_[c]);
  }
  void SetRestartFrozen(std::unordered_map<uint64_t, FrozenPair> &&fz) { frozen_restart_ = std::move(fz); }

private:
  bool Asleep(const InteractionInput &in, PetscInt i) const { return set_.sleep && in.calm[i] >= set_.sleep_steps; }
  static int64_t SleepKey(const InteractionInput &in, PetscInt i) { return (int64_t)in.step - in.calm[i]; } // the same while it sleeps
  bool UseFrozen(const InteractionInput &in, FrozenPair &fp, int64_t key_a, int64_t key_b, const double *plane_point, ContactPair &pr, PetscInt k);
  void FillBody(const InteractionInput &in, PetscInt i, BodyState &b) const;
  void PairJobs(const InteractionInput &in);
  void WallJobs(const InteractionInput &in);
  PetscErrorCode Forces(const InteractionInput &in, InteractionResult *res);
  void KernelTable();
  int  Slot(ShapeKind owner, ShapeKind nodes) const { return slot_[(size_t)owner * nkinds_ + (size_t)nodes]; }
  const std::vector<NodePatches> *Patches() const { return patches_.empty() ? nullptr : &patches_; }

  InteractionOptions         opt_;
  const ShapeLibrary        *kinds_lib_ = nullptr;
  std::vector<unsigned char> exact_;   // per template: its kind's exact point contacts are used
  std::vector<NodePatches>   patches_; // per template (-contact_node_patches; empty: none)
  // The pair table (NarrowPhasePairKernel) as the step reads it: the distinct kernels in
  // (owner kind, node kind) order, and the slot of each pair of kinds (-1: no kernel).
  std::vector<IntrudeKernelFn> kernels_;
  std::vector<int>             slot_;
  size_t                       nkinds_ = 0;
  InteractionSetup set_;
  // Candidate slots between rebuilds, and what each carries: springs (looked up once
  // per rebuild), node lists (-narrow_coherence), frozen force, the key (gid A, gid B).
  std::vector<std::pair<PetscInt, PetscInt>> cand_;
  std::vector<ContactHistoryEntry *> cand_hist_;
  std::vector<std::unique_ptr<NarrowCache>> cand_cache_; // made when the pair's bounding spheres first overlap
  std::vector<FrozenPair>            cand_frozen_;
  std::vector<uint64_t>              cand_key_;
  // Wall slots, one per (owned particle, plane): slot i * planes + w, keyed by (-1 - w, gid).
  std::vector<std::pair<PetscInt, PetscInt>> wcand_; // (owned particle, plane) near each other at the last rebuild
  std::vector<ContactHistoryEntry *> wall_hist_;
  std::vector<std::unique_ptr<NarrowCache>> wall_cache_; // made when the grain first nears the wall
  std::vector<FrozenPair>            wall_frozen_;
  std::vector<uint64_t>              wall_key_;
  std::unordered_map<uint64_t, FrozenPair> frozen_restart_;
  std::vector<unsigned char>         fused_; // per particle: its exact pairs run in the fused kernel
  std::vector<ShapeTemplate>         plane_tpl_; // per plane: its SDF for the narrow phase (kind Plane)
  std::vector<double>                plane_pts_, plane_vel_;
  // The fused sphere path: sphere-sphere candidates (slot s of candidate c: cand_slot_[c], -1: node path) and sphere-wall pairs.
  std::vector<std::pair<PetscInt, PetscInt>> scand_;
  std::vector<PetscInt> cand_slot_, scand_of_;
  std::vector<double>   bf_, bdepth_, bnormal_; // per sphere pair, kept only with record
  std::vector<PetscInt> bw_particle_, bw_slot_;
  std::vector<int64_t>  bw_gid_;
  std::vector<double>   bw_point_, bw_normal_, bw_vel_, bw_E_, bw_nu_, bw_f_, bw_depth_;
  // Scratch of a step: pairs in candidate order, then wall pairs by particle; two bodies per pair;
  // the intrusion records; the jobs of each kernel of the pair table (particle pairs, wall pairs);
  // the pairs of two frozen bodies computed, to keep.
  std::vector<ContactPair> pairs_;
  std::vector<BodyState>   bodies_;
  Intrusions               rec_;
  std::vector<std::vector<PetscInt>> jobs_, wjobs_;
  std::vector<std::pair<PetscInt, FrozenPair *>> freeze_now_;
  size_t      npp_ = 0; // particle pairs in pairs_ (the rest are wall pairs)
  NarrowStats stats_;
  double      sleep_skipped_ = 0;
};

} // namespace reef
