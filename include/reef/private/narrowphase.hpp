// Narrow-phase kernels: surface nodes of one body tested against the SDF of
// the other. One template instantiation per SDF kind; the core calls each
// kind's kernel once per step with all of that kind's jobs (no per-node or
// per-contact virtual call).
//
// An evaluator type for a kind provides, over its template data:
//   explicit Eval(const ShapeTemplate &t);
//   double Sdf(const double p[3], double g[3]) const;   // Phi (> 0 inside) and grad Phi, body frame
//   bool   BallOutside(const double c[3], double r) const; // ball (c, r) certainly outside
//   double OutsideRadius(const double c[3]) const;          // a radius r with BallOutside(c, r') for every r' < r (0: no bound)
#pragma once

#include <reef/contact.hpp>
#include <reef/private/patches.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace reef {

// Job j of a step: pair k = jobs[j] >> 1, direction jobs[j] & 1
// (0: nodes of B in the SDF of A; 1: nodes of A in the SDF of B).
struct NarrowStats {
  double   evals  = 0; // node evaluations (SDF and node bounds)
  PetscInt built  = 0; // node lists made (-narrow_coherence)
  PetscInt served = 0; // pair sides served from a list
};
// Reach policy of the node lists, relative to the bounding radius R of I: a new pair
// starts with `steps` steps at its relative speed (at least `floor`); a list used up
// in fewer than 8 steps gets at least twice its reach and `steps` steps at the rate it
// moved (up to `cap`); one that served 256 steps with the motion under a quarter of it
// halves (down to NARROW_REACH_MIN) -- a short list in a settled bed. A flowing
// pair's list is remade often but stays narrow: a remake costs what the band of nodes
// within reach costs, and so does every step, as the listed nodes are evaluated while
// they approach (a pair passing at 0.1-3 m/s was cheapest with a reach of 3-7% of R;
// 32 steps and up to 30% cost up to twice as much; docs/contact-cost.md). Options
// -narrow_reach_steps, -narrow_reach_floor, -narrow_reach_cap; the records do not
// depend on them (the lists are exact), only the cost.
struct NarrowReach {
  double steps = 12, floor = 3e-2, cap = 8e-2;
};
// The policy from -narrow_reach_steps, -narrow_reach_floor and -narrow_reach_cap
// (defaults as above), checked: steps > 0, 0 < floor <= cap <= 1.
PetscErrorCode NarrowReachFromOptions(MPI_Comm comm, NarrowReach *r);
inline constexpr double NARROW_REACH_MIN = 1e-3;
struct NarrowInput {
  std::vector<ContactPair>     *pairs;
  const std::vector<BodyState> *state; // 2 per pair: A, B
  NarrowStats                  *stats = nullptr;
  double                        dt    = 0; // the step (s): a new list's reach from the bodies' velocities (0: the floor)
  NarrowReach                   reach = {};
};

using IntrudeKernelFn = void (*)(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out);
// Exact one-point contacts a kind may offer in place of its nodes while
// -contact_sphere_analytic is on: two bodies of the kind (centroids xa, xb,
// overlapping bounding spheres), and one body at height h above a plane of
// inward normal n. Each pushes at most one record (depth, normal from A to B,
// point) into rec.
using ExactPairFn  = void (*)(const ShapeTemplate &ta, const double xa[3], const ShapeTemplate &tb, const double xb[3], Intrusions &rec);
using ExactPlaneFn = void (*)(const ShapeTemplate &t, const double x[3], const double n[3], double h, Intrusions &rec);
// What the time step needs to know of a shape kind, registered with it from the
// kind's own folder, so that Sim and the pair pipeline treat every kind alike.
struct ShapeKindOps {
  IntrudeKernelFn kernel      = nullptr; // nodes of one body in the SDF of a body of this kind
  bool            isotropic   = false;   // the SDF ignores orientation: none integrated without torque, no rotation matrix
  ExactPairFn     exact_pair  = nullptr; // exact pairs of two bodies of this kind
  ExactPlaneFn    exact_plane = nullptr; // exact contact with a wall plane
  bool            fused       = false;   // exact pairs run in the law's fused kernel from centroids and bounding radii alone
};
// A new kind: the next free id (the built-in kinds keep the ids of enum ShapeKind);
// the same name again gives the same id with the new operations.
PetscErrorCode      ShapeKindRegister(const char name[], const ShapeKindOps &ops, ShapeKind *kind);
// The operations of a kind of known id (the built-in kinds; NarrowPhaseRegisterKernel: the kernel alone).
PetscErrorCode      NarrowPhaseRegisterKind(ShapeKind kind, const ShapeKindOps &ops);
PetscErrorCode      NarrowPhaseRegisterKernel(ShapeKind kind, IntrudeKernelFn fn);
PetscInt            ShapeKindCount(); // one past the largest id registered
const ShapeKindOps &NarrowPhaseKindOps(ShapeKind kind);
IntrudeKernelFn     NarrowPhaseGetKernel(ShapeKind kind);
// The pair tables. (SDF owner kind, node owner kind) -> the kernel of that pair side:
// the owner kind's kernel unless a row for the two kinds is registered (a kernel that
// knows both). (kind of A, kind of B) -> the exact one-point contact of the pair, used
// when both templates take exact contacts: the kind's exact_pair for two of one kind,
// else a registered row (A is the body of smaller gid; none: the node path).
PetscErrorCode  NarrowPhaseRegisterPair(ShapeKind owner, ShapeKind nodes, IntrudeKernelFn fn);
PetscErrorCode  NarrowPhaseRegisterExactPair(ShapeKind a, ShapeKind b, ExactPairFn fn);
IntrudeKernelFn NarrowPhasePairKernel(ShapeKind owner, ShapeKind nodes);
ExactPairFn     NarrowPhaseExactPair(ShapeKind a, ShapeKind b);

