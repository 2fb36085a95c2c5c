// Narrow-phase results and the ContactLaw interface.
//
// The narrow phase turns candidate pairs into intrusion records: for every
// surface node of B inside A (and of A inside B), its depth, the contact
// normal (from A to B) and its area weight. A ContactLaw turns the records of
// every pair into one force and two torques, once per step (no virtual call
// per contact). The core then adds pair forces to particles in an order fixed
// by global ids, so results do not depend on the rank count.
#pragma once

#include <reef/shape.hpp>

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <algorithm>
#include <vector>

namespace reef {

inline constexpr const char *CONTACT_LINEAR = "linear";
inline constexpr const char *CONTACT_HERTZ  = "hertz";
inline constexpr const char *CONTACT_FENG   = "feng";

// Rigid-body state of one side of a contact, world frame.
struct BodyState {
  double x[3];     // centroid
  double R[9];     // rotation body -> world, row-major
  double v[3];     // velocity of the centroid
  double w[3];     // angular velocity
  double mass;     // kg (infinite for walls: use 0 as "immovable")
  double radius;   // equivalent radius used by radius-dependent laws (m)
  double size;     // equivalent size d (m): (6V/pi)^(1/3)
  double E, nu;    // Young's modulus and Poisson's ratio of the material (0 when unset)
  double inertia = 0; // smallest principal moment of inertia (kg m^2); 0 for walls (immovable)
  const ShapeTemplate *shape; // walls: null, or a ShapeKind::Plane template (its SDF in the narrow phase)
  const struct NodePatches *patches = nullptr; // -contact_node_patches: the template's node patches (reef/private/patches.hpp)
};
inline bool BodyIsWall(const BodyState &b) { return !b.shape || b.shape->kind == ShapeKind::Plane; }

// Intrusion records, structure of arrays; pairs own contiguous ranges.
struct Intrusions {
  // node >= 0: node `node` of B inside A; node < 0: node (-1 - node) of A inside B.
  std::vector<PetscInt> node;
  std::vector<double>   d;   // intrusion depth (> 0), m
  std::vector<double>   n;   // 3 per record: unit normal from A to B (world)
  std::vector<double>   p;   // 3 per record: contact point (world)
  std::vector<double>   w;   // area weight of the node (m^2); 1 for analytic point contacts
  std::vector<double>   g;   // |grad Phi| at the node (1 for exact distances): d(depth)/d(position) = g n
  // Node patches (reef/private/patches.hpp), filled only up to the last patch record
  // (a step without patches never touches them):
  // k, > 0 the relative curvature of a patch record, whose w is its share of the
  // cap's area and d the depth of its sphere, 0 a node point; gw, 3 per record,
  // world frame, d(ln w)/d(rotation of the node's body) at fixed depth, so that the
  // couple -E_i gw of the weight keeps the energy conserved.
  std::vector<double>   k, gw;
  PetscInt size() const { return (PetscInt)d.size(); }
  void clear() { node.clear(); d.clear(); n.clear(); p.clear(); w.clear(); g.clear(); k.clear(); gw.clear(); }
  // A patch record: a node record with its curvature and weight gradient.
  void push_patch(PetscInt nd, double depth, const double nn[3], const double pp[3], double ww, double kk, const double gg3[3])
  {
    k.resize(d.size(), 0.0), gw.resize(3 * d.size(), 0.0);
    k.push_back(kk), gw.push_back(gg3[0]), gw.push_back(gg3[1]), gw.push_back(gg3[2]);
    push(nd, depth, nn, pp, ww, 1.0);
  }
  void push(PetscInt nd, double depth, const double nn[3], const double pp[3], double ww, double gg = 1.0)
  {
    node.push_back(nd); d.push_back(depth); w.push_back(ww); g.push_back(gg);
    n.push_back(nn[0]); n.push_back(nn[1]); n.push_back(nn[2]);
    p.push_back(pp[0]); p.push_back(pp[1]); p.push_back(pp[2]);
  }
};

// One candidate pair after the narrow phase. A is the side with the smaller
// global id (walls are always A), so the pair is computed the same way on any rank.
struct ContactPair {
  PetscInt a = -1, b = -1;        // local particle indices (a = -1 - wall index for walls)
  int64_t  gid_a = 0, gid_b = 0;  // keys of the contact history (walls: negative ids)
  // Record ranges in Intrusions: [begin[0], end[0]) nodes of B inside A,
  // [begin[1], end[1]) nodes of A inside B.
  PetscInt begin[2] = {0, 0}, end[2] = {0, 0};
  bool     analytic = false;      // one exact point record (sphere-sphere, sphere-wall)
  double   share = 1.0;           // part of the pair's energy counted on this rank (1/2 when another rank computes it too)
  struct ContactHistoryEntry *history = nullptr; // this pair's springs, when the caller has looked them up
  struct NarrowCache *cache = nullptr;           // the pair's node lists between steps (reef/private/narrowphase.hpp); null: full scan
  // Both bodies asleep (Sim -sleep_*): f, ta, tb were filled from the step the pair was last
  // computed at the same frozen state; it has no records and the laws skip it.
  const struct FrozenPair *frozen = nullptr;
  double   f[3]  = {0, 0, 0};     // out: force on B (A gets -f)
  double   ta[3] = {0, 0, 0};     // out: torque on A about its centroid
  double   tb[3] = {0, 0, 0};     // out: torque on B about its centroid
};

// Tangential springs of a contact, kept from step to step (paper eq. 10-14).
// Point laws keep one spring (node 0); node laws keep one per intruding node.
struct TangentialSpring { PetscInt node; double s[3]; };
struct ContactHistoryEntry {
  std::vector<TangentialSpring> springs;
  PetscInt stamp = -1; // last step it was in contact; older entries are dropped
  // Elastic normal wrench of the pair at its last step (force on B, torque on B
  // about B's centroid, world frame): the node-path dashpot acts on its rate.
  bool   has_wrench = false;
  double wrench[6]  = {0, 0, 0, 0, 0, 0};
  // The rolling spring of -contact_rolling_type epsd: its torque on B (world frame).
  bool   has_roll = false;
  double roll[3]  = {0, 0, 0};
  void   Reset() { springs.clear(), has_wrench = false, has_roll = false; }
  // Serialisation as rows (node, v0, v1, v2): the springs, then the wrench and the
  // rolling spring under reserved node ids (checkpoints and migration use these).
  static constexpr PetscInt WRENCH_F = -(1 << 30), WRENCH_T = -(1 << 30) - 1, ROLL = -(1 << 30) - 2;
  template <class F>
  void ForEachRow(F &&row) const
  {
    for (const TangentialSpring &s : springs) row(s.node, s.s);
    if (has_wrench) row(WRENCH_F, wrench), row(WRENCH_T, wrench + 3);
    if (has_roll) row(ROLL, roll);
  }
  void SetRow(PetscInt node, const double v[3])
  {
    if (node == WRENCH_F || node == WRENCH_T) {
      for (int k = 0; k < 3; ++k) wrench[(node == WRENCH_T ? 3 : 0) + k] = v[k];
      has_wrench = true;
    } else if (node == ROLL) {
      for (int k = 0; k < 3; ++k) roll[k] = v[k];
      has_roll = true;
    } else springs.push_back({node, {v[0], v[1], v[2]}});
  }
  PetscInt Rows() const { return (PetscInt)springs.size() + (has_wrench ? 2 : 0) + (has_roll ? 1 : 0); }
};

// Rolling resistance (-contact_rolling_type, docs/contact.md "Rolling resistance"), an option of
// every law: a couple on the pair against the relative rolling w_r = (w_B - w_A) less its
// twist about the normal, limited by mu_r R_r F_n with R_r the pair's reduced radius (the
// equivalent spheres' radii for grains that are not spheres) and F_n its normal force.
//   constant: -mu_r R_r F_n w_r/|w_r| (Ai et al. 2011 type A), at most the couple that
//             stops the relative rolling within the step (no chatter at rest);
//   epsd:     an elastic-plastic spring k_r (default 2.25 k_n mu_r^2 R_r^2, k_n the pair's
//             normal stiffness) capped at mu_r R_r F_n, with a dashpot
//             eta_r 2 sqrt(I_r k_r) while it holds (Ai et al. 2011 type C, LIGGGHTS epsd2);
//             the spring is contact history (checkpointed, migrated with the pair).
enum class RollingType { None, Constant, Epsd };
struct RollingParams {
  RollingType type = RollingType::None;
  double      mu = 0;  // mu_r
  double      kr = 0;  // epsd: rolling stiffness (N m/rad); 0: 2.25 kn mu_r^2 R_r^2
  double      eta = 0; // epsd: damping ratio of the rolling dashpot
  bool        On() const { return type != RollingType::None && mu > 0; }
  bool        Spring() const { return type == RollingType::Epsd && mu > 0; }
};
// Torque on B (A takes -M) from the rolling resistance of a pair. roll: the epsd spring
// (unused otherwise); inv_I: 1/I_A + 1/I_B of the two bodies (walls 0); n: contact normal;
// fn: normal force (N); kn: the pair's normal stiffness (epsd's default k_r); Rr: rolling radius.
void RollingTorque(const RollingParams &rp, double roll[3], const double wa[3], const double wb[3], double inv_I, const double n[3], double fn, double kn, double Rr, double dt,
                   double M[3]);
// The same for a pair of bodies, through its history entry (epsd; may be null for constant),
// added to the pair's torques; R_r from the bodies' radii.
void PairRolling(const RollingParams &rp, ContactHistoryEntry *he, ContactPair &pr, const BodyState &A, const BodyState &B, const double n[3], double fn, double kn, double dt);

class ContactHistory {
public:
  static uint64_t Key(int64_t ga, int64_t gb) { return ((uint64_t)(uint32_t)ga << 32) | (uint64_t)(uint32_t)gb; }
  ContactHistoryEntry &Get(int64_t ga, int64_t gb, PetscInt step)
  {
    auto &e = map_[Key(ga, gb)];
    if (e.stamp < step - 1) e.Reset(); // contact was broken: start afresh
    e.stamp = step;
    return e;
  }
  // Drops the entries of contacts that ended before `step`.
  void Prune(PetscInt step);
  size_t Size() const { return map_.size(); }
  std::unordered_map<uint64_t, ContactHistoryEntry> &Map() { return map_; }
  const std::unordered_map<uint64_t, ContactHistoryEntry> &Map() const { return map_; }
private:
  std::unordered_map<uint64_t, ContactHistoryEntry> map_;
};

// The springs of a pair at this step: through the pair's cached entry when
// the caller set one (no hash lookup per contact), else from the table.
inline ContactHistoryEntry &PairHistory(ContactPair &pr, ContactHistory &h, PetscInt step)
{
  if (!pr.history) return h.Get(pr.gid_a, pr.gid_b, step);
  ContactHistoryEntry &e = *pr.history;
  if (e.stamp < step - 1) e.Reset();
  e.stamp = step;
  return e;
}

// Everything a law needs for one step.
struct ContactWork {
  std::vector<ContactPair> *pairs = nullptr;
  const Intrusions         *rec   = nullptr;
  // Body state of each pair side, indexed like pairs: state[2*k] is A, state[2*k+1] is B.
  const std::vector<BodyState> *state = nullptr;
  ContactHistory           *history = nullptr; // null when the law keeps none
  double   dt   = 0;
  PetscInt step = 0;
  double   potential_energy = 0; // out: elastic energy stored in the contacts (normal part)
  // out (point laws): the deepest overlap as a fraction of the smaller particle size, and its pair.
  double   worst_depth = 0;
  int64_t  worst_a = 0, worst_b = 0;
};

class ContactLaw : public Object {
public:
  // The options every law has (-contact_mu, -contact_damping_ratio, -contact_kt where the law
  // has a kt spring, the point laws' -contact_max_depth and -contact_point_depth,
  // -contact_tangential_stiffness, -contact_rolling_*), read here once for every type, as
  // KSPSetFromOptions reads -ksp_rtol for every KSP; the type's own in SetFromOptionsType.
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) final;
  virtual PetscErrorCode SetUp() { return CheckCommon(); }
  // Driver setters, PETSc style: called between ContactLawCreateType and
  // ContactLawSetFromOptions, whose options override them. A law takes the
  // values it has a parameter for and ignores the others, so a driver gives
  // its scene's defaults whatever -contact_type the user picks.
  virtual void SetStiffness(double kn, double kt) { (void)kn, (void)kt; } // N/m; kt < 0: the law's default from kn
  void         SetFriction(double mu) { mu_ = mu; }
  void         SetDampingRatio(double zeta) { zeta_ = zeta; }
  virtual void SetElasticModuli(double E, double nu) { (void)E, (void)nu; } // laws derived from the moduli (hertz)
  virtual void SetRestitution(double e) { (void)e; }                        // laws whose damping follows it (hertz)
  // Forces, torques and history update for every pair, once per step.
  virtual PetscErrorCode ComputeForces(ContactWork &work) const = 0;
  // Whether tangential springs must be stored (false with mu = 0 or kt = 0).
  virtual bool NeedsHistory() const = 0;
  // Whether the law damps: node-path pairs then keep their last elastic wrench
  // in the history (PairWrenchDamping); sphere-only scenes on the exact kernels do not.
  virtual bool Damped() const { return false; }
  // Whether the law consumes per-node records (true) or one point per pair.
  virtual bool PerNode() const { return false; }
  // Estimated critical time step for a contact between two bodies of this
  // mass and radius (radius = equivalent radius; approach speed for Hertz).
  virtual double CriticalTimeStep(double mass, double radius, double E, double nu, double speed) const = 0;
  // Normal stiffness of a flat patch of this area (m^2) pressed on a plane by a
  // grain of equivalent size `size` (m), for laws whose force follows the
  // intruding area (feng); 0 for laws whose stiffness does not depend on it.
  virtual double FaceStiffness(double area, double size) const { (void)area, (void)size; return 0; }
  // -contact_point_depth smooth (point laws).
  bool SmoothDepth() const { return smooth_depth_; }
  // -contact_rolling_*: the rolling resistance every law applies.
  const RollingParams &Rolling() const { return rolling_; }
  // Tangential stiffness of a flat face over its normal stiffness (FaceStiffness), for
  // the time-step check; 0 where the law's pair tangential stiffness does not follow the face.
  virtual double FaceTangentialRatio() const { return 0; }
  // Friction coefficient (0 when frictionless), used to skip rotations that cannot arise.
  double Friction() const { return mu_; }
  // The fused sphere path (include/reef/private/spherebatch.hpp): laws that
  // support it return true and fill the batch's outputs.
  virtual bool           HasSphereBatch() const { return false; }
  virtual PetscErrorCode ComputeSphereBatch(struct SphereBatch &) const { return PETSC_ERR_SUP; }

protected:
  // The type's own options (inside the type's heading), read between the common friction and
  // damping options and the common ones that take the type's defaults (kt from kn).
  virtual PetscErrorCode SetFromOptionsType(PetscOptionItems *PetscOptionsObject) { (void)PetscOptionsObject; return 0; }
  // The default kt (N/m) of a law with a kt spring (2/7 kn); < 0: no -contact_kt (hertz: Mindlin's).
  virtual double DefaultKt() const { return -1; }
  // Whether the law reduces a node-path pair to a point (-contact_max_depth, -contact_point_depth).
  virtual bool PointLaw() const { return false; }
  // Checks of the common values (setters included), for the laws' SetUp.
  PetscErrorCode CheckCommon() const;
  double mu_ = 0.5, zeta_ = 0; // -contact_mu, -contact_damping_ratio
  double kt_ = -1;             // -contact_kt (laws with a DefaultKt)
  bool   kt_set_ = false;      // kt given by SetStiffness (else the default)
  // Point laws: -contact_max_depth, the largest overlap (a fraction of the smaller
  // particle's size) before a step is refused, so that an impact too fast for the
  // time step stops the run instead of passing the particles through each other.
  PetscErrorCode MaxDepthOption(PetscOptionItems *PetscOptionsObject);
  // The error for an overlap beyond that limit (no-op below it), naming the pair and the cure.
  PetscErrorCode CheckDepth(double ratio, int64_t gid_a, int64_t gid_b, PetscInt step) const;
  double max_depth_ = 0.45;
  // -contact_point_depth: the depth of a node-path pair, deepest (the deepest node of each
  // direction) or smooth (1.5 sum w d^2 / sum w d, the depth of a conservative pair potential;
  // the default of the point laws: a face then rests and sticks below the friction angle,
  // docs/contact.md). A pair of node patches keeps its patches' depth either way.
  bool smooth_depth_ = false;
  // Rolling resistance: -contact_rolling_type, -contact_rolling_mu, -contact_rolling_kr,
  // -contact_rolling_damping, read and checked here for every law.
  PetscErrorCode RollingOptions(PetscOptionItems *PetscOptionsObject);
  PetscErrorCode ViewRolling(PetscViewer v) const;
  RollingParams  rolling_;
  // -contact_tangential_stiffness ratio|pair: a node-path pair's tangential stiffness is
  // k_t/k_n times its normal stiffness (ratio: a face and a point contact have the same
  // ratio, as Mindlin's) or k_t whatever the contact (pair: the form before the ratio).
  PetscErrorCode TangentialStiffnessOption(PetscOptionItems *PetscOptionsObject);
  bool           kt_ratio_ = true;
};

