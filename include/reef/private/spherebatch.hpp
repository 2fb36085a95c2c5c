// Point laws (linear, hertz) in two loops sharing one normal-force functor:
// PointLawPairs over the pairs of the node path (one point per pair from its
// intrusion records), and SphereBatchKernel, the fast sphere path, which
// evaluates sphere-sphere and sphere-wall contacts straight from the particle
// arrays with no records. A law supplies its normal force as an inline functor
//   double operator()(double d, double vn, double mstar, double Rs, double Es, double Gs, double *kt, double *pe) const
// (force, and the tangential stiffness in *kt, the stored energy in *pe).
#pragma once

#include <reef/contact.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

struct SphereBatch {
  // Particle pairs: candidates (A, B) by local index.
  PetscInt n = 0;
  const std::pair<PetscInt, PetscInt> *cand = nullptr;
  // Sphere-wall pairs: (particle, plane) with the plane's point, inward normal, velocity.
  PetscInt        nw = 0;
  const PetscInt *wall_particle = nullptr;
  const double   *wall_point = nullptr, *wall_normal = nullptr, *wall_velocity = nullptr; // 3 per wall pair
  const double   *wall_E = nullptr, *wall_nu = nullptr;                                  // per wall pair (0: the particle's)
  // Particles.
  const PetscReal *x = nullptr, *v = nullptr, *w = nullptr;
  const double    *radius = nullptr, *mass = nullptr;
  const int64_t   *gid = nullptr;
  double           E = 0, nu = 0; // particle material (0: the law's)
  // History: cached entries hist[hist_slot[c]] / wall_hist[wall_slot[c]], looked up lazily in the table.
  ContactHistory       *table = nullptr;
  ContactHistoryEntry **hist = nullptr, **wall_hist = nullptr;
  const PetscInt       *hist_slot = nullptr, *wall_slot = nullptr;
  const int64_t        *wall_gid = nullptr; // key of each wall pair's plane (-1 - plane)
  double   dt = 0;
  PetscInt step = 0;
  // Particle forces and torques (owned and ghost) to add to, in pair order.
  PetscReal *pf = nullptr, *pt = nullptr;
  PetscInt   n_owned = 0;
  // Optional per-pair report (null: not kept): depth (0: apart), normal, force on B.
  double *f = nullptr, *depth = nullptr, *normal = nullptr, *wf = nullptr, *wdepth = nullptr;
  double   potential = 0;
  PetscInt contacts  = 0; // 2 per contact on this rank, 1 for a pair shared with another rank
  double   worst_depth = 0; // deepest overlap over the smaller diameter, and its pair (walls: gid_a = -1 - plane)
  int64_t  worst_a = 0, worst_b = 0;
};

namespace detail {
// The normal stiffness of a point law at depth d, by a difference (epsd's default k_r).
template <class Normal>
inline double NormalStiffness(const Normal &law, double d, double mstar, double Rs, double Es, double Gs)
{
  double       kt, pe = 0;
  const double dd = 1e-6 * d, f0 = law(d, 0, mstar, Rs, Es, Gs, &kt, &pe);
  return (law(d + dd, 0, mstar, Rs, Es, Gs, &kt, &pe) - f0) / dd;
}
// The rolling couple of a sphere pair (or a sphere on a wall: ma = 0), added to the torques.
template <class Normal>
inline void SphereRolling(const Normal &law, const RollingParams &roll, ContactHistoryEntry *e, const double *wa, const double *wb, double ma, double ra, double mb, double rb,
                          const double n[3], double fn, double delta, double mstar, double Rs, double Es, double Gs, double dt, double *Ta, double *Tb)
{
  static const double zero[3] = {0, 0, 0};
  double              scratch[3] = {0, 0, 0}, *spring = scratch, M[3];
  if (roll.Spring() && e) {
    if (!e->has_roll) e->roll[0] = e->roll[1] = e->roll[2] = 0;
    spring = e->roll, e->has_roll = true;
  }
  const double inv_I = (ma > 0 ? 1 / (0.4 * ma * ra * ra) : 0) + (mb > 0 ? 1 / (0.4 * mb * rb * rb) : 0);
  const double kn    = roll.Spring() && roll.kr == 0 ? NormalStiffness(law, delta, mstar, Rs, Es, Gs) : 0;
  RollingTorque(roll, spring, wa ? wa : zero, wb, inv_I, n, fn, kn, Rs, dt, M);
  for (int k = 0; k < 3; ++k) Tb[k] += M[k];
  if (Ta)
    for (int k = 0; k < 3; ++k) Ta[k] -= M[k];
}
inline ContactHistoryEntry &Spring(ContactHistoryEntry *&slot, ContactHistory &t, int64_t ga, int64_t gb, PetscInt step)
{
  if (!slot) slot = &t.Map()[ContactHistory::Key(ga, gb)];
  ContactHistoryEntry &e = *slot;
  if (e.stamp < step - 1) e.Reset();
  e.stamp = step;
  if (e.springs.empty()) e.springs.push_back({0, {0, 0, 0}});
  return e;
}
inline void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1], c[1] = a[2] * b[0] - a[0] * b[2], c[2] = a[0] * b[1] - a[1] * b[0];
}
} // namespace detail