// Temporal coherence of one pair side (nodes of I in the SDF of O). The side
// keeps the nodes whose ball of radius `reach` is not certainly outside O
// (Eval::BallOutside, the bound of the full scan), made in the frame (M0, t0).
// While every node of I stays within reach of where it was then -- for node x,
// |(M - M0) x + (t - t0)| <= |M - M0|_2 rho + |t - t0| with rho = max |x| --
// a node off the list is certainly outside, so the list gives the records of
// the full scan, in the same (ascending node) order and bit for bit. M and M0
// are rotations, so M - M0 = M0 (M0^T M - I) has the singular values of R - I
// for the rotation R = M0^T M by angle a: 2 sin(a/2) twice and 0, hence
// |M - M0|_2 = |M - M0|_F / sqrt(2) (the rounding of M's orthogonality, ~1e-16,
// is inside the 1e-12 (rho + |t|) added to every bound).
struct NarrowSide {
  std::vector<PetscInt> nodes;           // ascending
  std::vector<float>    clear;           // per listed node: it cannot reach O while `moved` stays under this (rounded down)
  std::vector<float>    block_clear;     // min of clear over each NARROW_BLOCK listed nodes: a block above `moved` is skipped whole
  double   M0[9] = {0}, t0[3] = {0};
  double   Mp[9] = {0}, tp[3] = {0};     // the frame of the last step served
  double   moved = 0;                    // sum over the steps served of each step's motion bound: bounds any node's path since the list was made
  double   clear_min = 0;                // min of clear: while moved stays under it, the side has no record and its nodes are not visited
  double   reach = 0;                    // allowed motion (m); 0: no list yet
  double   rho   = 0;                    // max |x| over the nodes of I (body frame)
  PetscInt uses  = 0;                    // steps served since the list was made
  // Across lists: `path` sums each step's motion bound since the pair's first list, and
  // cluster k of I cannot reach O while path < cluster_clear[k] (its clearance when
  // last tested, plus the path then). A new list skips such a cluster without a lookup
  // when it stays out for the list's whole reach; records are as without it.
  double              path = 0;
  std::vector<double> cluster_clear;
};
struct NarrowCache {
  NarrowSide side[2]; // [dir], as the jobs
};

// Listed nodes per block of block_clear. A flowing bed lists ~200 nodes per side and
// evaluates a few per step: the scan then reads one float per 16 nodes.
inline constexpr size_t NARROW_BLOCK = 16;

