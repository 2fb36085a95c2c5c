// Exact squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012),
// the one used by the CT pipeline, the morphology and the level-set builders.
#include <reef/geom.hpp>

#include <algorithm>
#include <cmath>

namespace reef {

namespace {

const float INF = 1e30f;

// 1-D lower envelope of parabolas (p - q)^2 + f[q] over the finite samples of f.
void Edt1D(const float *f, std::int64_t n, float *d, std::int64_t *v, float *z)
{
  std::int64_t k = -1;
  for (std::int64_t q = 0; q < n; ++q) {
    if (f[q] >= INF) continue;
    if (k < 0) {
      v[0] = q;
      z[0] = -INF;
      z[1] = INF;
      k    = 0;
      continue;
    }
    float s;
    while (true) {
      const std::int64_t p = v[k];
      s = ((f[q] + (float)(q * q)) - (f[p] + (float)(p * p))) / (2.0f * (float)(q - p));
      if (s <= z[k] && k > 0) --k;
      else break;
    }
    if (s <= z[k]) { // k == 0 and the new parabola dominates the first one everywhere
      v[0] = q;
      z[0] = -INF;
      z[1] = INF;
      continue;
    }
    ++k;
    v[k]     = q;
    z[k]     = s;
    z[k + 1] = INF;
  }
  if (k < 0) {
    for (std::int64_t q = 0; q < n; ++q) d[q] = INF;
    return;
  }
  std::int64_t j = 0;
  for (std::int64_t q = 0; q < n; ++q) {
    while (z[j + 1] < (float)q) ++j;
    const float dq = (float)(q - v[j]);
    d[q]           = dq * dq + f[v[j]];
  }
}

} // namespace

PetscErrorCode SquaredEDT(const Mask &m, std::uint8_t target, std::vector<float> *d2)
{
  PetscFunctionBegin;
  const std::int64_t n[3] = {m.n[0], m.n[1], m.n[2]}, str[3] = {1, n[0], n[0] * n[1]};
  PetscCallCXX(d2->resize((size_t)m.size()));
  float *D = d2->data();
  for (std::int64_t i = 0; i < m.size(); ++i) D[i] = (m.v[(size_t)i] == target) ? 0.0f : INF;
  const std::int64_t        L = std::max({n[0], n[1], n[2]});
  std::vector<float>        f((size_t)L), d((size_t)L), z((size_t)L + 1);
  std::vector<std::int64_t> v((size_t)L);
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (std::int64_t q = 0; q < n[c]; ++q)
      for (std::int64_t p = 0; p < n[b]; ++p) {
        float *base = D + p * str[b] + q * str[c];
        for (std::int64_t i = 0; i < n[a]; ++i) f[(size_t)i] = base[i * str[a]];
        Edt1D(f.data(), n[a], d.data(), v.data(), z.data());
        for (std::int64_t i = 0; i < n[a]; ++i) base[i * str[a]] = d[(size_t)i];
      }
  }
  PetscFunctionReturn(0);
}

} // namespace reef
