// SimDecomposition: the ranks' subdomain boxes. The DMDA's ownership ranges give the
// first cuts; -domain_balance moves them to the quantiles of the grains' estimated cost.
#include <reef/private/simparts.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

SimDecomposition::~SimDecomposition()
{
  if (da_) (void)DMDestroy(&da_);
}

PetscErrorCode SimDecomposition::SetFromOptions(MPI_Comm comm)
{
  PetscInt  n = 3;
  PetscBool set;
  PetscFunctionBegin;
  PetscOptionsBegin(comm, NULL, "Domain decomposition", "Sim");
  PetscCall(PetscOptionsIntArray("-domain_procs", "Ranks along x,y,z (default: all along x)", "Sim", procs_, &n, &set));
  for (PetscInt k = 0; set && k < n; ++k) PetscCheck(procs_[k] > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-domain_procs needs positive rank counts, got %" PetscInt_FMT " along axis %" PetscInt_FMT, procs_[k], k);
  PetscCall(PetscOptionsBool("-domain_balance", "Move the subdomain cuts, at each neighbour-list rebuild, to the quantiles of the particles' estimated cost (1 a sphere, 1 + nodes/60 a node-path grain)", "Sim", balance_, &balance_, NULL));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

PetscErrorCode SimDecomposition::Create(MPI_Comm comm, PetscMPIInt size, const double lo[3], const double hi[3])
{
  PetscFunctionBegin;
  PetscInt m = procs_[0] > 0 ? procs_[0] : size, n = procs_[1] > 0 ? procs_[1] : 1, p = procs_[2] > 0 ? procs_[2] : 1;
  PetscCheck(m * n * p == size, comm, PETSC_ERR_ARG_WRONG, "-domain_procs %" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT " does not multiply to the %d ranks", m, n, p, size);
  const PetscInt cells = 4 * std::max(m, std::max(n, p));
  if (da_) PetscCall(DMDestroy(&da_));
  PetscCall(DMDACreate3d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, std::max<PetscInt>(cells, m), std::max<PetscInt>(cells, n),
                         std::max<PetscInt>(cells, p), m, n, p, 1, 1, NULL, NULL, NULL, &da_));
  PetscCall(DMSetUp(da_));
  PetscCall(DMDASetUniformCoordinates(da_, lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]));
  const PetscInt *l[3];
  PetscInt        M[3], P[3];
  PetscCall(DMDAGetInfo(da_, NULL, &M[0], &M[1], &M[2], &P[0], &P[1], &P[2], NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(da_, &l[0], &l[1], &l[2]));
  for (int a = 0; a < 3; ++a) {
    cuts_[a].assign(P[a] + 1, lo[a]);
    PetscInt c = 0;
    for (PetscInt q = 0; q < P[a]; ++q) {
      c += l[a][q];
      cuts_[a][q + 1] = lo[a] + (hi[a] - lo[a]) * (double)c / (double)M[a];
    }
    nproc_[a] = P[a];
  }
  PetscFunctionReturn(0);
}

PetscInt SimDecomposition::Owner(const double x[3]) const
{
  PetscInt c[3];
  for (int a = 0; a < 3; ++a) {
    const auto &cu = cuts_[a];
    c[a]           = (PetscInt)(std::upper_bound(cu.begin() + 1, cu.end() - 1, x[a]) - (cu.begin() + 1));
  }
  return c[0] + nproc_[0] * (c[1] + nproc_[1] * c[2]);
}

double SimDecomposition::Distance2(PetscMPIInt r, const double x[3]) const
{
  const PetscInt c[3] = {r % nproc_[0], (r / nproc_[0]) % nproc_[1], r / (nproc_[0] * nproc_[1])};
  double         d2   = 0;
  for (int a = 0; a < 3; ++a) {
    const double blo = cuts_[a][c[a]], bhi = cuts_[a][c[a] + 1];
    const double e   = x[a] < blo ? blo - x[a] : (x[a] > bhi ? x[a] - bhi : 0);
    d2 += e * e;
  }
  return d2;
}

// A uniform split of the domain box leaves ranks idle where the grains are not (a column
// before it collapses fills a sixth of its domain). Along each split axis the cuts go to the
// quantiles of a cost histogram (4,096 bins over the domain, summed over the ranks, so every
// rank computes the same cuts). Results do not depend on the cuts (pairs are summed in gid order).
PetscErrorCode SimDecomposition::Balance(MPI_Comm comm, const double lo[3], const double hi[3], PetscInt n, const double *x, const double *wt)
{
  const int nb = 4096;
  PetscFunctionBegin;
  for (int a = 0; a < 3; ++a) {
    if (nproc_[a] < 2) continue;
    std::vector<double> h(nb, 0.0), g(nb);
    const double        w = (hi[a] - lo[a]) / nb;
    for (PetscInt i = 0; i < n; ++i) {
      const int b = std::min(nb - 1, std::max(0, (int)((x[3 * i + a] - lo[a]) / w)));
      h[b] += wt[i];
    }
    PetscCallMPI(MPI_Allreduce(h.data(), g.data(), nb, MPI_DOUBLE, MPI_SUM, comm));
    double total = 0;
    for (double v : g) total += v;
    if (!(total > 0)) continue;
    // Cut q at the first bin edge where the cumulative cost reaches q/P of the total.
    double   c = 0;
    PetscInt q = 1;
    for (int b = 0; b < nb && q < nproc_[a]; ++b) {
      c += g[b];
      while (q < nproc_[a] && c >= total * (double)q / (double)nproc_[a]) cuts_[a][q++] = lo[a] + (b + 1) * w;
    }
    for (; q < nproc_[a]; ++q) cuts_[a][q] = hi[a];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimDecomposition::View(PetscViewer v) const
{
  PetscFunctionBegin;
  if (nproc_[0] * nproc_[1] * nproc_[2] == 1) PetscFunctionReturn(0);
  PetscCall(PetscViewerASCIIPrintf(v, "decomposition: %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " ranks, cuts %s\n", nproc_[0], nproc_[1], nproc_[2],
                                   balance_ ? "at the quantiles of the estimated cost (-domain_balance)" : "uniform"));
  PetscFunctionReturn(0);
}

} // namespace reef