// The cure for a contact found deeper than a law allows, from how fast it is closing: at vn
// (m/s, > 0 approaching) over a step dt it deepens by vn dt; where that is a sizeable part of
// the depth the step is too large for the impact, otherwise a smaller -dt would not help (the
// grains were placed overlapping, or a wall or load presses them through a contact too soft).
void OverlapCure(double vn, double dt, double depth, char buf[], size_t len);

using ContactLawCreateFn = PetscErrorCode (*)(std::unique_ptr<ContactLaw> *);
PetscErrorCode ContactLawRegister(const char name[], ContactLawCreateFn create);
PetscErrorCode ContactLawCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<ContactLaw> *law);
// Life cycle in pieces: the type (-contact_type, default deftype), then the setters,
// then ContactLawSetFromOptions (options under the law's prefix) and SetUp.
PetscErrorCode ContactLawCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<ContactLaw> *law);
PetscErrorCode ContactLawSetFromOptions(ContactLaw &law);

PetscErrorCode ContactLawCreate_Linear(std::unique_ptr<ContactLaw> *);
PetscErrorCode ContactLawCreate_Hertz(std::unique_ptr<ContactLaw> *);
PetscErrorCode ContactLawCreate_Feng(std::unique_ptr<ContactLaw> *);

// Reduces a pair's node records to one contact point: depth (mean of the
// deepest node of each direction; smooth: 1.5 sum w d^2 / sum w d), area-weighted normal and point. Used by
// point laws (linear, hertz) on non-spherical shapes.
struct PointContact { double d; double n[3]; double p[3]; };
bool ReducePairToPoint(const ContactPair &pr, const Intrusions &rec, PointContact *pc, bool smooth = false);
// Whether any record of the pair is a node patch (Intrusions::k > 0).
inline bool PairHasPatches(const ContactPair &pr, const Intrusions &rec)
{
  for (int dir = 0; dir < 2; ++dir)
    for (PetscInt r = pr.begin[dir]; r < pr.end[dir] && (size_t)r < rec.k.size(); ++r)
      if (rec.k[r] > 0) return true;
  return false;
}

