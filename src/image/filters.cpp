// Grey-level filters of the CT pipeline, written slab by slab so that a
// 1250^3 volume is filtered in place with a few slices of extra memory.
#include <reef/image.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

namespace {

// 2-D box sums of x and x^2 over (2r+1)^2 in plane k, truncated at the borders.
void PlaneBoxSums(const Volume &vol, std::int64_t k, int r, std::vector<double> &s1, std::vector<double> &s2, std::vector<double> &t1,
                  std::vector<double> &t2)
{
  const std::int64_t nx = vol.n[0], ny = vol.n[1];
  const std::uint16_t *p = vol.v.data() + vol.idx(0, 0, k);
  // along x: running sums per row into t1/t2
  for (std::int64_t j = 0; j < ny; ++j) {
    const std::uint16_t *row = p + j * nx;
    double               a = 0, b = 0;
    for (std::int64_t i = 0; i < std::min<std::int64_t>(r, nx); ++i) {
      a += row[i];
      b += (double)row[i] * row[i];
    }
    for (std::int64_t i = 0; i < nx; ++i) {
      if (i + r < nx) {
        a += row[i + r];
        b += (double)row[i + r] * row[i + r];
      }
      if (i - r - 1 >= 0) {
        a -= row[i - r - 1];
        b -= (double)row[i - r - 1] * row[i - r - 1];
      }
      t1[j * nx + i] = a;
      t2[j * nx + i] = b;
    }
  }
  // along y
  std::fill(s1.begin(), s1.end(), 0.0);
  std::fill(s2.begin(), s2.end(), 0.0);
  for (std::int64_t j = 0; j < ny; ++j)
    for (std::int64_t jj = std::max<std::int64_t>(0, j - r); jj <= std::min<std::int64_t>(ny - 1, j + r); ++jj) {
      const double *a = &t1[jj * nx], *b = &t2[jj * nx];
      double       *c = &s1[j * nx], *d = &s2[j * nx];
      for (std::int64_t i = 0; i < nx; ++i) {
        c[i] += a[i];
        d[i] += b[i];
      }
    }
}

inline std::int64_t Cnt(std::int64_t i, std::int64_t n, int r) { return std::min(n - 1, i + r) - std::max<std::int64_t>(0, i - r) + 1; }

#define SORT2(a, b) \
  { \
    std::uint16_t lo_ = std::min(a, b), hi_ = std::max(a, b); \
    a = lo_; \
    b = hi_; \
  }
// Median of 9 with 19 compare-exchanges (Paeth's network).
inline std::uint16_t Med9(std::uint16_t *p)
{
  SORT2(p[1], p[2]);
  SORT2(p[4], p[5]);
  SORT2(p[7], p[8]);
  SORT2(p[0], p[1]);
  SORT2(p[3], p[4]);
  SORT2(p[6], p[7]);
  SORT2(p[1], p[2]);
  SORT2(p[4], p[5]);
  SORT2(p[7], p[8]);
  SORT2(p[0], p[3]);
  SORT2(p[5], p[8]);
  SORT2(p[4], p[7]);
  SORT2(p[3], p[6]);
  SORT2(p[1], p[4]);
  SORT2(p[2], p[5]);
  SORT2(p[4], p[7]);
  SORT2(p[4], p[2]);
  SORT2(p[6], p[4]);
  SORT2(p[4], p[2]);
  return p[4];
}
#undef SORT2

} // namespace