template <class Normal>
void SphereBatchKernel(const Normal &law, double Elaw, double nulaw, double mu, bool tangential, SphereBatch &b, const RollingParams &roll = RollingParams())
{
  const bool rolling = roll.On(), roll_spring = roll.Spring() && b.table;
  const double Ep = b.E > 0 ? b.E : Elaw, np = b.E > 0 ? b.nu : nulaw;
  const double Es_pp = 1.0 / (2 * (1 - np * np) / Ep), Gs_pp = 1.0 / (4 * (2 - np) * (1 + np) / Ep);
  double       pe = 0;
  for (PetscInt c = 0; c < b.n; ++c) {
    const PetscInt i = b.cand[c].first, j = b.cand[c].second;
    const double  *xa = b.x + 3 * i, *xb = b.x + 3 * j;
    const double   d[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
    const double   dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], ra = b.radius[i], rb = b.radius[j], rr = ra + rb;
    if (dd >= rr * rr || !(dd > 0)) {
      if (b.depth) b.depth[c] = 0;
      continue;
    }
    const double dist = std::sqrt(dd), delta = rr - dist, inv = 1.0 / dist;
    if (delta > b.worst_depth * 2 * std::min(ra, rb)) b.worst_depth = delta / (2 * std::min(ra, rb)), b.worst_a = b.gid[i], b.worst_b = b.gid[j];
    const double n[3] = {d[0] * inv, d[1] * inv, d[2] * inv}, s = ra - 0.5 * delta;
    const double pa[3] = {s * n[0], s * n[1], s * n[2]};                          // contact point relative to A
    const double pb[3] = {pa[0] - d[0], pa[1] - d[1], pa[2] - d[2]};              // relative to B
    const double *va = b.v + 3 * i, *vb = b.v + 3 * j, *wa = b.w + 3 * i, *wb = b.w + 3 * j;
    double        ca[3], cb[3];
    detail::Cross(wa, pa, ca);
    detail::Cross(wb, pb, cb);
    const double vr[3] = {vb[0] + cb[0] - va[0] - ca[0], vb[1] + cb[1] - va[1] - ca[1], vb[2] + cb[2] - va[2] - ca[2]};
    const double vn    = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
    const double mstar = b.mass[i] * b.mass[j] / (b.mass[i] + b.mass[j]), Rs = ra * rb / rr;
    double       kt = 0, pe_c = 0;
    const double fn = law(delta, vn, mstar, Rs, Es_pp, Gs_pp, &kt, &pe_c);
    pe += (i < b.n_owned && j < b.n_owned) ? pe_c : 0.5 * pe_c; // a pair shared with another rank counts half here
    double       f[3] = {fn * n[0], fn * n[1], fn * n[2]};
    ContactHistoryEntry *e = (tangential && kt > 0) || roll_spring ? &detail::Spring(b.hist[b.hist_slot[c]], *b.table, b.gid[i], b.gid[j], b.step) : nullptr;
    if (tangential && kt > 0) {
      double ft[3];
      TangentialUpdate(e->springs[0].s, n, vr, b.dt, kt, fn, mu, ft);
      f[0] += ft[0], f[1] += ft[1], f[2] += ft[2];
    }
    double ta[3], tb[3], mf[3] = {-f[0], -f[1], -f[2]};
    detail::Cross(pa, mf, ta);
    detail::Cross(pb, f, tb);
    double *Fa = b.pf + 3 * i, *Fb = b.pf + 3 * j, *Ta = b.pt + 3 * i, *Tb = b.pt + 3 * j;
    for (int k = 0; k < 3; ++k) Fa[k] -= f[k], Fb[k] += f[k], Ta[k] += ta[k], Tb[k] += tb[k];
    if (rolling) detail::SphereRolling(law, roll, e, wa, wb, b.mass[i], ra, b.mass[j], rb, n, fn, delta, mstar, Rs, Es_pp, Gs_pp, b.dt, Ta, Tb);
    b.contacts += (i < b.n_owned && j < b.n_owned) ? 2 : 1;
    if (b.depth) {
      b.depth[c] = delta;
      for (int k = 0; k < 3; ++k) b.normal[3 * c + k] = n[k], b.f[3 * c + k] = f[k];
    }
  }
  for (PetscInt c = 0; c < b.nw; ++c) {
    const PetscInt i = b.wall_particle[c];
    const double  *x = b.x + 3 * i, *n = b.wall_normal + 3 * c, *p0 = b.wall_point + 3 * c, *u = b.wall_velocity + 3 * c;
    const double   R = b.radius[i], h = n[0] * (x[0] - p0[0]) + n[1] * (x[1] - p0[1]) + n[2] * (x[2] - p0[2]), delta = R - h;
    if (!(delta > 0)) {
      if (b.wdepth) b.wdepth[c] = 0;
      continue;
    }
    if (delta > b.worst_depth * 2 * R) b.worst_depth = delta / (2 * R), b.worst_a = b.wall_gid[c], b.worst_b = b.gid[i];
    const double s = R - 0.5 * delta, pb[3] = {-s * n[0], -s * n[1], -s * n[2]};
    const double *v = b.v + 3 * i, *w = b.w + 3 * i;
    double        cb[3];
    detail::Cross(w, pb, cb);
    const double vr[3] = {v[0] + cb[0] - u[0], v[1] + cb[1] - u[1], v[2] + cb[2] - u[2]};
    const double vn    = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
    const double Ew = b.wall_E[c] > 0 ? b.wall_E[c] : Ep, nw = b.wall_E[c] > 0 ? b.wall_nu[c] : np;
    const double Es = 1.0 / ((1 - np * np) / Ep + (1 - nw * nw) / Ew), Gs = 1.0 / (2 * (2 - np) * (1 + np) / Ep + 2 * (2 - nw) * (1 + nw) / Ew);
    double       kt = 0;
    const double fn = law(delta, vn, b.mass[i], R, Es, Gs, &kt, &pe);
    double       f[3] = {fn * n[0], fn * n[1], fn * n[2]};
    ContactHistoryEntry *e = (tangential && kt > 0) || roll_spring ? &detail::Spring(b.wall_hist[b.wall_slot[c]], *b.table, b.wall_gid[c], b.gid[i], b.step) : nullptr;
    if (tangential && kt > 0) {
      double ft[3];
      TangentialUpdate(e->springs[0].s, n, vr, b.dt, kt, fn, mu, ft);
      f[0] += ft[0], f[1] += ft[1], f[2] += ft[2];
    }
    double tb[3];
    detail::Cross(pb, f, tb);
    for (int k = 0; k < 3; ++k) b.pf[3 * i + k] += f[k], b.pt[3 * i + k] += tb[k];
    if (rolling) detail::SphereRolling(law, roll, e, nullptr, w, 0, 0, b.mass[i], R, n, fn, delta, b.mass[i], R, Es, Gs, b.dt, nullptr, b.pt + 3 * i);
    b.contacts += 2;
    if (b.wdepth) {
      b.wdepth[c] = delta;
      for (int k = 0; k < 3; ++k) b.wf[3 * c + k] = f[k];
    }
  }
  b.potential = pe;
}