// Phi, grad Phi and OutsideRadius at one point: from one evaluation where the
// evaluator offers it (SdfClear), else from its two calls.
template <class Eval, class = void>
struct HasSdfClear : std::false_type {};
template <class Eval>
struct HasSdfClear<Eval, std::void_t<decltype(std::declval<const Eval &>().SdfClear(nullptr, nullptr, nullptr))>> : std::true_type {};
template <class Eval>
inline double SdfClear(const Eval &e, const double q[3], double g[3], double *clear)
{
  if constexpr (HasSdfClear<Eval>::value) return e.SdfClear(q, g, clear);
  else {
    *clear = e.OutsideRadius(q);
    return e.Sdf(q, g);
  }
}
// SdfClear, or for a node beyond the evaluator's box where it offers one (SdfClearOff)
// *off set and only *clear given, from no lookup: such a node is outside, no record.
template <class Eval, class = void>
struct HasSdfClearOff : std::false_type {};
template <class Eval>
struct HasSdfClearOff<Eval, std::void_t<decltype(std::declval<const Eval &>().SdfClearOff(nullptr, nullptr, nullptr, nullptr))>> : std::true_type {};
template <class Eval>
inline double SdfClearOff(const Eval &e, const double q[3], double g[3], double *clear, bool *off)
{
  if constexpr (HasSdfClearOff<Eval>::value) return e.SdfClearOff(q, g, clear, off);
  else {
    *off = false;
    return SdfClear(e, q, g, clear);
  }
}
// The float next to f >= 0, up or down: std::nextafter for these arguments (the bit
// pattern of a non-negative float orders as the value), without its library call.
inline float FloatStep(float f, int dir)
{
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  u = dir > 0 ? u + 1 : (u ? u - 1 : 0);
  std::memcpy(&f, &u, sizeof f);
  return f;
}
// BallOutside(c, r), with in *rc a radius about c whose ball is outside O: OutsideRadius(c)
// when the ball is not outside, and where the evaluator offers it (BallOutsideClear) also
// when it is, from the same evaluation (else 0 then: nothing known).
template <class Eval, class = void>
struct HasBallOutsideClear : std::false_type {};
template <class Eval>
struct HasBallOutsideClear<Eval, std::void_t<decltype(std::declval<const Eval &>().BallOutsideClear(nullptr, 0.0, nullptr))>> : std::true_type {};
template <class Eval>
inline bool BallOutsideClear(const Eval &e, const double c[3], double r, double *rc)
{
  if constexpr (HasBallOutsideClear<Eval>::value) return e.BallOutsideClear(c, r, rc);
  else {
    if (e.BallOutside(c, r)) {
      *rc = 0;
      return true;
    }
    *rc = e.OutsideRadius(c);
    return false;
  }
}
// The float next to: rounded down to float, so still a bound.
inline float ClearanceFloat(double r)
{
  float f = (float)r;
  if ((double)f > r) f = FloatStep(f, -1);
  return f;
}

// Two spheres (centres ca, cb, radii Ra, Rb): overlap Ra + Rb - d along the line of
// centres, the point midway through the overlap; no record when apart.
inline void SpherePairRecord(const double ca[3], double Ra, const double cb[3], double Rb, Intrusions &rec)
{
  const double d0 = cb[0] - ca[0], d1 = cb[1] - ca[1], d2 = cb[2] - ca[2];
  const double rr = Ra + Rb, dd = d0 * d0 + d1 * d1 + d2 * d2;
  const double d = std::sqrt(dd), delta = rr - d;
  if (!(delta > 0 && d > 0)) return;
  const double n[3] = {d0 / d, d1 / d, d2 / d}, s = Ra - 0.5 * delta;
  const double pt[3] = {ca[0] + s * n[0], ca[1] + s * n[1], ca[2] + s * n[2]};
  rec.push(0, delta, n, pt, 1.0);
}