// Shared helpers for laws: relative velocity of B with respect to A at point p.
inline void RelativeVelocity(const BodyState &A, const BodyState &B, const double p[3], double vr[3])
{
  const double ra[3] = {p[0] - A.x[0], p[1] - A.x[1], p[2] - A.x[2]};
  const double rb[3] = {p[0] - B.x[0], p[1] - B.x[1], p[2] - B.x[2]};
  const double va[3] = {A.v[0] + A.w[1] * ra[2] - A.w[2] * ra[1], A.v[1] + A.w[2] * ra[0] - A.w[0] * ra[2], A.v[2] + A.w[0] * ra[1] - A.w[1] * ra[0]};
  const double vb[3] = {B.v[0] + B.w[1] * rb[2] - B.w[2] * rb[1], B.v[1] + B.w[2] * rb[0] - B.w[0] * rb[2], B.v[2] + B.w[0] * rb[1] - B.w[1] * rb[0]};
  for (int k = 0; k < 3; ++k) vr[k] = vb[k] - va[k];
}

// Rotates a stored tangential spring onto the current contact plane (normal n)
// keeping its length, then adds the tangential displacement -vt*dt (eq. 10-11),
// and caps it by Coulomb (eq. 12-14). Returns the tangential force in ft.
// kt: tangential stiffness; fn: normal force magnitude; mu: friction; ct: a
// dashpot on the tangential relative velocity while the contact sticks (spring
// plus dashpot capped by mu fn; a sliding contact carries mu fn exactly).
void TangentialUpdate(double s[3], const double n[3], const double vr[3], double dt, double kt, double fn, double mu, double ft[3], double ct = 0);