// The node-path pairs of a step: each pair reduced to one contact point. The
// normal spring acts at that point; the dashpot acts on the rate of the pair's
// elastic wrench (PairWrenchDamping), not on the velocity of the point, so a
// face that rocks is damped and a grain that rolls is not braked by it. The
// law's damping coefficient c at this depth is read off its functor (the
// force at unit approach speed less the elastic one) and its tangent
// stiffness K by a difference in depth, so that W_d = (c / K) dW/dt is the
// law's own dashpot c d(delta)/dt for a point that does not move over the bodies.
// kt_ratio (-contact_tangential_stiffness ratio): the pair's tangential stiffness follows its
// normal one, kt S^2 where the smooth depth makes the face S^2 stiffer than the law's point.
template <class Normal>
void PointLawPairs(const Normal &law, double Elaw, double nulaw, double mu, bool tangential, ContactWork &wk, bool smooth = false, const RollingParams &roll = RollingParams(),
                   bool kt_ratio = false)
{
  double                        pe = 0;
  std::vector<TangentialSpring> fresh; // scratch of NodeSprings
  for (size_t k = 0; k < wk.pairs->size(); ++k) {
    ContactPair     &pr = (*wk.pairs)[k];
    const BodyState &A = (*wk.state)[2 * k], &B = (*wk.state)[2 * k + 1];
    PointContact     pc;
    // A pair of node patches keeps its patches' (its sphere's) depth; checked once per pair.
    const bool patch_pair = smooth && !pr.analytic && PairHasPatches(pr, *wk.rec);
    if (!ReducePairToPoint(pr, *wk.rec, &pc, smooth && !patch_pair)) continue;
    const double size = A.size > 0 ? std::min(A.size, B.size) : B.size;
    if (pc.d > wk.worst_depth * size) wk.worst_depth = pc.d / size, wk.worst_a = pr.gid_a, wk.worst_b = pr.gid_b;
    const double Ea = A.E > 0 ? A.E : Elaw, na = A.E > 0 ? A.nu : nulaw, Eb = B.E > 0 ? B.E : Elaw, nb = B.E > 0 ? B.nu : nulaw;
    const double Es    = Ea > 0 && Eb > 0 ? 1.0 / ((1 - na * na) / Ea + (1 - nb * nb) / Eb) : 0;
    const double Gs    = Ea > 0 && Eb > 0 ? 1.0 / (2 * (2 - na) * (1 + na) / Ea + 2 * (2 - nb) * (1 + nb) / Eb) : 0;
    const double Rs    = A.radius > 0 ? A.radius * B.radius / (A.radius + B.radius) : B.radius;
    const double mstar = A.mass > 0 ? A.mass * B.mass / (A.mass + B.mass) : B.mass;
    double       vr[3];
    RelativeVelocity(A, B, pc.p, vr);
    double       kt = 0, pe_c = 0, kt1, pe1;
    // An exact sphere point keeps the law's dashpot on the normal velocity (-d(delta)/dt exactly).
    const double vn = pr.analytic ? vr[0] * pc.n[0] + vr[1] * pc.n[1] + vr[2] * pc.n[2] : 0;
    const double fn = law(pc.d, vn, mstar, Rs, Es, Gs, &kt, &pe_c); // elastic, but for exact spheres
    double       f[3] = {fn * pc.n[0], fn * pc.n[1], fn * pc.n[2]};
    ContactHistoryEntry *he = wk.history ? &PairHistory(pr, *wk.history, wk.step) : nullptr;
    // Smooth depth (-contact_point_depth smooth): U(delta) with delta = 4/3 sum w d^3 / sum w d^2, so
    // node i carries law(delta) dDelta/dd_i = fn w_i d_i (4 d_i - 2 delta) / sum w d^2 along its normal,
    // which vanishes as the node enters or leaves (no jump for the wrench dashpot to see); the pair's
    // elastic wrench is theirs, its normal force fn Ss (Ss = 4/3 on a flat face, 1 on a paraboloid)
    // and its stiffness about K Ss^2.
    const Intrusions &rec         = *wk.rec;
    const bool        smooth_pair = smooth && !pr.analytic && !patch_pair;
    double            Ss = 1, sw = 0, sw2 = 0; // sum w d and sum w d^2 over the node records (the shares' denominators)
    if (!pr.analytic)
      for (int dir = 0; dir < 2; ++dir)
        for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r) sw += rec.w[r] * rec.d[r], sw2 += rec.w[r] * rec.d[r] * rec.d[r];
    double Fe[3] = {f[0], f[1], f[2]}, rb0[3] = {pc.p[0] - B.x[0], pc.p[1] - B.x[1], pc.p[2] - B.x[2]};
    double Te[3] = {rb0[1] * f[2] - rb0[2] * f[1], rb0[2] * f[0] - rb0[0] * f[2], rb0[0] * f[1] - rb0[1] * f[0]};
    if (smooth_pair) { // the elastic force goes on node by node; f keeps only what friction adds below
      Ss = 0;
      for (int k = 0; k < 3; ++k) Fe[k] = Te[k] = f[k] = 0;
      for (int dir = 0; dir < 2; ++dir)
        for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r) {
          const double share = rec.w[r] * rec.d[r] * (4 * rec.d[r] - 2 * pc.d) / sw2, fi = fn * share, *n = &rec.n[3 * r], *p = &rec.p[3 * r];
          const double Fi[3] = {fi * n[0], fi * n[1], fi * n[2]}, rb[3] = {p[0] - B.x[0], p[1] - B.x[1], p[2] - B.x[2]};
          Ss += share;
          for (int k = 0; k < 3; ++k) Fe[k] += Fi[k];
          Te[0] += rb[1] * Fi[2] - rb[2] * Fi[1], Te[1] += rb[2] * Fi[0] - rb[0] * Fi[2], Te[2] += rb[0] * Fi[1] - rb[1] * Fi[0];
          PairAddForce(pr, A, B, p, Fi);
        }
    }
    double fnormal = fn * Ss, K = -1, zeta = 0; // K: the pair's normal stiffness, zeta its damping ratio, where they were needed
    if (he && !pr.analytic) {
      const double c  = fn - law(pc.d, 1.0, mstar, Rs, Es, Gs, &kt1, &pe1);
      const double dd = 1e-6 * pc.d;
      K               = (law(pc.d + dd, 0, mstar, Rs, Es, Gs, &kt1, &pe1) - fn) / dd * Ss * Ss;
      if (c > 0 && K > 0) {
        double Fd[3], Td[3];
        zeta = c * Ss / (2 * std::sqrt(K * mstar));
        // (c/K) dW/dt through the shared helper: it scales by 2 zeta sqrt(m*/K), so pass zeta = c / (2 sqrt(K m*))
        // (the law's zeta: c is its dashpot at K_law, and c / sqrt(K) is the same ratio at K = K_law Ss^2 scaled by Ss).
        PairWrenchDamping(*he, A, B, Fe, Te, K, mstar, zeta, wk.dt, Fd, Td);
        PairAddWrench(pr, A, B, Fd, Td);
        fnormal += Fd[0] * pc.n[0] + Fd[1] * pc.n[1] + Fd[2] * pc.n[2];
      }
    }
    if (tangential && kt > 0 && he && pr.analytic) {
      if (he->springs.empty()) he->springs.push_back({0, {0, 0, 0}});
      double ft[3];
      TangentialUpdate(he->springs[0].s, pc.n, vr, wk.dt, kt, fnormal, mu, ft); // capped by mu times the normal force applied
      for (int c = 0; c < 3; ++c) f[c] += ft[c];
    } else if (tangential && kt > 0 && he) {
      // Node path: the friction is spread over the intruding nodes in the shares
      // w_i d_i / sum w d that place the normal force at pc.p, each node with its
      // spring (stiffness kt and cap mu fn in that share). A face then resists
      // twisting and sliding as a whole; one spring at pc.p resisted no twist and
      // let a cube spin and creep on an incline (docs/contact.md). While a node sticks a
      // dashpot 2 zeta sqrt(Kt m*) acts beside its spring, shared like it (as under feng):
      // the normal force of an impact jumps with its dashpot, and without one the springs
      // lagged behind mu F_n, so a sliding impact took less than mu J_n.
      NodeSprings  springs(he->springs, fresh);
      const double kscale = kt_ratio ? Ss * Ss : 1, Kt = kt * kscale;
      // (none for node patches: they are a sphere's exact contact, and keep the sphere kernels' law)
      const bool   patches = patch_pair || (!smooth && PairHasPatches(pr, rec));
      const double ct = patches ? 0 : TangentialDashpot(zeta, Kt, K, mstar, TangentialMass(A, B, pc.p), wk.dt);
      for (int dir = 0; dir < 2; ++dir)
        for (PetscInt r = pr.begin[dir]; r < pr.end[dir]; ++r) {
          const double     share = sw > 0 ? rec.w[r] * rec.d[r] / sw : 0, *p = &rec.p[3 * r];
          double           vri[3], ft[3];
          TangentialSpring sp = springs.Take(rec.node[r]);
          RelativeVelocity(A, B, p, vri);
          TangentialUpdate(sp.s, pc.n, vri, wk.dt, Kt * share, fnormal * share, mu, ft, ct * Kt * share);
          PairAddForce(pr, A, B, p, ft);
          springs.Keep(sp);
        }
      springs.Finish();
    }
    PairAddForce(pr, A, B, pc.p, f);
    if (roll.On()) {
      if (roll.Spring() && roll.kr == 0 && K < 0) K = detail::NormalStiffness(law, pc.d, mstar, Rs, Es, Gs) * Ss * Ss;
      PairRolling(roll, he, pr, A, B, pc.n, fnormal, K, wk.dt);
    }
    pe += pr.share * pe_c;
  }
  wk.potential_energy = pe;
}

} // namespace reef
