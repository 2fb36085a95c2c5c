// The particle swarm: fields, domain decomposition, migration to owner
// ranks, the PetscSF ghost halo, neighbour lists and the migration of
// contact history.
//
// Ghosts are copies of particles owned by other ranks that lie within
// 2 r_max + skin of this rank's subdomain, appended at the tail of the swarm.
// A pair with a ghost is computed on both ranks with the same arguments
// (A = smaller gid), each rank applying the force to its own particle, so no
// forces travel back and results do not depend on the rank count.
#include <reef/private/narrowphase.hpp>
#include <reef/private/simimpl.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace reef {

PetscErrorCode SimImpl::CreateSwarm()
{
  PetscFunctionBegin;
  // Domain: given, or the box around particles and walls with room to move.
  if (!domain_set_) {
    double lo[3] = {PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL}, hi[3] = {-PETSC_MAX_REAL, -PETSC_MAX_REAL, -PETSC_MAX_REAL}, glo[3], ghi[3];
    for (auto &p : pending_)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p.x[a]), hi[a] = std::max(hi[a], p.x[a]);
    for (auto &pl : planes_)
      for (int a = 0; a < 3; ++a)
        if (std::fabs(pl.n[a]) > 0.5) lo[a] = std::min(lo[a], pl.p0[a]), hi[a] = std::max(hi[a], pl.p0[a]);
    PetscCallMPI(MPI_Allreduce(lo, glo, 3, MPI_DOUBLE, MPI_MIN, comm_));
    PetscCallMPI(MPI_Allreduce(hi, ghi, 3, MPI_DOUBLE, MPI_MAX, comm_));
    const double r = lib_.MaxBoundingRadius();
    double       L = 0;
    for (int a = 0; a < 3; ++a) {
      if (glo[a] > ghi[a]) glo[a] = ghi[a] = 0; // no particles at all
      L = std::max(L, ghi[a] - glo[a]);
    }
    for (int a = 0; a < 3; ++a) lo_[a] = glo[a] - 0.5 * L - 10 * r, hi_[a] = ghi[a] + 0.5 * L + 10 * r;
  }
  for (int a = 0; a < 3; ++a)
    PetscCheck(hi_[a] > lo_[a], comm_, PETSC_ERR_ARG_OUTOFRANGE, "-domain_hi must exceed -domain_lo on every axis (axis %d: %g <= %g)", a, hi_[a], lo_[a]);
  PetscCall(decomp_.Create(comm_, size_, lo_.data(), hi_.data())); // the DMDA's ownership ranges: the first cuts
  PetscCall(DMCreate(comm_, &sw_));
  PetscCall(DMSetType(sw_, DMSWARM));
  PetscCall(DMSetDimension(sw_, 3));
  PetscCall(DMSwarmSetType(sw_, DMSWARM_BASIC));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::X, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::V, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::W, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::Q, 4, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::F, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::T, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::XREF, 3, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::SHAPE, 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::FLAGS, 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::GID, 1, PETSC_INT64));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw_, field::CALM, 1, PETSC_INT));
  PetscCall(DMSwarmFinalizeFieldRegister(sw_));
  PetscCall(DMSwarmSetLocalSizes(sw_, 0, 64));
  PetscCallMPI(MPI_Type_contiguous(3, MPIU_REAL, &real3_));
  PetscCallMPI(MPI_Type_commit(&real3_));
  PetscCallMPI(MPI_Type_contiguous(4, MPIU_REAL, &real4_));
  PetscCallMPI(MPI_Type_commit(&real4_));
  n_owned_ = n_ghost_ = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::GetFields()
{
  PetscFunctionBegin;
  if (held_) PetscFunctionReturn(0);
  PetscCheck(sw_, comm_, PETSC_ERR_ORDER, "The particles are not set up yet: call SimImpl::SetUp() before stepping, writing output or asking for statistics");
  PetscCall(DMSwarmGetField(sw_, field::X, NULL, NULL, (void **)&fl_.x));
  PetscCall(DMSwarmGetField(sw_, field::V, NULL, NULL, (void **)&fl_.v));
  PetscCall(DMSwarmGetField(sw_, field::W, NULL, NULL, (void **)&fl_.w));
  PetscCall(DMSwarmGetField(sw_, field::Q, NULL, NULL, (void **)&fl_.q));
  PetscCall(DMSwarmGetField(sw_, field::F, NULL, NULL, (void **)&fl_.f));
  PetscCall(DMSwarmGetField(sw_, field::T, NULL, NULL, (void **)&fl_.t));
  PetscCall(DMSwarmGetField(sw_, field::XREF, NULL, NULL, (void **)&fl_.xref));
  PetscCall(DMSwarmGetField(sw_, field::SHAPE, NULL, NULL, (void **)&fl_.shape));
  PetscCall(DMSwarmGetField(sw_, field::FLAGS, NULL, NULL, (void **)&fl_.flags));
  PetscCall(DMSwarmGetField(sw_, field::GID, NULL, NULL, (void **)&fl_.gid));
  PetscCall(DMSwarmGetField(sw_, field::CALM, NULL, NULL, (void **)&fl_.calm));
  held_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::RestoreFields()
{
  PetscFunctionBegin;
  if (!held_) PetscFunctionReturn(0);
  PetscCall(DMSwarmRestoreField(sw_, field::X, NULL, NULL, (void **)&fl_.x));
  PetscCall(DMSwarmRestoreField(sw_, field::V, NULL, NULL, (void **)&fl_.v));
  PetscCall(DMSwarmRestoreField(sw_, field::W, NULL, NULL, (void **)&fl_.w));
  PetscCall(DMSwarmRestoreField(sw_, field::Q, NULL, NULL, (void **)&fl_.q));
  PetscCall(DMSwarmRestoreField(sw_, field::F, NULL, NULL, (void **)&fl_.f));
  PetscCall(DMSwarmRestoreField(sw_, field::T, NULL, NULL, (void **)&fl_.t));
  PetscCall(DMSwarmRestoreField(sw_, field::XREF, NULL, NULL, (void **)&fl_.xref));
  PetscCall(DMSwarmRestoreField(sw_, field::SHAPE, NULL, NULL, (void **)&fl_.shape));
  PetscCall(DMSwarmRestoreField(sw_, field::FLAGS, NULL, NULL, (void **)&fl_.flags));
  PetscCall(DMSwarmRestoreField(sw_, field::GID, NULL, NULL, (void **)&fl_.gid));
  PetscCall(DMSwarmRestoreField(sw_, field::CALM, NULL, NULL, (void **)&fl_.calm));
  fl_   = Fields();
  held_ = false;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Rebuild()
{
  PetscFunctionBegin;
  PetscCall(Migrate());
  PetscCall(BuildGhosts());
  PetscCall(BuildNeighbours());
  ++rebuilds_;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Migrate()
{
  PetscInt nbefore, nafter;
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Migrate, 0, 0, 0, 0));
  PetscCall(RestoreFields());
  // Drop the ghosts, then append particles added since the last rebuild.
  PetscCall(DMSwarmSetLocalSizes(sw_, n_owned_, -1));
  n_ghost_ = 0;
  if (!pending_.empty()) {
    const PetscInt n0 = n_owned_;
    PetscCall(DMSwarmAddNPoints(sw_, (PetscInt)pending_.size()));
    n_owned_ += (PetscInt)pending_.size();
    PetscCall(GetFields());
    for (size_t k = 0; k < pending_.size(); ++k) {
      const ParticleRecord &p = pending_[k];
      const PetscInt        i = n0 + (PetscInt)k;
      for (int c = 0; c < 3; ++c) fl_.x[3 * i + c] = p.x[c], fl_.v[3 * i + c] = p.v[c], fl_.w[3 * i + c] = p.w[c], fl_.f[3 * i + c] = p.f[c], fl_.t[3 * i + c] = p.t[c]; // forces: zero, or a checkpoint's
      for (int c = 0; c < 4; ++c) fl_.q[4 * i + c] = p.q[c];
      fl_.shape[i] = p.shape, fl_.flags[i] = p.flags, fl_.gid[i] = p.gid, fl_.calm[i] = p.calm;
    }
    pending_.clear();
    PetscCall(RestoreFields());
  }
  PetscCall(DMSwarmGetSize(sw_, &nbefore));
  // Particles outside the domain: an error naming the first one, or a counted removal.
  {
    PetscCall(GetFields());
    double bad[4] = {-1, 0, 0, 0};
    std::vector<PetscInt> out;
    for (PetscInt i = 0; i < n_owned_; ++i) {
      const double *x = fl_.x + 3 * i;
      bool          in = true;
      for (int a = 0; a < 3; ++a) in = in && x[a] >= lo_[a] && x[a] <= hi_[a];
      if (in) continue;
      if (remove_outside_) out.push_back(i);
      else if (bad[0] < 0) bad[0] = (double)fl_.gid[i], bad[1] = x[0], bad[2] = x[1], bad[3] = x[2];
    }
    PetscCall(RestoreFields());
    std::vector<double> all(4 * size_);
    PetscCallMPI(MPI_Allgather(bad, 4, MPI_DOUBLE, all.data(), 4, MPI_DOUBLE, comm_));
    for (PetscMPIInt r = 0; r < size_; ++r)
      PetscCheck(all[4 * r] < 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
                 "Particle %.0f is outside the domain at step %" PetscInt_FMT " (t = %g s): position (%g, %g, %g), domain [%g, %g] x [%g, %g] x [%g, %g]. Enlarge -domain_lo/-domain_hi, "
                 "or pass -domain_remove_outside to remove such particles",
                 all[4 * r], step_, time_, all[4 * r + 1], all[4 * r + 2], all[4 * r + 3], lo_[0], hi_[0], lo_[1], hi_[1], lo_[2], hi_[2]);
    for (auto it = out.rbegin(); it != out.rend(); ++it) PetscCall(DMSwarmRemovePointAtIndex(sw_, *it)); // from the back: the last point fills each hole
    PetscInt nrem = (PetscInt)out.size(), grem;
    PetscCallMPI(MPI_Allreduce(&nrem, &grem, 1, MPIU_INT, MPI_SUM, comm_));
    if (grem) PetscCall(PetscPrintf(comm_, "Removed %" PetscInt_FMT " particles that left the domain at step %" PetscInt_FMT "\n", grem, step_));
    removed_ += grem;
    nbefore -= grem;
    PetscCall(DMSwarmGetLocalSize(sw_, &n_owned_));
  }
  if (size_ > 1) {
    PetscInt   *rank;
    if (decomp_.Balanced()) PetscCall(BalanceCuts());
    PetscCall(GetFields());
    std::vector<PetscMPIInt> dest(n_owned_);
    for (PetscInt i = 0; i < n_owned_; ++i) dest[i] = (PetscMPIInt)decomp_.Owner(fl_.x + 3 * i);
    if (use_history_) PetscCall(MigrateHistory(dest));
    PetscCall(RestoreFields());
    PetscCall(DMSwarmGetField(sw_, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    for (PetscInt i = 0; i < n_owned_; ++i) rank[i] = dest[i];
    PetscCall(DMSwarmRestoreField(sw_, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    PetscCall(DMSwarmMigrate(sw_, PETSC_TRUE));
    PetscCall(DMSwarmGetLocalSize(sw_, &n_owned_));
  }
  PetscCall(DMSwarmGetSize(sw_, &nafter));
  PetscCheck(nafter == nbefore, comm_, PETSC_ERR_PLIB, "Migration lost particles: %" PetscInt_FMT " before, %" PetscInt_FMT " after", nbefore, nafter);
  PetscCall(PetscLogEventEnd(REEF_Migrate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// The cost estimate of -domain_balance: 1 for a sphere on the exact kernels, 1 + nodes/60
// for a grain on the node path (about 100 for 6,000 nodes: the measured cost ratio of an
// LS grain to a sphere in a bed).
PetscErrorCode SimImpl::BalanceCuts()
{
  PetscFunctionBegin;
  PetscCall(GetFields());
  std::vector<double> wt(lib_.Size()), w(n_owned_);
  for (PetscInt s = 0; s < lib_.Size(); ++s) wt[s] = inter_.Exact(s) ? 1.0 : 1.0 + lib_[s].nodes.size() / 60.0;
  for (PetscInt i = 0; i < n_owned_; ++i) w[i] = wt[fl_.shape[i]];
  PetscCall(decomp_.Balance(comm_, lo_.data(), hi_.data(), n_owned_, fl_.x, w.data()));
  PetscCall(RestoreFields());
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::BuildGhosts()
{
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Ghosts, 0, 0, 0, 0));
  PetscCall(PetscSFDestroy(&ghost_sf_));
  n_ghost_ = 0;
  if (size_ > 1) {
    PetscCall(GetFields());
    const double gw = 2 * lib_.MaxBoundingRadius() + skin_;
    // Which of my particles each rank needs: those within gw of its subdomain box.
    std::vector<std::vector<PetscInt>> send(size_);
    for (PetscInt i = 0; i < n_owned_; ++i) {
      const double *x = fl_.x + 3 * i;
      for (PetscMPIInt r = 0; r < size_; ++r) {
        if (r == rank_) continue;
        if (decomp_.Distance2(r, x) < gw * gw) send[r].push_back(i);
      }
    }
    PetscCall(RestoreFields());
    std::vector<PetscMPIInt> scount(size_), rcount(size_), sdispl(size_ + 1, 0), rdispl(size_ + 1, 0);
    for (int r = 0; r < size_; ++r) scount[r] = (PetscMPIInt)send[r].size();
    PetscCallMPI(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm_));
    for (int r = 0; r < size_; ++r) sdispl[r + 1] = sdispl[r] + scount[r], rdispl[r + 1] = rdispl[r] + rcount[r];
    std::vector<PetscInt> sidx(sdispl[size_]), ridx(rdispl[size_]);
    for (int r = 0; r < size_; ++r) std::copy(send[r].begin(), send[r].end(), sidx.begin() + sdispl[r]);
    PetscCallMPI(MPI_Alltoallv(sidx.data(), scount.data(), sdispl.data(), MPIU_INT, ridx.data(), rcount.data(), rdispl.data(), MPIU_INT, comm_));
    n_ghost_ = rdispl[size_];
    PetscSFNode *remote;
    PetscInt    *local;
    PetscCall(PetscMalloc1(n_ghost_, &remote));
    PetscCall(PetscMalloc1(n_ghost_, &local));
    for (int r = 0; r < size_; ++r)
      for (PetscInt k = rdispl[r]; k < rdispl[r + 1]; ++k) remote[k].rank = r, remote[k].index = ridx[k], local[k] = n_owned_ + k;
    PetscCall(PetscSFCreate(comm_, &ghost_sf_));
    PetscCall(PetscSFSetGraph(ghost_sf_, n_owned_, n_ghost_, local, PETSC_OWN_POINTER, remote, PETSC_OWN_POINTER));
    PetscCall(PetscSFSetUp(ghost_sf_));
    PetscCall(DMSwarmSetLocalSizes(sw_, n_owned_ + n_ghost_, -1));
    PetscCall(GetFields());
    PetscCall(PetscSFBcastBegin(ghost_sf_, MPIU_INT, fl_.shape, fl_.shape, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(ghost_sf_, MPIU_INT, fl_.shape, fl_.shape, MPI_REPLACE));
    PetscCall(PetscSFBcastBegin(ghost_sf_, MPIU_INT, fl_.flags, fl_.flags, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(ghost_sf_, MPIU_INT, fl_.flags, fl_.flags, MPI_REPLACE));
    PetscCall(PetscSFBcastBegin(ghost_sf_, MPI_INT64_T, fl_.gid, fl_.gid, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(ghost_sf_, MPI_INT64_T, fl_.gid, fl_.gid, MPI_REPLACE));
    PetscCall(PetscSFBcastBegin(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE));
    PetscCall(PetscSFBcastEnd(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE));
    PetscCall(RestoreFields());
  }
  PetscCall(GetFields());
  UpdateDerived();
  PetscCall(PetscLogEventEnd(REEF_Ghosts, 0, 0, 0, 0));
  PetscCall(UpdateGhosts());
  for (PetscInt i = 0; i < 3 * n_owned_; ++i) fl_.xref[i] = fl_.x[i];
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::UpdateGhosts()
{
  PetscFunctionBegin;
  if (!ghost_sf_) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(REEF_Ghosts, 0, 0, 0, 0));
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.x, fl_.x, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.v, fl_.v, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.w, fl_.w, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real4_, fl_.q, fl_.q, MPI_REPLACE));
  if (sleep_.On()) PetscCall(PetscSFBcastBegin(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE)); // who is asleep
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.x, fl_.x, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.v, fl_.v, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.w, fl_.w, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real4_, fl_.q, fl_.q, MPI_REPLACE));
  if (sleep_.On()) PetscCall(PetscSFBcastEnd(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE));
  PetscCall(PetscLogEventEnd(REEF_Ghosts, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::BuildNeighbours()
{
  std::vector<std::pair<PetscInt, PetscInt>> all, cand;
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_BroadPhase, 0, 0, 0, 0));
  const PetscInt n = n_owned_ + n_ghost_;
  PetscCall(det_->FindPairs(n, fl_.x, bradius_.data(), skin_, all));
  for (auto [i, j] : all) {
    if (i >= n_owned_ && j >= n_owned_) continue; // both ghosts: another rank's pair
    if (fl_.gid[i] < fl_.gid[j]) cand.emplace_back(i, j);
    else cand.emplace_back(j, i);
  }
  // A canonical order, the same on every rank: by (gid A, gid B).
  std::sort(cand.begin(), cand.end(), [&](const std::pair<PetscInt, PetscInt> &p, const std::pair<PetscInt, PetscInt> &q) {
    return fl_.gid[p.first] != fl_.gid[q.first] ? fl_.gid[p.first] < fl_.gid[q.first] : fl_.gid[p.second] < fl_.gid[q.second];
  });
  // Keep only the history of contacts this rank still computes.
  if (use_history_) {
    history_.Prune(step_ - 1);
    if (size_ > 1) {
      std::unordered_map<int64_t, char> owned;
      for (PetscInt i = 0; i < n_owned_; ++i) owned[fl_.gid[i]] = 1;
      auto &m = history_.Map();
      for (auto it = m.begin(); it != m.end();) {
        const int64_t ga = (int64_t)(int32_t)(it->first >> 32), gb = (int64_t)(int32_t)(it->first & 0xffffffffu);
        if (owned.count(ga) || owned.count(gb)) ++it;
        else it = m.erase(it);
      }
    }
  }
  // The pair pipeline takes the candidates, finds the walls near each particle and
  // carries each pair's state to its new slot.
  PetscCall(inter_.Rebuild(PairInput(), std::move(cand), skin_));
  t_rebuild_ = time_;
  PetscCall(PetscLogEventEnd(REEF_BroadPhase, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// Sends each history entry to the new owners of its owned particles.
PetscErrorCode SimImpl::MigrateHistory(const std::vector<PetscMPIInt> &dest)
{
  PetscFunctionBegin;
  std::unordered_map<int64_t, PetscMPIInt> where;
  for (PetscInt i = 0; i < n_owned_; ++i) where[fl_.gid[i]] = dest[i];
  std::vector<std::vector<double>> out(size_);
  for (auto &[key, e] : history_.Map()) {
    const int64_t ga = (int64_t)(int32_t)(key >> 32), gb = (int64_t)(int32_t)(key & 0xffffffffu);
    PetscMPIInt   to[2] = {-1, -1};
    if (where.count(ga)) to[0] = where[ga];
    if (where.count(gb)) to[1] = where[gb];
    if (to[1] == to[0]) to[1] = -1;
    for (PetscMPIInt r : to) {
      if (r < 0 || r == rank_) continue;
      auto &o = out[r];
      o.push_back((double)ga), o.push_back((double)gb), o.push_back((double)e.stamp), o.push_back((double)e.Rows());
      e.ForEachRow([&o](PetscInt node, const double *s) { o.push_back((double)node), o.push_back(s[0]), o.push_back(s[1]), o.push_back(s[2]); });
    }
  }
  std::vector<PetscMPIInt> sc(size_), rc(size_), sd(size_ + 1, 0), rd(size_ + 1, 0);
  for (int r = 0; r < size_; ++r) sc[r] = (PetscMPIInt)out[r].size();
  PetscCallMPI(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm_));
  for (int r = 0; r < size_; ++r) sd[r + 1] = sd[r] + sc[r], rd[r + 1] = rd[r] + rc[r];
  std::vector<double> sbuf(sd[size_]), rbuf(rd[size_]);
  for (int r = 0; r < size_; ++r) std::copy(out[r].begin(), out[r].end(), sbuf.begin() + sd[r]);
  PetscCallMPI(MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_DOUBLE, rbuf.data(), rc.data(), rd.data(), MPI_DOUBLE, comm_));
  for (size_t k = 0; k < rbuf.size();) {
    const int64_t ga = (int64_t)rbuf[k], gb = (int64_t)rbuf[k + 1];
    auto         &e  = history_.Map()[ContactHistory::Key(ga, gb)];
    e.stamp          = (PetscInt)rbuf[k + 2];
    const size_t ns  = (size_t)rbuf[k + 3];
    k += 4;
    e.Reset();
    for (size_t s = 0; s < ns; ++s, k += 4) e.SetRow((PetscInt)rbuf[k], &rbuf[k + 1]);
  }
  PetscFunctionReturn(0);
}

} // namespace reef
