// Morphology built on the exact Euclidean distance transform (SquaredEDT, src/geom): ball dilation/erosion by thresholding squared
// distances, hole filling, padding, box downsampling, signed distance.
#include <reef/image.hpp>

#include <algorithm>
#include <cmath>
#include <deque>

namespace reef {

namespace {

const float INF = 1e30f; // SquaredEDT's value where no target voxel exists

} // namespace

PetscErrorCode MaskDilate(Mask *m, double r)
{
  std::vector<float> d2;
  PetscFunctionBegin;
  PetscCall(SquaredEDT(*m, 1, &d2));
  const float r2 = (float)(r * r);
  for (std::int64_t i = 0; i < m->size(); ++i) m->v[(size_t)i] = d2[(size_t)i] <= r2;
  PetscFunctionReturn(0);
}

PetscErrorCode MaskErode(Mask *m, double r)
{
  std::vector<float> d2;
  PetscFunctionBegin;
  PetscCall(SquaredEDT(*m, 0, &d2));
  const float r2 = (float)(r * r);
  // Voxels beyond the crop count as background only if the crop has some; a crop wholly solid stays.
  for (std::int64_t i = 0; i < m->size(); ++i) m->v[(size_t)i] = d2[(size_t)i] > r2;
  PetscFunctionReturn(0);
}

PetscErrorCode MaskClose(Mask *m, double r)
{
  PetscFunctionBegin;
  if (r <= 0) PetscFunctionReturn(0);
  PetscCall(MaskDilate(m, r));
  PetscCall(MaskErode(m, r));
  PetscFunctionReturn(0);
}

PetscErrorCode MaskFillHoles(Mask *m)
{
  PetscFunctionBegin;
  const std::int64_t nx = m->n[0], ny = m->n[1], nz = m->n[2], np = nx * ny;
  // 2 = background reached from the border.
  std::vector<std::int64_t> stack;
  PetscCallCXX(stack.reserve(1 << 16));
  auto push = [&](std::int64_t c) {
    if (m->v[(size_t)c] == 0) {
      m->v[(size_t)c] = 2;
      stack.push_back(c);
    }
  };
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
        if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) push(i + nx * j + np * k);
  while (!stack.empty()) {
    const std::int64_t c = stack.back();
    stack.pop_back();
    const std::int64_t i = c % nx, j = (c / nx) % ny, k = c / np;
    if (i > 0) push(c - 1);
    if (i < nx - 1) push(c + 1);
    if (j > 0) push(c - nx);
    if (j < ny - 1) push(c + nx);
    if (k > 0) push(c - np);
    if (k < nz - 1) push(c + np);
  }
  for (auto &x : m->v) x = x == 2 ? 0 : 1;
  PetscFunctionReturn(0);
}

PetscErrorCode MaskPad(Mask *m, std::int64_t pad)
{
  PetscFunctionBegin;
  Mask out;
  out.h = m->h;
  PetscCallCXX(out.resize({m->n[0] + 2 * pad, m->n[1] + 2 * pad, m->n[2] + 2 * pad}, 0));
  for (int a = 0; a < 3; ++a) out.origin[a] = m->origin[a] - pad;
  for (std::int64_t k = 0; k < m->n[2]; ++k)
    for (std::int64_t j = 0; j < m->n[1]; ++j)
      std::copy(m->v.begin() + m->idx(0, j, k), m->v.begin() + m->idx(0, j, k) + m->n[0], out.v.begin() + out.idx(pad, j + pad, k + pad));
  *m = std::move(out);
  PetscFunctionReturn(0);
}

PetscErrorCode MaskDownsample(const Mask &m, int k, Field *frac)
{
  PetscFunctionBegin;
  PetscCheck(k >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Downsampling factor %d; valid factors are integers >= 1", k);
  Index3 c;
  for (int a = 0; a < 3; ++a) c[a] = (m.n[a] + k - 1) / k;
  PetscCallCXX(frac->resize(c, 0.0f));
  frac->h = m.h * k;
  // The coarse grid's voxel (0,0,0) starts at the fine crop's corner; origin is kept in fine
  // voxels / k only when divisible, so meshes place coarse data with an explicit offset.
  for (int a = 0; a < 3; ++a) frac->origin[a] = 0;
  std::vector<float> cnt((size_t)frac->size(), 0.0f);
  for (std::int64_t z = 0; z < m.n[2]; ++z)
    for (std::int64_t y = 0; y < m.n[1]; ++y)
      for (std::int64_t x = 0; x < m.n[0]; ++x) {
        const std::int64_t q = frac->idx(x / k, y / k, z / k);
        frac->v[(size_t)q] += m.v[(size_t)m.idx(x, y, z)];
        cnt[(size_t)q] += 1;
      }
  for (std::int64_t i = 0; i < frac->size(); ++i) frac->v[(size_t)i] /= cnt[(size_t)i];
  PetscFunctionReturn(0);
}

PetscErrorCode MaskSignedDistance(const Mask &m, Field *phi)
{
  std::vector<float> din, dout;
  PetscFunctionBegin;
  PetscCall(SquaredEDT(m, 0, &dout)); // inside voxels: distance to the nearest outside voxel
  PetscCall(SquaredEDT(m, 1, &din));  // outside voxels: distance to the nearest inside voxel
  phi->n      = m.n;
  phi->origin = m.origin;
  phi->h      = m.h;
  PetscCallCXX(phi->v.resize((size_t)m.size()));
  for (std::int64_t i = 0; i < m.size(); ++i) {
    const bool in = m.v[(size_t)i] != 0;
    float      d  = in ? dout[(size_t)i] : din[(size_t)i];
    d             = d >= INF ? 1e9f : std::sqrt(d);
    phi->v[(size_t)i] = (float)((in ? 1 : -1) * (d - 0.5) * m.h);
  }
  PetscFunctionReturn(0);
}

} // namespace reef
