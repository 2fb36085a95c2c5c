// Detector "cells": linked cells of edge 2 r_max + skin over the particles'
// bounding box, filled by a counting sort; O(N) for bounded size ratios.
#include <reef/detector.hpp>

#include <algorithm>
#include <cmath>

namespace reef {
namespace {

class DetectorCells : public Detector {
public:
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(PetscViewerASCIIPrintf(v, "Detector cells: %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " cells at the last search\n", dims_[0], dims_[1], dims_[2]));
    PetscFunctionReturn(0);
  }
  PetscErrorCode FindPairs(PetscInt n, const PetscReal *x, const double *r, double skin, std::vector<std::pair<PetscInt, PetscInt>> &pairs) override
  {
    PetscFunctionBegin;
    pairs.clear();
    if (n < 2) PetscFunctionReturn(0);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0;
    for (PetscInt i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[3 * i + a]), hi[a] = std::max(hi[a], x[3 * i + a]);
      rmax = std::max(rmax, r[i]);
    }
    double h = 2 * rmax + skin;
    // Keep the cell count near the particle count so memory follows N.
    for (;;) {
      double cells = 1;
      for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / h) + 1;
      if (cells <= 2.0 * n + 64) break;
      h *= 1.25;
    }
    for (int a = 0; a < 3; ++a) dims_[a] = (PetscInt)std::floor((hi[a] - lo[a]) / h) + 1;
    const PetscInt nc = dims_[0] * dims_[1] * dims_[2];
    cell_.resize(n);
    start_.assign(nc + 1, 0);
    for (PetscInt i = 0; i < n; ++i) {
      PetscInt c[3];
      for (int a = 0; a < 3; ++a) c[a] = std::min(dims_[a] - 1, (PetscInt)((x[3 * i + a] - lo[a]) / h));
      cell_[i] = (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
      start_[cell_[i] + 1]++;
    }
    for (PetscInt c = 0; c < nc; ++c) start_[c + 1] += start_[c];
    order_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (PetscInt i = 0; i < n; ++i) order_[fill_[cell_[i]]++] = i;
    for (PetscInt i = 0; i < n; ++i) {
      const PetscInt c  = cell_[i];
      const PetscInt cx = c % dims_[0], cy = (c / dims_[0]) % dims_[1], cz = c / (dims_[0] * dims_[1]);
      for (PetscInt dz = -1; dz <= 1; ++dz)
        for (PetscInt dy = -1; dy <= 1; ++dy)
          for (PetscInt dx = -1; dx <= 1; ++dx) {
            const PetscInt ex = cx + dx, ey = cy + dy, ez = cz + dz;
            if (ex < 0 || ey < 0 || ez < 0 || ex >= dims_[0] || ey >= dims_[1] || ez >= dims_[2]) continue;
            const PetscInt e = (ez * dims_[1] + ey) * dims_[0] + ex;
            for (PetscInt s = start_[e]; s < start_[e + 1]; ++s) {
              const PetscInt j = order_[s];
              if (j <= i) continue;
              const double d0 = x[3 * j] - x[3 * i], d1 = x[3 * j + 1] - x[3 * i + 1], d2 = x[3 * j + 2] - x[3 * i + 2], cut = r[i] + r[j] + skin;
              if (d0 * d0 + d1 * d1 + d2 * d2 < cut * cut) pairs.emplace_back(i, j);
            }
          }
    }
    PetscFunctionReturn(0);
  }

private:
  PetscInt              dims_[3] = {0, 0, 0};
  std::vector<PetscInt> cell_, start_, order_, fill_;
};

} // namespace

PetscErrorCode DetectorCreate_Cells(std::unique_ptr<Detector> *det)
{
  PetscFunctionBegin;
  PetscCallCXX(*det = std::make_unique<DetectorCells>());
  PetscFunctionReturn(0);
}

} // namespace reef