// A node-path pair's per-node springs, kept in record order (nodes of B in A by
// ascending index, then nodes of A in B), so that this step's records find
// theirs in one forward walk; a list in another order (an older checkpoint) is
// sorted once. Take the records in order, Keep each spring, then Finish.
class NodeSprings {
public:
  // `fresh` is scratch storage, reused from pair to pair.
  NodeSprings(std::vector<TangentialSpring> &kept, std::vector<TangentialSpring> &fresh) : kept_(kept), fresh_(fresh)
  {
    auto before = [](const TangentialSpring &a, const TangentialSpring &b) { return Order(a.node) < Order(b.node); };
    if (!std::is_sorted(kept_.begin(), kept_.end(), before)) std::sort(kept_.begin(), kept_.end(), before);
    fresh_.clear();
  }
  // The spring of this record's node (zero if it has none yet).
  TangentialSpring Take(PetscInt node)
  {
    const int64_t key = Order(node);
    while (walk_ < kept_.size() && Order(kept_[walk_].node) < key) ++walk_;
    if (walk_ < kept_.size() && kept_[walk_].node == node) return kept_[walk_];
    return {node, {0, 0, 0}};
  }
  void Keep(const TangentialSpring &s) { fresh_.push_back(s); }
  void Finish() { kept_.swap(fresh_); } // nodes that left the contact lose their springs

private:
  // Record order: nodes of B (index >= 0) first, then nodes of A (-1 - index).
  static int64_t Order(PetscInt node) { return node >= 0 ? (int64_t)node : (int64_t)PETSC_MAX_INT + (int64_t)(-1 - node); }
  std::vector<TangentialSpring> &kept_, &fresh_;
  size_t walk_ = 0;
};

