// 3-D connected-component labelling: one raster pass with union-find over
// provisional labels, one pass resolving them to 1..N.
#include <reef/image.hpp>

#include <algorithm>

namespace reef {

namespace {

inline std::uint32_t Find(std::vector<std::uint32_t> &p, std::uint32_t x)
{
  std::uint32_t r = x;
  while (p[r] != r) r = p[r];
  while (p[x] != r) {
    std::uint32_t n = p[x];
    p[x]            = r;
    x               = n;
  }
  return r;
}

inline std::uint32_t Unite(std::vector<std::uint32_t> &p, std::uint32_t a, std::uint32_t b)
{
  a = Find(p, a);
  b = Find(p, b);
  if (a < b) std::swap(a, b);
  p[a] = b; // the root is the smallest, i.e. the first in raster order
  return b;
}

} // namespace

PetscErrorCode LabelComponents(const Mask &mask, int conn, Labels *labels, std::vector<Component> *comps)
{
  PetscFunctionBegin;
  PetscCheck(conn == 6 || conn == 18 || conn == 26, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Connectivity %d; valid values are 6, 18, 26", conn);
  const std::int64_t nx = mask.n[0], ny = mask.n[1], nz = mask.n[2], np = nx * ny;
  labels->n      = mask.n;
  labels->origin = mask.origin;
  labels->h      = mask.h;
  PetscCallCXX(labels->v.assign((size_t)mask.size(), 0));
  // Already-visited neighbours as (di, dj, dk).
  std::vector<std::array<int, 3>> nb;
  for (int dk = -1; dk <= 0; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (dk == 0 && (dj > 0 || (dj == 0 && di >= 0))) continue;
        int l1 = std::abs(di) + std::abs(dj) + std::abs(dk);
        if ((conn == 6 && l1 > 1) || (conn == 18 && l1 > 2)) continue;
        nb.push_back({di, dj, dk});
      }
  std::vector<std::uint32_t> parent;
  PetscCallCXX(parent.reserve(1 << 16));
  parent.push_back(0);
  std::uint32_t *L = labels->v.data();
  const std::uint8_t *M = mask.v.data();
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::int64_t c = i + nx * j + np * k;
        if (!M[c]) continue;
        std::uint32_t lab = 0;
        for (const auto &d : nb) {
          const std::int64_t ii = i + d[0], jj = j + d[1], kk = k + d[2];
          if (ii < 0 || ii >= nx || jj < 0 || kk < 0) continue;
          const std::uint32_t q = L[c + d[0] + nx * d[1] + np * d[2]];
          if (!q) continue;
          lab = lab ? (lab == q ? lab : Unite(parent, lab, q)) : q;
        }
        if (!lab) {
          PetscCheck(parent.size() < 0xFFFFFFF0u, PETSC_COMM_SELF, PETSC_ERR_SUP, "More than 4e9 provisional labels: the volume is mostly noise");
          lab = (std::uint32_t)parent.size();
          parent.push_back(lab);
        }
        L[c] = lab;
      }
  // Compact: roots in increasing order get 1..N.
  std::vector<std::uint32_t> final(parent.size(), 0);
  std::uint32_t              N = 0;
  for (std::uint32_t x = 1; x < parent.size(); ++x) {
    const std::uint32_t r = Find(parent, x);
    final[x]              = r == x ? ++N : final[r];
  }
  std::vector<std::uint32_t>().swap(parent);
  comps->assign(N, Component());
  for (std::uint32_t l = 0; l < N; ++l) {
    (*comps)[l].label = l + 1;
    (*comps)[l].lo    = {nx, ny, nz};
    (*comps)[l].hi    = {-1, -1, -1};
  }
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::int64_t c = i + nx * j + np * k;
        if (!L[c]) continue;
        const std::uint32_t l = final[L[c]];
        L[c]                  = l;
        Component &q          = (*comps)[l - 1];
        ++q.voxels;
        q.sum[0] += (double)i;
        q.sum[1] += (double)j;
        q.sum[2] += (double)k;
        const std::int64_t ix[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          q.lo[a] = std::min(q.lo[a], ix[a]);
          q.hi[a] = std::max(q.hi[a], ix[a]);
        }
      }
  PetscFunctionReturn(0);
}

PetscErrorCode LabelsExtract(const Labels &labels, const Component &comp, std::int64_t pad, Mask *crop)
{
  PetscFunctionBegin;
  Index3 m;
  for (int a = 0; a < 3; ++a) m[a] = comp.hi[a] - comp.lo[a] + 1 + 2 * pad;
  PetscCallCXX(crop->resize(m, 0));
  crop->h = labels.h;
  for (int a = 0; a < 3; ++a) crop->origin[a] = labels.origin[a] + comp.lo[a] - pad;
  for (std::int64_t k = comp.lo[2]; k <= comp.hi[2]; ++k)
    for (std::int64_t j = comp.lo[1]; j <= comp.hi[1]; ++j) {
      const std::uint32_t *src = labels.v.data() + labels.idx(0, j, k);
      std::uint8_t        *dst = crop->v.data() + crop->idx(pad, j - comp.lo[1] + pad, k - comp.lo[2] + pad);
      for (std::int64_t i = comp.lo[0]; i <= comp.hi[0]; ++i) dst[i - comp.lo[0]] = src[i] == comp.label;
    }
  PetscFunctionReturn(0);
}

} // namespace reef