struct PlaneEval;
// Node i of I, a patch node (reef/private/patches.hpp), against the plane of inward
// normal n (O's frame): the record of its osculating sphere -- depth delta_i, at the
// sphere's deepest point, the plane's curvature 0 -- weighted by omega_i there, or
// none. q_O = M q_I + t as in IntrudeKernel.
inline void EmitPatch(const NodePatches &P, const SurfaceNodes &nd, PetscInt i, const double n[3], const double M[9], const double t[3], const BodyState &O, const BodyState &I,
                      Intrusions &out, NodePatchSum *memo)
{
  const double kap = P.kappa[i];
  const double R = 1 / kap, c[3] = {P.cx[i], P.cy[i], P.cz[i]};
  const double co[3] = {M[0] * c[0] + M[1] * c[1] + M[2] * c[2] + t[0], M[3] * c[0] + M[4] * c[1] + M[5] * c[2] + t[1], M[6] * c[0] + M[7] * c[1] + M[8] * c[2] + t[2]};
  const double delta = R - (n[0] * co[0] + n[1] * co[1] + n[2] * co[2]);
  if (!(delta > 0)) return;
  const double m[3] = {M[0] * n[0] + M[3] * n[1] + M[6] * n[2], M[1] * n[0] + M[4] * n[1] + M[7] * n[2], M[2] * n[0] + M[5] * n[1] + M[8] * n[2]}; // n in I's frame
  const double q[3] = {c[0] - R * m[0], c[1] - R * m[1], c[2] - R * m[2]};
  double       dom[3];
  const double om = NodePatchWeightGrad(P, nd, i, q, dom, memo);
  if (!(om > 0)) return;
  // A turn dphi (world) of I moves q by R (dphi_I x m), dphi_I = R_I^T dphi: d(ln omega)/dphi = R R_I (m x grad omega) / omega.
  const double mg[3] = {(m[1] * dom[2] - m[2] * dom[1]) * R / om, (m[2] * dom[0] - m[0] * dom[2]) * R / om, (m[0] * dom[1] - m[1] * dom[0]) * R / om};
  const double gw[3] = {I.R[0] * mg[0] + I.R[1] * mg[1] + I.R[2] * mg[2], I.R[3] * mg[0] + I.R[4] * mg[1] + I.R[5] * mg[2], I.R[6] * mg[0] + I.R[7] * mg[1] + I.R[8] * mg[2]};
  const double po[3] = {co[0] - R * n[0], co[1] - R * n[1], co[2] - R * n[2]};
  const double pw[3] = {O.R[0] * po[0] + O.R[1] * po[1] + O.R[2] * po[2] + O.x[0], O.R[3] * po[0] + O.R[4] * po[1] + O.R[5] * po[2] + O.x[1],
                        O.R[6] * po[0] + O.R[7] * po[1] + O.R[8] * po[2] + O.x[2]};
  const double nw[3] = {O.R[0] * n[0] + O.R[1] * n[1] + O.R[2] * n[2], O.R[3] * n[0] + O.R[4] * n[1] + O.R[5] * n[2], O.R[6] * n[0] + O.R[7] * n[1] + O.R[8] * n[2]};
  out.push_patch(i, delta, nw, pw, om * 2 * M_PI * delta * R, kap, gw);
}

// The evaluator of a job: a wall moved out by the margin of I's node patches.
template <class Eval>
inline Eval NarrowEval(const ShapeTemplate &t, const BodyState &I)
{
  if constexpr (std::is_same_v<Eval, PlaneEval>) return Eval(t, I.patches ? I.patches->margin : 0.0);
  else return Eval(t);
}

// A settled bed's pair side is served from its list with a few node evaluations and
// little arithmetic, so its cost is the memory misses of its data: the side itself
// (heap, one per pair), its list, I's nodes and O's SDF data (one template per grain
// in a bed of distinct grains). The kernel fetches them ahead, in two stages: the side
// NARROW_AHEAD jobs on, then the data its vectors point to two jobs before its turn.
// Prefetches change no result (GCC/Clang builtin; 4 ahead and 1 job gave about the same).
inline constexpr PetscInt NARROW_AHEAD = 8;
inline void NarrowPrefetch(const void *p, size_t bytes)
{
  const char *c = static_cast<const char *>(p);
  for (size_t o = 0; o < bytes; o += 64) __builtin_prefetch(c + o);
}
inline void NarrowPrefetchSide(const std::vector<ContactPair> &pairs, PetscInt job)
{
  if (const NarrowCache *c = pairs[job >> 1].cache) NarrowPrefetch(&c->side[job & 1], sizeof(NarrowSide));
}
inline void NarrowPrefetchData(const NarrowInput &in, PetscInt job)
{
  const PetscInt k = job >> 1;
  const int      dir = (int)(job & 1);
  const BodyState &O = (*in.state)[2 * k + dir], &I = (*in.state)[2 * k + 1 - dir];
  if (O.shape) NarrowPrefetch(O.shape->geometry.get(), 64);
  if (I.shape) NarrowPrefetch(&I.shape->nodes, sizeof(SurfaceNodes));
  if (const NarrowCache *c = (*in.pairs)[k].cache) {
    const NarrowSide &s = c->side[dir];
    if (!s.block_clear.empty()) __builtin_prefetch(s.block_clear.data()), __builtin_prefetch(s.clear.data()), __builtin_prefetch(s.nodes.data());
  }
}

// The parts of IntrudeKernel below run once per job or per node: forced inline, so
// that the kernel compiles to the one loop it was written as (no call, no spill of
// the job's frame to memory).
#define REEF_NARROW_INLINE inline __attribute__((always_inline))