// Normal damping of a node-path pair: a dashpot on the rate of change of the
// pair's elastic normal wrench W = (force on B, torque on B about B's centroid),
//   W_d = (2 zeta / omega) dW/dt,  omega = sqrt(K / m*),
// K the pair's secant normal stiffness (force over depth). For a point spring
// W = K delta n, so this is the dashpot c d(delta)/dt with c = 2 zeta sqrt(K m*);
// on a face it damps bouncing and rocking at the face's own stiffness; a body
// that rolls or slides with a steady contact patch keeps W constant and feels
// no damping (no numerical rolling resistance). dW/dt is the backward difference
// over the step (the wrench of the last step is kept in the pair's history;
// a new contact starts from W = 0). Fe, Te: this step's elastic wrench (updated
// into e); Fd, Td: the damping force on B and torque on B about its centroid,
// zero when their power on the relative motion of B would be positive (a dashpot
// only takes energy out).
void PairWrenchDamping(ContactHistoryEntry &e, const BodyState &A, const BodyState &B, const double Fe[3], const double Te[3], double K, double mstar, double zeta, double dt,
                       double Fd[3], double Td[3]);
// The damping ratio a lagged dashpot may have in the explicit step at a = omega dt / 2: stable
// while sqrt(1 + z^2) - z >= a, so zeta is capped at 0.9 (1 - a^2) / (2a) (none from a = 1).
inline double StableDampingBound(double a) { return 0.9 * (1 - a * a) / (2 * a); }
inline double StableDampingRatio(double zeta, double a) { return a < 1 ? std::min(zeta, StableDampingBound(a)) : 0; }
// Effective mass of a pair's sliding at point p, with the rocking it drives:
// 1 / (1/m_A + r_A^2/I_A + 1/m_B + r_B^2/I_B), I the smallest principal moment (a lower bound).
inline double TangentialMass(const BodyState &A, const BodyState &B, const double p[3])
{
  double inv = 0;
  for (const BodyState *b : {&A, &B}) {
    if (!(b->mass > 0) || BodyIsWall(*b)) continue;
    const double r2 = (p[0] - b->x[0]) * (p[0] - b->x[0]) + (p[1] - b->x[1]) * (p[1] - b->x[1]) + (p[2] - b->x[2]) * (p[2] - b->x[2]);
    inv += 1 / b->mass + (b->inertia > 0 ? r2 / b->inertia : 0);
  }
  return inv > 0 ? 1 / inv : 0;
}
// The factor c/Kt of a pair's tangential dashpot c = 2 zeta sqrt(Kt m*) (node i then gets c/Kt
// times its stiffness), with zeta capped where the explicit step would not carry it, as
// PairWrenchDamping caps the normal one (stable while sqrt(1 + z^2) - z >= a, a = omega dt / 2).
// The contact point slides in every mode that rocks the pair, so omega is bounded by the
// pair's normal and tangential stiffness together over the sliding-rocking mass mt:
// omega^2 = (Kn + Kt) / mt (a lighter bound let a 3 mm cube chatter on its face).
inline double TangentialDashpot(double zeta, double Kt, double Kn, double mstar, double mt, double dt)
{
  if (!(zeta > 0) || !(Kt > 0) || !(mstar > 0)) return 0;
  if (!(mt > 0) || mt > mstar) mt = mstar;
  const double K = Kt + std::max(Kn, 0.0), a = 0.5 * dt * std::sqrt(K / mt);
  if (a >= 1) return 0;
  // zeta is the ratio at (Kt, m*); in that mode the same dashpot has the ratio zeta sqrt(m* Kt / (mt K)).
  const double z = std::min(zeta, StableDampingBound(a) * std::sqrt(mt * K / (mstar * Kt)));
  return 2 * z * std::sqrt(mstar / Kt);
}

