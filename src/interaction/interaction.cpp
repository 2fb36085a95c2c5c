// Interactions: candidates to forces (include/reef/private/interaction.hpp).
#include <reef/private/interaction.hpp>
#include <reef/private/spherebatch.hpp>

#include <type_traits>

namespace reef {

PetscErrorCode Interactions::Rebuild(const InteractionInput &in, std::vector<std::pair<PetscInt, PetscInt>> &&cand, double skin)
{
  PetscFunctionBegin;
  const std::vector<WallPlane> &planes = *set_.planes;
  const ShapeLibrary           &lib    = *set_.lib;
  const PetscInt                n      = in.n_owned + in.n_ghost;
  cand_                                = std::move(cand);
  KernelTable();
  // Exact pairs of a fused kind (spheres) go to the law's fused kernel.
  fused_.resize(n);
  for (PetscInt i = 0; i < n; ++i) fused_[i] = set_.batch && NarrowPhaseKindOps(lib[in.shape[i]].kind).fused;
  scand_.clear(), scand_of_.clear();
  cand_slot_.assign(cand_.size(), -1);
  if (set_.batch)
    for (size_t c = 0; c < cand_.size(); ++c)
      if (fused_[cand_[c].first] && fused_[cand_[c].second] && lib[in.shape[cand_[c].first]].kind == lib[in.shape[cand_[c].second]].kind) {
        cand_slot_[c] = (PetscInt)scand_.size();
        scand_.push_back(cand_[c]);
        scand_of_.push_back((PetscInt)c);
      }
  // Walls each particle may touch before the next rebuild: within its radius plus the skin.
  wcand_.clear();
  plane_pts_.resize(3 * planes.size()), plane_vel_.resize(3 * planes.size());
  for (PetscInt i = 0; i < in.n_owned; ++i)
    for (size_t w = 0; w < planes.size(); ++w) {
      double p0[3];
      planes[w].Point(in.time, p0);
      const double *x = in.x + 3 * i, *nw = planes[w].n;
      if (nw[0] * (x[0] - p0[0]) + nw[1] * (x[1] - p0[1]) + nw[2] * (x[2] - p0[2]) < in.radius[i] + skin) wcand_.emplace_back(i, (PetscInt)w);
    }
  // Map entries may have been erased: the cached spring pointers start afresh.
  cand_hist_.assign(cand_.size(), nullptr);
  // What a pair keeps between steps -- its node lists, its frozen force -- describes
  // its two bodies only, so it stays exact across rebuilds and migration: each is
  // carried to its pair's new slot by the pair's key (frozen forces from a checkpoint
  // join at the first rebuild after a restart).
  std::vector<uint64_t> keys(cand_.size()), wkeys((size_t)in.n_owned * planes.size());
  for (size_t c = 0; c < keys.size(); ++c) keys[c] = ContactHistory::Key(in.gid[cand_[c].first], in.gid[cand_[c].second]);
  for (size_t c = 0; c < wkeys.size(); ++c) wkeys[c] = ContactHistory::Key(-1 - (int64_t)(c % planes.size()), in.gid[c / planes.size()]);
  // Node lists exist only for the pairs that reached the narrow phase (null slots are
  // not carried) and move as pointers, not a list's worth of state per candidate.
  auto carry = [](auto &slots, const std::vector<uint64_t> &old_keys, const std::vector<uint64_t> &new_keys, bool on, auto &&seed) {
    using Slot = typename std::decay_t<decltype(slots)>::value_type;
    auto &kept = seed;
    for (size_t c = 0; c < slots.size() && c < old_keys.size(); ++c) {
      if constexpr (std::is_same_v<Slot, std::unique_ptr<NarrowCache>>)
        if (!slots[c]) continue;
      kept[old_keys[c]] = std::move(slots[c]);
    }
    slots.clear();
    slots.resize(on ? new_keys.size() : 0);
    if (kept.empty()) return;
    for (size_t c = 0; c < slots.size(); ++c) {
      auto it = kept.find(new_keys[c]);
      if (it != kept.end()) slots[c] = std::move(it->second);
    }
  };
  carry(cand_cache_, cand_key_, keys, opt_.coherence, std::unordered_map<uint64_t, std::unique_ptr<NarrowCache>>());
  carry(wall_cache_, wall_key_, wkeys, opt_.coherence, std::unordered_map<uint64_t, std::unique_ptr<NarrowCache>>());
  carry(cand_frozen_, cand_key_, keys, set_.sleep, std::move(frozen_restart_));
  carry(wall_frozen_, wall_key_, wkeys, set_.sleep, std::unordered_map<uint64_t, FrozenPair>());
  frozen_restart_.clear();
  cand_key_ = std::move(keys), wall_key_ = std::move(wkeys);
  wall_hist_.assign((size_t)in.n_owned * planes.size(), nullptr);
  PetscFunctionReturn(0);
}

// The pair table as the step reads it, remade when kinds were registered since.
void Interactions::KernelTable()
{
  const size_t nk = (size_t)ShapeKindCount();
  if (nk == nkinds_ && !slot_.empty()) return;
  nkinds_ = nk;
  kernels_.clear();
  slot_.assign(nk * nk, -1);
  for (size_t o = 0; o < nk; ++o)
    for (size_t n = 0; n < nk; ++n) {
      const IntrudeKernelFn fn = NarrowPhasePairKernel((ShapeKind)o, (ShapeKind)n);
      if (!fn) continue;
      size_t s = 0;
      while (s < kernels_.size() && kernels_[s] != fn) ++s;
      if (s == kernels_.size()) kernels_.push_back(fn);
      slot_[o * nk + n] = (int)s;
    }
  jobs_.resize(kernels_.size()), wjobs_.resize(kernels_.size());
}

void Interactions::FillBody(const InteractionInput &in, PetscInt i, BodyState &b) const
{
  const PetscInt       s = in.shape[i];
  const ShapeTemplate &t = (*set_.lib)[s];
  for (int k = 0; k < 3; ++k) b.x[k] = in.x[3 * i + k], b.v[k] = in.v[3 * i + k], b.w[k] = in.w[3 * i + k];
  if (in.round[i] && exact_[s]) // no kernel reads an exact isotropic body's orientation
    for (int k = 0; k < 9; ++k) b.R[k] = (k % 4 == 0) ? 1 : 0;
  else
    for (int k = 0; k < 9; ++k) b.R[k] = in.rot[9 * i + k];
  b.mass   = in.mass[i];
  b.radius = 0.5 * t.equivalent_diameter; // a sphere's radius
  b.size   = t.equivalent_diameter;
  const Material &m = (*set_.mats)[(*set_.tmat)[s]];
  b.E = m.E, b.nu = m.nu;
  b.inertia = t.volume > 0 ? in.mass[i] / t.volume * t.inertia.minCoeff() : 0; // the rolling guard's
  b.shape = &t;
}

// A frozen pair's force from the cache when both bodies are still in the sleep
// the cache was made in (and a wall where it was); otherwise the pair is
// computed this step and kept. Returns whether the cache served it.
bool Interactions::UseFrozen(const InteractionInput &in, FrozenPair &fp, int64_t key_a, int64_t key_b, const double *plane_point, ContactPair &pr, PetscInt k)
{
  const bool same_wall = !plane_point || (fp.plane_point[0] == plane_point[0] && fp.plane_point[1] == plane_point[1] && fp.plane_point[2] == plane_point[2]);
  if (set_.sleep_cache && fp.valid && fp.since_a == key_a && fp.since_b == key_b && same_wall) {
    pr.frozen = &fp;
    for (int q = 0; q < 3; ++q) pr.f[q] = fp.f[q], pr.ta[q] = fp.ta[q], pr.tb[q] = fp.tb[q];
    pr.begin[0] = pr.end[0] = pr.begin[1] = pr.end[1] = rec_.size();
    if (pr.history && fp.touching) pr.history->stamp = in.step; // its springs stay, as they were
    bodies_.emplace_back();
    bodies_.emplace_back();
    sleep_skipped_ += 1;
    return true;
  }
  fp.valid = false, fp.since_a = key_a, fp.since_b = key_b;
  if (plane_point)
    for (int q = 0; q < 3; ++q) fp.plane_point[q] = plane_point[q];
  freeze_now_.push_back({k, &fp});
  return false;
}

// Particle pairs of the node path (and exact pairs outside the fused kernel):
// one pair and two bodies per candidate whose bounding spheres overlap, each
// side a job of its SDF owner's kind, every kind's jobs in one kernel call.
void Interactions::PairJobs(const InteractionInput &in)
{
  const ShapeLibrary &lib = *set_.lib;
  const size_t        nc  = cand_.size();
  pairs_.clear();
  bodies_.clear();
  rec_.clear();
  const std::vector<NodePatches> *patches = Patches();
  for (auto &j : jobs_) j.clear();
  for (size_t c = 0; c < nc; ++c) {
    if (cand_slot_[c] >= 0) continue; // sphere pair: the fused kernel
    const PetscInt i = cand_[c].first, j = cand_[c].second;
    const double   d0 = in.x[3 * j] - in.x[3 * i], d1 = in.x[3 * j + 1] - in.x[3 * i + 1], d2 = in.x[3 * j + 2] - in.x[3 * i + 2];
    const double   rr = in.radius[i] + in.radius[j], dd = d0 * d0 + d1 * d1 + d2 * d2;
    if (dd >= rr * rr) continue; // bounding spheres apart
    const PetscInt k = (PetscInt)pairs_.size();
    pairs_.emplace_back();
    ContactPair &pr = pairs_.back();
    pr.a = i, pr.b = j, pr.gid_a = in.gid[i], pr.gid_b = in.gid[j];
    pr.share = (i < in.n_owned && j < in.n_owned) ? 1.0 : 0.5;
    if (set_.history) {
      if (!cand_hist_[c]) cand_hist_[c] = &set_.history->Map()[ContactHistory::Key(pr.gid_a, pr.gid_b)];
      pr.history = cand_hist_[c];
    }
    if (set_.sleep && Asleep(in, i) && Asleep(in, j)) { // both frozen: the force of the frozen state
      FrozenPair &fp = cand_frozen_[c];
      if (UseFrozen(in, fp, SleepKey(in, i), SleepKey(in, j), nullptr, pr, k)) continue;
    }
    if (opt_.coherence) {
      std::unique_ptr<NarrowCache> &nc = cand_cache_[c];
      if (!nc) nc = std::make_unique<NarrowCache>();
      pr.cache = nc.get();
    }
    bodies_.emplace_back();
    bodies_.emplace_back();
    FillBody(in, i, bodies_[2 * k]);
    FillBody(in, j, bodies_[2 * k + 1]);
    const PetscInt       si = in.shape[i], sj = in.shape[j];
    const ShapeTemplate &ta = lib[si], &tb = lib[sj];
    if (patches && (*patches)[si].whole_sphere && (*patches)[sj].whole_sphere) {
      // Two grains whose every node is a patch of one sphere: the analytic sphere pair,
      // with the fitted radii (reef/private/patches.hpp).
      const NodePatches &Pa = (*patches)[si], &Pb = (*patches)[sj];
      BodyState         &A = bodies_[2 * k], &B = bodies_[2 * k + 1];
      A.radius = Pa.sphere_R, B.radius = Pb.sphere_R;
      pr.analytic = true;
      pr.begin[0] = pr.end[0] = pr.begin[1] = pr.end[1] = rec_.size();
      double ca[3], cb[3];
      for (int a = 0; a < 3; ++a) {
        ca[a] = A.x[a] + A.R[3 * a] * Pa.sphere_c[0] + A.R[3 * a + 1] * Pa.sphere_c[1] + A.R[3 * a + 2] * Pa.sphere_c[2];
        cb[a] = B.x[a] + B.R[3 * a] * Pb.sphere_c[0] + B.R[3 * a + 1] * Pb.sphere_c[1] + B.R[3 * a + 2] * Pb.sphere_c[2];
      }
      SpherePairRecord(ca, Pa.sphere_R, cb, Pb.sphere_R, rec_);
      pr.end[0] = rec_.size();
      continue;
    }
    if (const ExactPairFn exact = exact_[si] && exact_[sj] ? NarrowPhaseExactPair(ta.kind, tb.kind) : nullptr) {
      // Exact pairs under a law without the fused kernel: one exact record, the pair table's.
      pr.analytic = true;
      pr.begin[0] = pr.end[0] = pr.begin[1] = pr.end[1] = rec_.size();
      exact(ta, in.x + 3 * i, tb, in.x + 3 * j, rec_);
      pr.end[0] = rec_.size();
      continue;
    }
    // Each side is a job of the pair table's kernel for (SDF owner kind, node owner kind).
    const int s0 = Slot(ta.kind, tb.kind), s1 = Slot(tb.kind, ta.kind);
    if (s0 >= 0) jobs_[s0].push_back(2 * k);
    if (s1 >= 0) jobs_[s1].push_back(2 * k + 1);
  }
  NarrowInput ni{&pairs_, &bodies_, &stats_, in.dt, opt_.reach};
  for (size_t s = 0; s < kernels_.size(); ++s)
    if (!jobs_[s].empty()) kernels_[s](ni, jobs_[s].data(), (PetscInt)jobs_[s].size(), rec_);
  npp_ = pairs_.size();
}

// Particle-wall pairs from the wall candidates of the last rebuild: a fused
// grain's go to the fused kernel's wall records; the others are pairs whose A
// is the plane, a body of analytic SDF (kind Plane) in the node path, each a job
// of the pair table's kernel for (Plane, the grain's kind).
void Interactions::WallJobs(const InteractionInput &in)
{
  const std::vector<WallPlane> &planes = *set_.planes;
  const std::vector<double>    &pE = *set_.plane_E, &pnu = *set_.plane_nu;
  const ShapeLibrary           &lib = *set_.lib;
  const std::vector<NodePatches> *patches = Patches();
  for (auto &j : wjobs_) j.clear();
  for (size_t w = 0; w < planes.size(); ++w) planes[w].Point(in.time, &plane_pts_[3 * w]), planes[w].Velocity(in.time, &plane_vel_[3 * w]);
  if (plane_tpl_.size() != planes.size()) {
    plane_tpl_.clear();
    for (const WallPlane &pl : planes) plane_tpl_.push_back(PlaneTemplate(pl.name, pl.n));
  }
  for (const auto &[i, w] : wcand_) {
    const WallPlane &pl = planes[w];
    if (!pl.Active(in.time)) continue;
    const double *p0 = &plane_pts_[3 * w], *u = &plane_vel_[3 * w], *x = in.x + 3 * i;
    const double  h = pl.n[0] * (x[0] - p0[0]) + pl.n[1] * (x[1] - p0[1]) + pl.n[2] * (x[2] - p0[2]);
    if (h >= in.radius[i]) continue;
    if (fused_[i]) {
      bw_particle_.push_back(i), bw_slot_.push_back((PetscInt)(i * planes.size() + w)), bw_gid_.push_back(-1 - (int64_t)w);
      for (int c = 0; c < 3; ++c) bw_point_.push_back(p0[c]), bw_normal_.push_back(pl.n[c]), bw_vel_.push_back(u[c]);
      bw_E_.push_back(pE[w]), bw_nu_.push_back(pnu[w]);
      continue;
    }
    const PetscInt k = (PetscInt)pairs_.size();
    pairs_.emplace_back();
    ContactPair &pr = pairs_.back();
    pr.a = -1 - (PetscInt)w, pr.b = i, pr.gid_a = -1 - (int64_t)w, pr.gid_b = in.gid[i];
    if (set_.history) {
      ContactHistoryEntry *&hc = wall_hist_[(size_t)i * planes.size() + w];
      if (!hc) hc = &set_.history->Map()[ContactHistory::Key(pr.gid_a, pr.gid_b)];
      pr.history = hc;
    }
    if (set_.sleep && Asleep(in, i) && u[0] == 0 && u[1] == 0 && u[2] == 0) { // a frozen grain on a wall at rest
      FrozenPair &fp = wall_frozen_[(size_t)i * planes.size() + w];
      if (UseFrozen(in, fp, 0, SleepKey(in, i), p0, pr, k)) continue;
    }
    if (opt_.coherence) {
      std::unique_ptr<NarrowCache> &nc = wall_cache_[(size_t)i * planes.size() + w];
      if (!nc) nc = std::make_unique<NarrowCache>();
      pr.cache = nc.get();
    }
    pr.begin[0] = pr.end[0] = pr.begin[1] = pr.end[1] = rec_.size();
    bodies_.emplace_back();
    bodies_.emplace_back();
    BodyState &A = bodies_[2 * k];
    for (int c = 0; c < 3; ++c) A.x[c] = x[c] - h * pl.n[c], A.v[c] = u[c], A.w[c] = 0;
    for (int c = 0; c < 9; ++c) A.R[c] = (c % 4 == 0) ? 1 : 0;
    A.mass = 0, A.radius = 0, A.size = 0, A.shape = &plane_tpl_[w];
    FillBody(in, i, bodies_[2 * k + 1]);
    if (patches && (*patches)[in.shape[i]].npatch > 0) bodies_[2 * k + 1].patches = &(*patches)[in.shape[i]]; // walls only read them
    A.E = pE[w] > 0 ? pE[w] : bodies_[2 * k + 1].E, A.nu = pE[w] > 0 ? pnu[w] : bodies_[2 * k + 1].nu; // unset: the particle's
    const ShapeTemplate &t = lib[in.shape[i]];
    if (exact_[in.shape[i]]) {
      pr.analytic = true;
      NarrowPhaseKindOps(t.kind).exact_plane(t, x, pl.n, h, rec_);
    } else if (const int s = Slot(ShapeKind::Plane, t.kind); s >= 0) wjobs_[s].push_back(2 * k); // nodes of the grain behind the plane, by the kernels below
    pr.end[0] = rec_.size();
  }
  NarrowInput ni{&pairs_, &bodies_, &stats_, in.dt, opt_.reach};
  for (size_t s = 0; s < kernels_.size(); ++s)
    if (!wjobs_[s].empty()) kernels_[s](ni, wjobs_[s].data(), (PetscInt)wjobs_[s].size(), rec_);
}

// The fused kernel adds its forces straight into the particle arrays; the law
// fills each pair's force, which is then summed in pair order.
PetscErrorCode Interactions::Forces(const InteractionInput &in, InteractionResult *res)
{
  PetscFunctionBegin;
  if (set_.batch) {
    const size_t ns = scand_.size(), nw = bw_particle_.size();
    SphereBatch  b;
    b.n = (PetscInt)ns, b.cand = scand_.data(), b.nw = (PetscInt)nw, b.wall_particle = bw_particle_.data();
    b.wall_point = bw_point_.data(), b.wall_normal = bw_normal_.data(), b.wall_velocity = bw_vel_.data(), b.wall_E = bw_E_.data(), b.wall_nu = bw_nu_.data();
    b.x = in.x, b.v = in.v, b.w = in.w, b.radius = in.radius, b.mass = in.mass, b.gid = in.gid, b.E = set_.E, b.nu = set_.nu;
    b.table = set_.history, b.hist = cand_hist_.data(), b.hist_slot = scand_of_.data();
    b.wall_hist = wall_hist_.data(), b.wall_slot = bw_slot_.data(), b.wall_gid = bw_gid_.data();
    b.dt = in.dt, b.step = in.step, b.pf = in.f, b.pt = in.t, b.n_owned = in.n_owned;
    if (set_.record) {
      bdepth_.resize(ns), bnormal_.resize(3 * ns), bf_.resize(3 * ns), bw_depth_.resize(nw), bw_f_.resize(3 * nw);
      b.depth = bdepth_.data(), b.normal = bnormal_.data(), b.f = bf_.data(), b.wdepth = bw_depth_.data(), b.wf = bw_f_.data();
    }
    PetscCall(set_.law->ComputeSphereBatch(b));
    res->potential += b.potential;
    res->contacts += b.contacts;
  }
  ContactWork wk;
  wk.pairs = &pairs_, wk.rec = &rec_, wk.state = &bodies_, wk.history = set_.history, wk.dt = in.dt, wk.step = in.step;
  if (!pairs_.empty()) PetscCall(set_.law->ComputeForces(wk));
  res->potential += wk.potential_energy;
  for (auto &[k, fp] : freeze_now_) { // pairs of two frozen bodies computed this step: keep their force
    const ContactPair &p = pairs_[k];
    fp->valid = true;
    fp->touching = p.end[0] != p.begin[0] || p.end[1] != p.begin[1];
    fp->nodes = (p.end[0] - p.begin[0]) + (p.end[1] - p.begin[1]);
    PointContact pc;
    if (ReducePairToPoint(p, rec_, &pc)) fp->depth = pc.d, fp->n[0] = pc.n[0], fp->n[1] = pc.n[1], fp->n[2] = pc.n[2];
    else fp->depth = 0, fp->n[0] = fp->n[1] = fp->n[2] = 0;
    for (int q = 0; q < 3; ++q) fp->f[q] = p.f[q], fp->ta[q] = p.ta[q], fp->tb[q] = p.tb[q];
  }
  freeze_now_.clear();
  // Pairs are in candidate order (by gid A, gid B), then wall pairs by particle.
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const ContactPair &p = pairs_[k];
    if (p.end[0] == p.begin[0] && p.end[1] == p.begin[1] && !(p.frozen && p.frozen->touching)) continue;
    if (k < npp_) {
      const bool ghost = (p.a >= in.n_owned) || (p.b >= in.n_owned); // computed on two ranks: half a contact each
      res->contacts += ghost ? 1 : 2;
      for (int q = 0; q < 3; ++q) in.f[3 * p.a + q] -= p.f[q], in.t[3 * p.a + q] += p.ta[q];
    } else res->contacts += 2;
    for (int q = 0; q < 3; ++q) in.f[3 * p.b + q] += p.f[q], in.t[3 * p.b + q] += p.tb[q];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Interactions::Compute(const InteractionInput &in, InteractionResult *res)
{
  PetscFunctionBegin;
  // For every particle, in an order that does not depend on the rank count:
  // sphere pairs (fused kernel, by gid), sphere walls, other pairs (by gid), other walls.
  res->potential = 0, res->contacts = 0;
  PetscCall(PetscLogEventBegin(REEF_NarrowPhase, 0, 0, 0, 0));
  PairJobs(in);
  PetscCall(PetscLogEventEnd(REEF_NarrowPhase, 0, 0, 0, 0));
  bw_particle_.clear(), bw_slot_.clear(), bw_gid_.clear(), bw_point_.clear(), bw_normal_.clear(), bw_vel_.clear(), bw_E_.clear(), bw_nu_.clear();
  if (!wcand_.empty()) {
    PetscCall(PetscLogEventBegin(REEF_Walls, 0, 0, 0, 0));
    WallJobs(in);
    PetscCall(PetscLogEventEnd(REEF_Walls, 0, 0, 0, 0));
  }
  PetscCall(PetscLogEventBegin(REEF_ContactLaw, 0, 0, 0, 0));
  PetscCall(Forces(in, res));
  PetscCall(PetscLogEventEnd(REEF_ContactLaw, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Interactions::Reports(const InteractionInput &in, std::vector<PairReport> *out) const
{
  PetscFunctionBegin;
  std::vector<PairReport> &mine = *out;
  for (const ContactPair &p : pairs_) {
    if (p.end[0] == p.begin[0] && p.end[1] == p.begin[1] && !(p.frozen && p.frozen->touching)) continue;
    const bool mineA = p.a >= 0 ? p.a < in.n_owned : p.b < in.n_owned; // a pair with a ghost is reported by A's owner
    if (!mineA) continue;
    PairReport   r;
    PointContact pc;
    r.gid_a = p.gid_a, r.gid_b = p.gid_b, r.nodes = (p.end[0] - p.begin[0]) + (p.end[1] - p.begin[1]);
    if (p.frozen) r.nodes = p.frozen->nodes, r.depth = p.frozen->depth, r.n[0] = p.frozen->n[0], r.n[1] = p.frozen->n[1], r.n[2] = p.frozen->n[2];
    else if (ReducePairToPoint(p, rec_, &pc)) r.depth = pc.d, r.n[0] = pc.n[0], r.n[1] = pc.n[1], r.n[2] = pc.n[2];
    else r.depth = 0, r.n[0] = r.n[1] = r.n[2] = 0;
    for (int k = 0; k < 3; ++k) r.f[k] = p.f[k];
    PetscCallCXX(mine.push_back(r));
  }
  for (size_t s = 0; s < scand_.size() && set_.batch; ++s) {
    if (!(bdepth_[s] > 0) || scand_[s].first >= in.n_owned) continue;
    PairReport r;
    r.gid_a = in.gid[scand_[s].first], r.gid_b = in.gid[scand_[s].second], r.depth = bdepth_[s], r.nodes = 1;
    for (int k = 0; k < 3; ++k) r.n[k] = bnormal_[3 * s + k], r.f[k] = bf_[3 * s + k];
    PetscCallCXX(mine.push_back(r));
  }
  for (size_t s = 0; s < bw_particle_.size() && set_.batch; ++s) {
    if (!(bw_depth_[s] > 0)) continue;
    PairReport r;
    r.gid_a = bw_gid_[s], r.gid_b = in.gid[bw_particle_[s]], r.depth = bw_depth_[s], r.nodes = 1;
    for (int k = 0; k < 3; ++k) r.n[k] = bw_normal_[3 * s + k], r.f[k] = bw_f_[3 * s + k];
    PetscCallCXX(mine.push_back(r));
  }
  PetscFunctionReturn(0);
}

} // namespace reef