// One job of IntrudeKernel: the nodes of I in the SDF of O, placed in O's frame by
// q_O = M q_I + t with M = R_O^T R_I, t = R_O^T (x_I - x_O), the evaluator of O,
// and where the records and the count of node evaluations go.
template <class Eval>
struct NarrowJob {
  const BodyState    &O; // owner of the SDF
  const BodyState    &I; // owner of the nodes
  const SurfaceNodes &nd;
  // Node i's coordinates, from the interleaved copy SurfaceNodesCluster makes with the
  // clusters (nodes are reached through clusters only).
  const double *xyzw;
  // Node patches against a wall: every test is made against the plane moved out by the
  // patches' margin, so that a node whose patch may reach the wall is evaluated (and
  // listed) exactly as a node that may touch it.
  const Eval   e;
  const int    dir;
  const double sgn; // normal from A to B: outward of A, or inward of B
  double       M[9], t[3];
  Intrusions  &out;
  size_t      &evals;

  REEF_NARROW_INLINE NarrowJob(const BodyState &o, const BodyState &i, int d, Intrusions &rec, size_t &nevals)
    : O(o), I(i), nd(i.shape->nodes), xyzw(nd.xyzw.data()), e(NarrowEval<Eval>(*o.shape, i)), dir(d), sgn(d == 0 ? -1.0 : 1.0), out(rec), evals(nevals)
  {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) M[3 * a + b] = O.R[0 + a] * I.R[0 + b] + O.R[3 + a] * I.R[3 + b] + O.R[6 + a] * I.R[6 + b];
      t[a] = O.R[0 + a] * (I.x[0] - O.x[0]) + O.R[3 + a] * (I.x[1] - O.x[1]) + O.R[6 + a] * (I.x[2] - O.x[2]);
    }
  }
  REEF_NARROW_INLINE void Node(PetscInt i, double &x, double &y, double &z) const { x = xyzw[4 * i], y = xyzw[4 * i + 1], z = xyzw[4 * i + 2]; }
  // Node i in O's frame.
  REEF_NARROW_INLINE void Place(PetscInt i, double q[3]) const
  {
    double x, y, z;
    Node(i, x, y, z);
    q[0] = M[0] * x + M[1] * y + M[2] * z + t[0], q[1] = M[3] * x + M[4] * y + M[5] * z + t[1], q[2] = M[6] * x + M[7] * y + M[8] * z + t[2];
  }
  // Node i with Phi and grad Phi of O at its place: a record when it is inside.
  REEF_NARROW_INLINE void EmitAt(PetscInt i, double phi, const double g[3]) const
  {
    if constexpr (std::is_same_v<Eval, PlaneEval>)
      if (I.patches) {
        if (I.patches->kappa[i] > 0) { // a patch; none outside the moved plane (the lists skip those)
          if (phi > 0) EmitPatch(*I.patches, nd, i, e.n, M, t, O, I, out, &e.memo);
          return;
        }
        phi -= e.shift; // a point node: its depth behind the plane itself
      }
    if (!(phi > 0)) return;
    const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(gn > 0)) return; // a stationary point of the SDF gives no direction
    double x, y, z;
    Node(i, x, y, z);
    const double s     = sgn / gn;
    const double nw[3] = {s * (O.R[0] * g[0] + O.R[1] * g[1] + O.R[2] * g[2]), s * (O.R[3] * g[0] + O.R[4] * g[1] + O.R[5] * g[2]),
                          s * (O.R[6] * g[0] + O.R[7] * g[1] + O.R[8] * g[2])};
    const double pw[3] = {I.R[0] * x + I.R[1] * y + I.R[2] * z + I.x[0], I.R[3] * x + I.R[4] * y + I.R[5] * z + I.x[1],
                          I.R[6] * x + I.R[7] * y + I.R[8] * z + I.x[2]};
    out.push(dir == 0 ? i : -1 - i, phi, nw, pw, nd.w[i], gn);
  }
  // Node i at q (O's frame), evaluated: its record, if any.
  REEF_NARROW_INLINE void Emit(PetscInt i, const double q[3]) const
  {
    ++evals;
    double g[3];
    if constexpr (HasSdfClearOff<Eval>::value) { // no lookup off the box: no record there
      double       r;
      bool         off;
      const double phi = e.SdfClearOff(q, g, &r, &off);
      if (!off) EmitAt(i, phi, g);
    } else EmitAt(i, e.Sdf(q, g), g);
  }
};