// Adds a force f applied at p to the pair's outputs (f acts on B, -f on A).
inline void PairAddForce(ContactPair &pr, const BodyState &A, const BodyState &B, const double p[3], const double f[3])
{
  const double ra[3] = {p[0] - A.x[0], p[1] - A.x[1], p[2] - A.x[2]};
  const double rb[3] = {p[0] - B.x[0], p[1] - B.x[1], p[2] - B.x[2]};
  for (int k = 0; k < 3; ++k) pr.f[k] += f[k];
  pr.tb[0] += rb[1] * f[2] - rb[2] * f[1]; pr.tb[1] += rb[2] * f[0] - rb[0] * f[2]; pr.tb[2] += rb[0] * f[1] - rb[1] * f[0];
  pr.ta[0] -= ra[1] * f[2] - ra[2] * f[1]; pr.ta[1] -= ra[2] * f[0] - ra[0] * f[2]; pr.ta[2] -= ra[0] * f[1] - ra[1] * f[0];
}

// Adds a damping wrench (Fd on B with torque Td on B about B's centroid) to a
// pair, with the opposite wrench on A so that momentum and angular momentum balance.
inline void PairAddWrench(ContactPair &pr, const BodyState &A, const BodyState &B, const double Fd[3], const double Td[3])
{
  const double r[3] = {B.x[0] - A.x[0], B.x[1] - A.x[1], B.x[2] - A.x[2]};
  for (int k = 0; k < 3; ++k) pr.f[k] += Fd[k], pr.tb[k] += Td[k];
  pr.ta[0] -= Td[0] + r[1] * Fd[2] - r[2] * Fd[1];
  pr.ta[1] -= Td[1] + r[2] * Fd[0] - r[0] * Fd[2];
  pr.ta[2] -= Td[2] + r[0] * Fd[1] - r[1] * Fd[0];
}

// A particle material. A run has the default one (-material_*) and any named in
// -materials a,b (options -a_material_*); a shape takes one by -shape_material NAME.
struct Material {
  std::string name;      // empty: the default material
  double density = 2650; // kg/m^3
  double E = 0, nu = 0;  // for Hertz (0: unset)
};

// A contact of the last step (walls have gid_a = -1 - wall plane index).
struct PairReport {
  int64_t gid_a, gid_b;
  double  depth;  // overlap estimate: exact for spheres, deepest node otherwise
  double  n[3];   // normal from A to B
  double  f[3];   // force on B
  PetscInt nodes; // intruding node records
};

} // namespace reef