PetscErrorCode VolumeWiener(Volume *vol, int r, double noise_var, double *nu_used)
{
  PetscFunctionBegin;
  PetscCheck(r >= 1 && r <= 8, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Wiener radius %d; valid radii are 1 .. 8 voxels", r);
  PetscCheck(vol->size() > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Wiener filter of an empty volume");
  const std::int64_t nx = vol->n[0], ny = vol->n[1], nz = vol->n[2], np = nx * ny;
  const int          w = 2 * r + 1;
  std::vector<double> t1(np), t2(np);
  // Ring of per-plane box sums, indexed by plane % w.
  std::vector<std::vector<double>> R1(w, std::vector<double>(np)), R2(w, std::vector<double>(np));
  std::vector<double>              S1(np), S2(np);
  std::vector<std::int64_t>        have(w, -1);
  auto                             ensure = [&](std::int64_t k) {
    int s = (int)(k % w);
    if (have[s] != k) {
      PlaneBoxSums(*vol, k, r, R1[s], R2[s], t1, t2);
      have[s] = k;
    }
  };
  auto window = [&](std::int64_t k) {
    std::fill(S1.begin(), S1.end(), 0.0);
    std::fill(S2.begin(), S2.end(), 0.0);
    for (std::int64_t kk = std::max<std::int64_t>(0, k - r); kk <= std::min(nz - 1, k + r); ++kk) {
      ensure(kk);
      const double *a = R1[kk % w].data(), *b = R2[kk % w].data();
      for (std::int64_t i = 0; i < np; ++i) {
        S1[i] += a[i];
        S2[i] += b[i];
      }
    }
  };
  double nu = noise_var;
  if (nu < 0) {
    // Mean local variance (MATLAB wiener2's noise estimate) over up to 64 evenly spaced slices.
    const std::int64_t step = std::max<std::int64_t>(1, nz / 64);
    double             sum  = 0;
    std::int64_t       cnt  = 0;
    for (std::int64_t k = step / 2; k < nz; k += step) {
      window(k);
      const double cz = (double)Cnt(k, nz, r);
      for (std::int64_t j = 0; j < ny; ++j)
        for (std::int64_t i = 0; i < nx; ++i) {
          const double c = cz * Cnt(i, nx, r) * Cnt(j, ny, r), m = S1[j * nx + i] / c;
          sum += std::max(0.0, S2[j * nx + i] / c - m * m);
          ++cnt;
        }
    }
    nu = sum / (double)std::max<std::int64_t>(cnt, 1);
    std::fill(have.begin(), have.end(), -1);
  }
  for (std::int64_t k = 0; k < nz; ++k) {
    window(k); // box sums of original data: planes > k are untouched, planes <= k come from the ring
    const double   cz = (double)Cnt(k, nz, r);
    std::uint16_t *p  = vol->v.data() + vol->idx(0, 0, k);
    for (std::int64_t j = 0; j < ny; ++j) {
      const double cy = cz * Cnt(j, ny, r);
      for (std::int64_t i = 0; i < nx; ++i) {
        const double c = cy * Cnt(i, nx, r), m = S1[j * nx + i] / c, s2 = std::max(0.0, S2[j * nx + i] / c - m * m);
        const double g   = std::max(s2 - nu, 0.0) / std::max(std::max(s2, nu), 1e-300);
        double       out = m + g * (p[j * nx + i] - m);
        p[j * nx + i]    = (std::uint16_t)(out < 0 ? 0 : out > 65535 ? 65535 : out + 0.5);
      }
    }
    // plane k's box sums in the ring still describe the original data, which later planes need
  }
  if (nu_used) *nu_used = nu;
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeMedian(Volume *vol, int r, bool three_d)
{
  PetscFunctionBegin;
  PetscCheck(r >= 1 && r <= 4, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Median radius %d; valid radii are 1 .. 4 voxels", r);
  const std::int64_t nx = vol->n[0], ny = vol->n[1], nz = vol->n[2], np = nx * ny;
  const int          w = 2 * r + 1;
  // Original planes k-r .. k+r (clamped), ring indexed by plane % w.
  const int                               rz = three_d ? r : 0, wz = 2 * rz + 1;
  std::vector<std::vector<std::uint16_t>> ring(wz, std::vector<std::uint16_t>(np));
  std::vector<std::int64_t>               have(wz, -1);
  std::vector<std::uint16_t>              buf((size_t)w * w * w);
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t kk = std::max<std::int64_t>(0, k - rz); kk <= std::min(nz - 1, k + rz); ++kk) {
      int s = (int)(kk % wz);
      if (have[s] != kk) {
        std::copy(vol->v.begin() + vol->idx(0, 0, kk), vol->v.begin() + vol->idx(0, 0, kk) + np, ring[s].begin());
        have[s] = kk;
      }
    }
    std::uint16_t *out = vol->v.data() + vol->idx(0, 0, k);
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        int m = 0;
        for (int c = -rz; c <= rz; ++c) {
          const std::uint16_t *pl = ring[std::clamp<std::int64_t>(k + c, 0, nz - 1) % wz].data();
          for (int b = -r; b <= r; ++b) {
            const std::uint16_t *row = pl + std::clamp<std::int64_t>(j + b, 0, ny - 1) * nx;
            for (int a = -r; a <= r; ++a) buf[m++] = row[std::clamp<std::int64_t>(i + a, 0, nx - 1)];
          }
        }
        if (m == 9) out[j * nx + i] = Med9(buf.data());
        else {
          std::nth_element(buf.begin(), buf.begin() + m / 2, buf.begin() + m);
          out[j * nx + i] = buf[m / 2];
        }
      }
  }
  PetscFunctionReturn(0);
}

namespace {

// Otsu's split of a 65536-bin histogram (ties: the middle of a plateau of equal maxima).
PetscErrorCode HistOtsu(const std::vector<std::int64_t> &hist, const Volume &vol, double *t)
{
  PetscFunctionBegin;
  double sum = 0, n = 0;
  for (int i = 0; i < 65536; ++i) {
    sum += (double)i * hist[i];
    n += (double)hist[i];
  }
  double w0 = 0, s0 = 0, best = -1;
  int    bi = 0, lo = 0, hi = 65535;
  while (lo < 65535 && !hist[lo]) ++lo;
  while (hi > 0 && !hist[hi]) --hi;
  PetscCheck(hi > lo, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Volume %s is constant (every voxel = %g): nothing to binarise", vol.source.c_str(),
             vol.offset + vol.scale * lo);
  int run = 0;
  for (int i = lo; i < hi; ++i) {
    w0 += (double)hist[i];
    s0 += (double)i * hist[i];
    const double w1 = n - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / w1, sb = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (sb > best * (1 + 1e-12)) {
      best = sb;
      bi   = i;
      run  = 0;
    } else if (sb >= best * (1 - 1e-12) && i == bi + run + 1) ++run;
  }
  *t = bi + 0.5 * run;
  PetscFunctionReturn(0);
}

// Box filter of width 2w+1 over the histogram.
std::vector<double> HistSmooth(const std::vector<std::int64_t> &h, int w)
{
  std::vector<double> sm(65536, 0.0);
  double              run = 0;
  for (int i = 0; i < 65536 + w; ++i) {
    if (i < 65536) run += (double)h[i];
    if (i - 2 * w - 1 >= 0) run -= (double)h[i - 2 * w - 1];
    if (i - w >= 0 && i - w < 65536) sm[i - w] = run;
  }
  return sm;
}

// Half-way between the largest modes of the smoothed histogram either side of t.
PetscErrorCode HistMidpoint(const std::vector<std::int64_t> &h, const Volume &vol, double t, double *tmid)
{
  PetscFunctionBegin;
  int lo = 0, hi = 65535;
  while (lo < 65535 && !h[lo]) ++lo;
  while (hi > 0 && !h[hi]) --hi;
  const std::vector<double> sm = HistSmooth(h, std::max(1, (hi - lo) / 512));
  const int ti = (int)std::floor(t);
  int       m0 = lo, m1 = hi;
  for (int i = lo; i <= ti && i <= 65535; ++i)
    if (sm[i] > sm[m0]) m0 = i;
  for (int i = std::min(65535, ti + 1); i <= hi; ++i)
    if (sm[i] > sm[m1] || m1 <= ti) m1 = i;
  PetscCheck(m0 < m1, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: no grey mode above the threshold %g; the volume holds one phase only", vol.source.c_str(),
             vol.offset + vol.scale * t);
  *tmid = 0.5 * (m0 + m1);
  PetscFunctionReturn(0);
}

std::vector<std::int64_t> Histogram(const Volume &vol)
{
  std::vector<std::int64_t> hist(65536, 0);
  for (std::uint16_t x : vol.v) ++hist[x];
  return hist;
}

// Box (Chebyshev) dilation by s voxels, one axis at a time, in memory order: bit 0 holds the mask,
// bit 1 collects the result; `last` is the position of the nearest set voxel met so far on each line.
void DilateBox(Mask *m, int s)
{
  const std::int64_t nx = m->n[0], ny = m->n[1], nz = m->n[2];
  std::uint8_t      *v = m->v.data();
  for (int a = 0; a < 3; ++a) {
    std::vector<std::int64_t> last((size_t)(a == 0 ? ny * nz : a == 1 ? nx * nz : nx * ny));
    for (int fwd = 1; fwd >= 0; --fwd) {
      std::fill(last.begin(), last.end(), fwd ? -((std::int64_t)1 << 40) : ((std::int64_t)1 << 40));
      for (std::int64_t kk = 0; kk < nz; ++kk)
        for (std::int64_t jj = 0; jj < ny; ++jj)
          for (std::int64_t ii = 0; ii < nx; ++ii) {
            const std::int64_t i = fwd ? ii : nx - 1 - ii, j = fwd ? jj : ny - 1 - jj, k = fwd ? kk : nz - 1 - kk;
            const std::int64_t pos = a == 0 ? i : a == 1 ? j : k, line = a == 0 ? j + ny * k : a == 1 ? i + nx * k : i + nx * j;
            std::uint8_t      &e = v[i + nx * (j + ny * k)];
            std::int64_t      &l = last[(size_t)line];
            if (e & 1) l = pos;
            if (std::llabs(pos - l) <= s) e |= 2;
          }
    }
    for (auto &e : m->v) e = (std::uint8_t)(e >> 1);
  }
}

} // namespace

PetscErrorCode VolumeOtsu(const Volume &vol, double *t)
{
  PetscFunctionBegin;
  PetscCheck(vol.size() > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Otsu threshold of an empty volume");
  PetscCall(HistOtsu(Histogram(vol), vol, t));
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeMidpointThreshold(const Volume &vol, double t, double *tmid)
{
  PetscFunctionBegin;
  PetscCall(HistMidpoint(Histogram(vol), vol, t, tmid));
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeSampleThreshold(const Volume &vol, int shell, double *t, double *tcoarse)
{
  PetscFunctionBegin;
  PetscCheck(vol.size() > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Threshold of an empty volume");
  PetscCheck(shell >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_threshold_shell %d; valid widths are >= 1 voxel", shell);
  const std::vector<std::int64_t> all = Histogram(vol);
  double                          tr;
  PetscCall(HistOtsu(all, vol, &tr));
  int lo = 0, hi = 65535;
  while (lo < 65535 && !all[lo]) ++lo;
  while (hi > 0 && !all[hi]) --hi;
  const int w = std::max(1, (hi - lo) / 512);
  // The solid is the brightest phase: while the voxels above the split hold two phases themselves
  // (a valley deeper than half the lower of their two modes at their own Otsu split), the split
  // separated air (or wall) from the rest: split those voxels again.
  for (int round = 0; round < 3; ++round) {
    std::vector<std::int64_t> up(all);
    const int                 ti = (int)std::floor(tr);
    std::fill(up.begin(), up.begin() + ti + 1, 0);
    int ulo = ti + 1;
    while (ulo < 65535 && !up[ulo]) ++ulo;
    if (hi - ulo < 2 * w + 2) break;
    double tu;
    PetscCall(HistOtsu(up, vol, &tu));
    const std::vector<double> sm = HistSmooth(up, w);
    const int                 tui = (int)std::floor(tu);
    double                    pl = 0, ph = 0;
    for (int i = ulo; i <= tui; ++i) pl = std::max(pl, sm[i]);
    for (int i = tui + 1; i <= hi; ++i) ph = std::max(ph, sm[i]);
    if (!(sm[tui] < 0.5 * std::min(pl, ph))) break;
    tr = tu;
  }
  if (tcoarse) *tcoarse = tr;
  Mask m;
  m.n = vol.n;
  PetscCallCXX(m.v.resize((size_t)vol.size()));
  for (std::int64_t i = 0; i < vol.size(); ++i) m.v[(size_t)i] = vol.v[(size_t)i] > tr;
  DilateBox(&m, shell);
  std::vector<std::int64_t> hist(65536, 0);
  for (std::int64_t i = 0; i < vol.size(); ++i)
    if (m.v[(size_t)i]) ++hist[vol.v[(size_t)i]];
  double to;
  PetscCall(HistOtsu(hist, vol, &to));
  PetscCall(HistMidpoint(hist, vol, to, t));
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeBinarize(const Volume &vol, double t, Mask *mask, std::int64_t *nsolid)
{
  PetscFunctionBegin;
  mask->n      = vol.n;
  mask->origin = vol.origin;
  mask->h      = vol.h;
  PetscCallCXX(mask->v.resize((size_t)vol.size()));
  std::int64_t c = 0;
  for (std::int64_t i = 0; i < vol.size(); ++i) {
    const std::uint8_t b = vol.v[(size_t)i] > t;
    mask->v[(size_t)i]   = b;
    c += b;
  }
  if (nsolid) *nsolid = c;
  PetscFunctionReturn(0);
}

PetscErrorCode FieldGaussian(Field *f, double sigma)
{
  PetscFunctionBegin;
  if (sigma <= 0) PetscFunctionReturn(0);
  const int           R = std::max(1, (int)std::ceil(3 * sigma));
  std::vector<double> k(2 * R + 1);
  double              s = 0;
  for (int i = -R; i <= R; ++i) s += k[i + R] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (auto &x : k) x /= s;
  const std::int64_t n[3] = {f->n[0], f->n[1], f->n[2]};
  const std::int64_t str[3] = {1, n[0], n[0] * n[1]};
  std::vector<float> line, out;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    line.resize((size_t)n[a]);
    out.resize((size_t)n[a]);
    for (std::int64_t q = 0; q < n[c]; ++q)
      for (std::int64_t p = 0; p < n[b]; ++p) {
        float *base = f->v.data() + p * str[b] + q * str[c];
        for (std::int64_t i = 0; i < n[a]; ++i) line[(size_t)i] = base[i * str[a]];
        for (std::int64_t i = 0; i < n[a]; ++i) {
          double acc = 0;
          for (int d = -R; d <= R; ++d) acc += k[d + R] * line[(size_t)std::clamp<std::int64_t>(i + d, 0, n[a] - 1)];
          out[(size_t)i] = (float)acc;
        }
        for (std::int64_t i = 0; i < n[a]; ++i) base[i * str[a]] = out[(size_t)i];
      }
  }
  PetscFunctionReturn(0);
}

} // namespace reef