// The motion bound of a listed side: *move since its list was made (from the list's
// frame), *inc this step's (from the last step's frame), each + the rounding of q and
// of M's orthogonality.
template <class Eval>
REEF_NARROW_INLINE void NarrowSideMotion(const NarrowJob<Eval> &J, const NarrowSide &co, double *move, double *inc)
{
  const double *M = J.M, *t = J.t;
  double        dm = 0, dt = 0, tn = 0;
  for (int a = 0; a < 9; ++a) dm += (M[a] - co.M0[a]) * (M[a] - co.M0[a]);
  for (int a = 0; a < 3; ++a) dt += (t[a] - co.t0[a]) * (t[a] - co.t0[a]), tn += t[a] * t[a];
  *move = std::sqrt(0.5 * dm) * co.rho + std::sqrt(dt) + 1e-12 * (co.rho + std::sqrt(tn));
  double dp = 0, tq = 0;
  for (int a = 0; a < 9; ++a) dp += (M[a] - co.Mp[a]) * (M[a] - co.Mp[a]);
  for (int a = 0; a < 3; ++a) tq += (t[a] - co.tp[a]) * (t[a] - co.tp[a]);
  *inc = std::sqrt(0.5 * dp) * co.rho + std::sqrt(tq) + 1e-12 * (co.rho + std::sqrt(tn));
}

// A step served from the side's list, inc its motion bound. The path of a node since
// the list was made is at most `moved`, the sum of each step's bound (as `move`, from
// the last step's frame). A listed node whose clearance is above it is still outside:
// skipped (the records, in node order, are those of evaluating every listed node). An
// evaluated node r away from O stays outside while the path from here is under r: its
// clearance becomes moved + r, so a node that does not approach is evaluated again only
// after it has travelled its distance, not at every step from then on.
template <class Eval>
REEF_NARROW_INLINE void NarrowServe(const NarrowJob<Eval> &J, NarrowSide *co, double inc)
{
  co->moved += inc;
  for (int a = 0; a < 9; ++a) co->Mp[a] = J.M[a];
  for (int a = 0; a < 3; ++a) co->tp[a] = J.t[a];
  const double moved = co->moved;
  if (moved < co->clear_min) return; // every listed node is still outside
  // Compared in float against moved rounded up: a node skipped is still one whose
  // clearance is above moved (one at the rounding is evaluated, which is always exact).
  // A block whose least clearance is above it is skipped whole; the nodes evaluated,
  // and their order, are those of a node scan.
  float mf = (float)moved;
  if ((double)mf < moved) mf = FloatStep(mf, +1);
  const size_t nl   = co->nodes.size(), nb = co->block_clear.size();
  float       *cl   = co->clear.data(), *bc = co->block_clear.data();
  float        cmin = std::numeric_limits<float>::infinity();
  for (size_t b = 0; b < nb; ++b) {
    if (bc[b] > mf) {
      cmin = std::min(cmin, bc[b]);
      continue;
    }
    const size_t kend = std::min(nl, (b + 1) * NARROW_BLOCK);
    float        bm   = std::numeric_limits<float>::infinity();
    for (size_t k = b * NARROW_BLOCK; k < kend; ++k) {
      if (cl[k] > mf) {
        bm = std::min(bm, cl[k]);
        continue;
      }
      const PetscInt i = co->nodes[k];
      double         q[3], g[3], r;
      J.Place(i, q);
      ++J.evals;
      bool         off;
      const double phi = SdfClearOff(J.e, q, g, &r, &off);
      if (r > 0) cl[k] = ClearanceFloat(moved + r);
      bm = std::min(bm, cl[k]);
      if (!off) J.EmitAt(i, phi, g);
    }
    bc[b] = bm;
    cmin  = std::min(cmin, bm);
  }
  co->clear_min = cmin;
}

// The reach of a new pair's first list: enough for in.reach.steps at the bodies'
// relative speed (I's centre in O's frame and I's spin relative to O), at least the
// floor (R: I's bounding radius). Nothing is known yet of the clusters: each is tested.
template <class Eval>
REEF_NARROW_INLINE double NarrowFirstReach(const NarrowInput &in, const NarrowJob<Eval> &J, NarrowSide *co, double R)
{
  const BodyState &O = J.O, &I = J.I;
  co->path = 0;
  co->cluster_clear.assign(J.nd.clusters.size(), 0.0); // a cache starts with reach 0
  double reach = in.reach.floor * R;
  if (in.dt > 0) {
    double dv[3], dw[3], r[3];
    for (int a = 0; a < 3; ++a) dv[a] = I.v[a] - O.v[a], dw[a] = I.w[a] - O.w[a], r[a] = I.x[a] - O.x[a];
    const double wr[3] = {O.w[1] * r[2] - O.w[2] * r[1], O.w[2] * r[0] - O.w[0] * r[2], O.w[0] * r[1] - O.w[1] * r[0]};
    const double sv    = std::sqrt((dv[0] - wr[0]) * (dv[0] - wr[0]) + (dv[1] - wr[1]) * (dv[1] - wr[1]) + (dv[2] - wr[2]) * (dv[2] - wr[2]));
    reach              = std::max(reach, in.reach.steps * in.dt * (sv + std::sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2]) * J.nd.rho));
  }
  return reach;
}

