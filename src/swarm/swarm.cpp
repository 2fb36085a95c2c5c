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
#include <reef/sim.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace reef {

PetscErrorCode Sim::CreateSwarm()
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
  // DMDA: its ownership ranges are the domain decomposition.
  PetscInt m = procs_[0] > 0 ? procs_[0] : size_, n = procs_[1] > 0 ? procs_[1] : 1, p = procs_[2] > 0 ? procs_[2] : 1;
  PetscCheck(m * n * p == size_, comm_, PETSC_ERR_ARG_WRONG, "-domain_procs %" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT " does not multiply to the %d ranks", m, n, p, size_);
  const PetscInt cells = 4 * std::max(m, std::max(n, p));
  PetscCall(DMDACreate3d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, std::max<PetscInt>(cells, m), std::max<PetscInt>(cells, n),
                         std::max<PetscInt>(cells, p), m, n, p, 1, 1, NULL, NULL, NULL, &da_));
  PetscCall(DMSetUp(da_));
  PetscCall(DMDASetUniformCoordinates(da_, lo_[0], hi_[0], lo_[1], hi_[1], lo_[2], hi_[2]));
  {
    const PetscInt *l[3];
    PetscInt        M[3], P[3];
    PetscCall(DMDAGetInfo(da_, NULL, &M[0], &M[1], &M[2], &P[0], &P[1], &P[2], NULL, NULL, NULL, NULL, NULL, NULL));
    PetscCall(DMDAGetOwnershipRanges(da_, &l[0], &l[1], &l[2]));
    for (int a = 0; a < 3; ++a) {
      cuts_[a].assign(P[a] + 1, lo_[a]);
      PetscInt c = 0;
      for (PetscInt q = 0; q < P[a]; ++q) {
        c += l[a][q];
        cuts_[a][q + 1] = lo_[a] + (hi_[a] - lo_[a]) * (double)c / (double)M[a];
      }
      nproc_[a] = P[a];
    }
  }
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

PetscErrorCode Sim::GetFields()
{
  PetscFunctionBegin;
  if (held_) PetscFunctionReturn(0);
  PetscCheck(sw_, comm_, PETSC_ERR_ORDER, "The particles are not set up yet: call Sim::SetUp() before stepping, writing output or asking for statistics");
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

PetscErrorCode Sim::RestoreFields()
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

PetscInt Sim::OwnerRank(const double x[3]) const
{
  PetscInt c[3];
  for (int a = 0; a < 3; ++a) {
    const auto &cu = cuts_[a];
    c[a]           = (PetscInt)(std::upper_bound(cu.begin() + 1, cu.end() - 1, x[a]) - (cu.begin() + 1));
  }
  return c[0] + nproc_[0] * (c[1] + nproc_[1] * c[2]);
}

PetscErrorCode Sim::Rebuild()
{
  PetscFunctionBegin;
  PetscCall(Migrate());
  PetscCall(BuildGhosts());
  PetscCall(BuildNeighbours());
  ++rebuilds_;
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::Migrate()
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
    if (balance_) PetscCall(BalanceCuts());
    PetscCall(GetFields());
    std::vector<PetscMPIInt> dest(n_owned_);
    for (PetscInt i = 0; i < n_owned_; ++i) dest[i] = (PetscMPIInt)OwnerRank(fl_.x + 3 * i);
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

// A uniform split of the domain box leaves ranks idle where the grains are not
// (a column before it collapses fills a sixth of its domain) and treats a
// 6,000-node grain like a sphere. Along each split axis the cuts go to the
// quantiles of a cost histogram (4,096 bins over the domain, summed over the
// ranks, so every rank computes the same cuts). The estimate: 1 for a sphere on
// the exact kernels, 1 + nodes/60 for a grain on the node path (about 100 for
// 6,000 nodes: the measured cost ratio of an LS grain to a sphere in a bed).
// Results do not depend on the cuts (pairs are summed in gid order).
PetscErrorCode Sim::BalanceCuts()
{
  const int nb = 4096;
  PetscFunctionBegin;
  PetscCall(GetFields());
  std::vector<double> wt(lib_.Size());
  for (PetscInt s = 0; s < lib_.Size(); ++s) wt[s] = inter_.Exact(s) ? 1.0 : 1.0 + lib_[s].nodes.size() / 60.0;
  for (int a = 0; a < 3; ++a) {
    if (nproc_[a] < 2) continue;
    std::vector<double> h(nb, 0.0), g(nb);
    const double        w = (hi_[a] - lo_[a]) / nb;
    for (PetscInt i = 0; i < n_owned_; ++i) {
      const int b = std::min(nb - 1, std::max(0, (int)((fl_.x[3 * i + a] - lo_[a]) / w)));
      h[b] += wt[fl_.shape[i]];
    }
    PetscCallMPI(MPI_Allreduce(h.data(), g.data(), nb, MPI_DOUBLE, MPI_SUM, comm_));
    double total = 0;
    for (double v : g) total += v;
    if (!(total > 0)) continue;
    // Cut q at the first bin edge where the cumulative cost reaches q/P of the total.
    double   c = 0;
    PetscInt q = 1;
    for (int b = 0; b < nb && q < nproc_[a]; ++b) {
      c += g[b];
      while (q < nproc_[a] && c >= total * (double)q / (double)nproc_[a]) cuts_[a][q++] = lo_[a] + (b + 1) * w;
    }
    for (; q < nproc_[a]; ++q) cuts_[a][q] = hi_[a];
  }
  PetscCall(RestoreFields());
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::BuildGhosts()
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
        const PetscInt c[3] = {r % nproc_[0], (r / nproc_[0]) % nproc_[1], r / (nproc_[0] * nproc_[1])};
        double         d2   = 0;
        for (int a = 0; a < 3; ++a) {
          const double blo = cuts_[a][c[a]], bhi = cuts_[a][c[a] + 1];
          const double e   = x[a] < blo ? blo - x[a] : (x[a] > bhi ? x[a] - bhi : 0);
          d2 += e * e;
        }
        if (d2 < gw * gw) send[r].push_back(i);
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

PetscErrorCode Sim::UpdateGhosts()
{
  PetscFunctionBegin;
  if (!ghost_sf_) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(REEF_Ghosts, 0, 0, 0, 0));
  if (!held_) PetscCall(GetFields());
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.x, fl_.x, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.v, fl_.v, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real3_, fl_.w, fl_.w, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(ghost_sf_, real4_, fl_.q, fl_.q, MPI_REPLACE));
  if (sleep_velocity_ > 0) PetscCall(PetscSFBcastBegin(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE)); // who is asleep
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.x, fl_.x, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.v, fl_.v, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real3_, fl_.w, fl_.w, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(ghost_sf_, real4_, fl_.q, fl_.q, MPI_REPLACE));
  if (sleep_velocity_ > 0) PetscCall(PetscSFBcastEnd(ghost_sf_, MPIU_INT, fl_.calm, fl_.calm, MPI_REPLACE));
  PetscCall(PetscLogEventEnd(REEF_Ghosts, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::BuildNeighbours()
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
PetscErrorCode Sim::MigrateHistory(const std::vector<PetscMPIInt> &dest)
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