// An empty list of the given reach, made in the job's frame.
template <class Eval>
REEF_NARROW_INLINE void NarrowListStart(const NarrowJob<Eval> &J, NarrowSide *co, double reach)
{
  co->nodes.clear(), co->clear.clear(), co->block_clear.clear();
  co->reach = reach, co->uses = 0;
  for (int a = 0; a < 9; ++a) co->M0[a] = co->Mp[a] = J.M[a];
  for (int a = 0; a < 3; ++a) co->t0[a] = co->tp[a] = J.t[a];
  co->moved = 0, co->clear_min = std::numeric_limits<double>::infinity();
  co->rho = J.nd.rho; // computed once per template, not per list
}

// GCC 12 cannot tell that an evaluator leaves g unset only where it sets *off (no record
// then, g unread), once SdfClearOff is inlined here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The full scan of I's nodes, cluster by cluster: the records, and with a side (co) its
// new list of the nodes that may reach O within `reach`.
template <class Eval>
REEF_NARROW_INLINE void NarrowScan(const NarrowJob<Eval> &J, NarrowSide *co, double reach)
{
  const SurfaceNodes &nd = J.nd;
  const double       *M = J.M, *t = J.t;
  for (size_t ci = 0; ci < nd.clusters.size(); ++ci) {
    const NodeCluster &cl = nd.clusters[ci];
    // Out for the whole reach of this list since its last test (the path from that
    // test to now, then at most the reach): no node of it can reach O meanwhile.
    if (co && co->path + reach < co->cluster_clear[ci]) continue;
    const double c[3] = {M[0] * cl.c[0] + M[1] * cl.c[1] + M[2] * cl.c[2] + t[0], M[3] * cl.c[0] + M[4] * cl.c[1] + M[5] * cl.c[2] + t[1],
                         M[6] * cl.c[0] + M[7] * cl.c[1] + M[8] * cl.c[2] + t[2]};
    // The cluster is culled when its ball grown by the reach is outside O (BallOutside
    // first: its early tests spare an SH evaluator the series). Of one that is not,
    // rc: a ball about its centre smaller than this is outside O, so a node within
    // rc - reach of the centre is too (its ball lies in such a ball), unevaluated.
    double     rc;
    const bool culled = BallOutsideClear(J.e, c, cl.r + reach, &rc);
    if (co) co->cluster_clear[ci] = rc > cl.r ? co->path + (rc - cl.r) : 0.0;
    if (culled) continue;
    const double rin = rc - reach, rin2 = rin > 0 ? rin * rin : -1.0;
    for (PetscInt i = cl.begin; i < cl.end; ++i) {
      double x, y, z;
      J.Node(i, x, y, z);
      const double dx = x - cl.c[0], dy = y - cl.c[1], dz = z - cl.c[2];
      if (dx * dx + dy * dy + dz * dz < rin2) continue;
      double q[3];
      J.Place(i, q);
      if (co) {
        ++J.evals;
        double       g[3], r; // r: the bound of BallOutside, below r the node's ball is outside
        bool         off;
        const double phi = SdfClearOff(J.e, q, g, &r, &off);
        if (reach < r) continue; // cannot reach O within the list's life
        const float cr = ClearanceFloat(r);
        if (co->nodes.size() % NARROW_BLOCK == 0) co->block_clear.push_back(cr);
        else co->block_clear.back() = std::min(co->block_clear.back(), cr);
        co->nodes.push_back(i);
        co->clear.push_back(cr);
        co->clear_min = std::min(co->clear_min, (double)cr);
        if (!off) J.EmitAt(i, phi, g);
        continue;
      }
      J.Emit(i, q);
    }
  }
}
#pragma GCC diagnostic pop

template <class Eval>
void IntrudeKernel(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out)
{
  std::vector<ContactPair> &pairs = *in.pairs;
  size_t                    evals = 0;
  PetscInt                  built = 0, served = 0;
  for (PetscInt j = 0; j < std::min(njobs, NARROW_AHEAD); ++j) NarrowPrefetchSide(pairs, jobs[j]);
  for (PetscInt j = 0; j < njobs; ++j) {
    if (j + NARROW_AHEAD < njobs) NarrowPrefetchSide(pairs, jobs[j + NARROW_AHEAD]);
    if (j + 2 < njobs) NarrowPrefetchData(in, jobs[j + 2]);
    const PetscInt        k   = jobs[j] >> 1;
    const int             dir = (int)(jobs[j] & 1);
    const NarrowJob<Eval> J((*in.state)[2 * k + dir], (*in.state)[2 * k + 1 - dir], dir, out, evals);
    pairs[k].begin[dir] = out.size();
    NarrowSide *co      = pairs[k].cache ? &pairs[k].cache->side[dir] : nullptr;
    double      reach   = 0; // > 0: make a new list with this reach
    if (co) {
      const double R = J.I.shape->bounding_radius;
      if (co->reach > 0) {
        double move, inc;
        NarrowSideMotion(J, *co, &move, &inc);
        co->path += inc; // this step's bound, onto the path in any case
        if (move < co->reach && !(co->uses >= 256 && move < 0.25 * co->reach && co->reach > NARROW_REACH_MIN * R)) {
          ++co->uses, ++served;
          NarrowServe(J, co, inc);
          pairs[k].end[dir] = out.size();
          continue;
        }
        // A list used up in fewer than 8 steps: at least twice the reach, and enough
        // for in.reach.steps at the rate the pair moved.
        reach = move < co->reach ? 0.5 * co->reach : (co->uses < 8 ? std::max(2 * co->reach, in.reach.steps * move / (co->uses + 1)) : co->reach);
      } else reach = NarrowFirstReach(in, J, co, R);
      reach = std::min(std::max(reach, NARROW_REACH_MIN * R), in.reach.cap * R);
      NarrowListStart(J, co, reach);
      ++built;
    }
    NarrowScan(J, co, reach);
    pairs[k].end[dir] = out.size();
  }
  if (in.stats) in.stats->evals += (double)evals, in.stats->built += built, in.stats->served += served;
}

// Sphere evaluator: Phi = R - |p|.
struct SphereEval {
  double R;
  explicit SphereEval(const ShapeTemplate &t) : R(static_cast<const SphereGeometry *>(t.geometry.get())->radius) {}
  double Sdf(const double p[3], double g[3]) const
  {
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (r > 0) { g[0] = -p[0] / r; g[1] = -p[1] / r; g[2] = -p[2] / r; }
    else { g[0] = g[1] = g[2] = 0; }
    return R - r;
  }
  bool   BallOutside(const double c[3], double r) const { return std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) - r > R; }
  double OutsideRadius(const double c[3]) const { return std::max(0.0, (std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) - R) * (1 - 1e-9)); }
};
// The sphere kind's operations: its node kernel, exact pair and plane contacts, the fused kernel.
ShapeKindOps SphereKindOps();

// Plane wall, as the SDF owner of a wall pair: its frame has the identity rotation
// and its origin on the plane, so Phi = -(n . p) > 0 behind the plane.
struct PlaneGeometry {
  double n[3] = {0, 0, 1}; // unit normal, pointing into the domain
};
struct PlaneEval {
  double n[3];
  double shift = 0; // the plane moved out by this (node patches' margin): Phi + shift
  mutable NodePatchSum memo; // the weights' sum at the job's last patch point (EmitPatch)
  explicit PlaneEval(const ShapeTemplate &t, double out = 0) : shift(out)
  {
    const PlaneGeometry *g = static_cast<const PlaneGeometry *>(t.geometry.get());
    n[0] = g->n[0], n[1] = g->n[1], n[2] = g->n[2];
  }
  double Sdf(const double p[3], double g[3]) const
  {
    g[0] = -n[0], g[1] = -n[1], g[2] = -n[2];
    return shift - (n[0] * p[0] + n[1] * p[1] + n[2] * p[2]);
  }
  bool   BallOutside(const double c[3], double r) const { return n[0] * c[0] + n[1] * c[1] + n[2] * c[2] - shift > r; }
  double OutsideRadius(const double c[3]) const { return std::max(0.0, (n[0] * c[0] + n[1] * c[1] + n[2] * c[2] - shift) * (1 - 1e-9)); }
};
// A ShapeKind::Plane template for a wall of unit normal n.
ShapeTemplate PlaneTemplate(const std::string &name, const double n[3]);

} // namespace reef
