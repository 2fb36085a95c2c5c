// Surface nodes of a level set: area-weighted samples of the zero level,
// clustered by Lloyd iterations into n nodes of about equal area, each node
// projected onto the zero level (eq. 25) and weighted by the area it stands for.
#include <reef/ls.hpp>
#include <reef/shapelib.hpp>

#include <algorithm>
#include <limits>

namespace reef {
namespace {

// SplitMix64: a fixed, portable generator (results do not depend on the C++ library).
struct Rng {
  uint64_t s;
  double   Next()
  {
    uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z          = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z          = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
  }
};

// Centres binned in cubes of side a over their bounding box (a dense grid in CSR form:
// the Lloyd iterations ask it ~100,000 times per iteration, and a hash map's lookups
// were most of a template's set-up). Nearest visits the cubes and the centres in each
// in the order a hash map of cubes would, so the answer (ties included) is the same.
struct CubeGrid {
  double           a = 1;
  int              lo[3] = {0, 0, 0}, n[3] = {0, 0, 0};
  std::vector<int> start, items; // centres of cube q: items[start[q] .. start[q + 1])
  void Build(const std::vector<Vec3> &c, double size)
  {
    a = size;
    int hi[3] = {0, 0, 0};
    for (int d = 0; d < 3; ++d) lo[d] = std::numeric_limits<int>::max(), hi[d] = std::numeric_limits<int>::min();
    std::vector<int> ijk(3 * c.size()), cube(c.size()); // each centre's cube: its coordinates, its index
    for (size_t i = 0; i < c.size(); ++i)
      for (int d = 0; d < 3; ++d) {
        const int q = ijk[3 * i + d] = (int)std::floor(c[i][d] / a);
        lo[d] = std::min(lo[d], q), hi[d] = std::max(hi[d], q);
      }
    for (int d = 0; d < 3; ++d) n[d] = c.empty() ? 0 : hi[d] - lo[d] + 1;
    start.assign((size_t)n[0] * n[1] * n[2] + 1, 0);
    for (size_t i = 0; i < c.size(); ++i) {
      cube[i] = Index(ijk[3 * i], ijk[3 * i + 1], ijk[3 * i + 2]);
      ++start[cube[i] + 1];
    }
    for (size_t q = 1; q < start.size(); ++q) start[q] += start[q - 1];
    items.resize(c.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < c.size(); ++i) items[fill[cube[i]]++] = (int)i; // ascending within a cube
  }
  int Index(int i, int j, int k) const { return (i - lo[0]) + n[0] * ((j - lo[1]) + n[1] * (k - lo[2])); }
  int Nearest(const std::vector<Vec3> &c, const Vec3 &p) const
  {
    const int ci = (int)std::floor(p[0] / a), cj = (int)std::floor(p[1] / a), ck = (int)std::floor(p[2] / a);
    int       best = -1;
    double    bd   = 1e300;
    for (int r = 1; r < 64 && best < 0; r *= 2) {
      // Cubes outside the grid hold no centre.
      const int k0 = std::max(ck - r, lo[2]), k1 = std::min(ck + r, lo[2] + n[2] - 1);
      const int j0 = std::max(cj - r, lo[1]), j1 = std::min(cj + r, lo[1] + n[1] - 1);
      const int i0 = std::max(ci - r, lo[0]), i1 = std::min(ci + r, lo[0] + n[0] - 1);
      if (i0 > i1) continue;
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j) {
          // The cubes i0..i1 of a row are consecutive, so their centres are one run of items.
          const int e1 = start[Index(i1, j, k) + 1];
          for (int e = start[Index(i0, j, k)]; e < e1; ++e) {
            const int    m = items[e];
            const double d = (c[m] - p).squaredNorm();
            if (d < bd) bd = d, best = m;
          }
        }
    }
    if (best < 0)
      for (int q = 0; q < (int)c.size(); ++q) {
        const double d = (c[q] - p).squaredNorm();
        if (d < bd) bd = d, best = q;
      }
    return best;
  }
};

} // namespace

PetscErrorCode LSSurfaceNodes(const LSGrid<double> &g, const LSNodeOptions &opt, SurfaceNodes *nodes, double *carried)
{
  PetscFunctionBegin;
  std::vector<int> lab, tl;
  LSLabelVoids(g, &lab);
  Mesh m;
  LSMarchingTets(g, &m, &lab, &tl);
  // Which triangles carry nodes.
  std::vector<char> keep(m.nt(), 1);
  if (opt.voids != LSVoidNodes::All)
    for (size_t t = 0; t < m.nt(); ++t) keep[t] = tl[t] == 1;
  if (opt.voids == LSVoidNodes::None) {
    // Open pores: exterior surface that a closing of radius rho fills in. The
    // dilated set {Phi > -rho} is re-distanced; a point lies in a pore if it is
    // deeper than rho + h inside the dilation.
    double rho = opt.open_radius;
    if (!(rho > 0)) {
      double vol = 0;
      for (double x : g.v) vol += x > 0;
      rho = 0.15 * std::cbrt(6 * vol * g.h * g.h * g.h / M_PI);
    }
    const int            pd = (int)std::ceil(rho / g.h) + 2;
    int                  dn[3];
    for (int a = 0; a < 3; ++a) dn[a] = g.n[a] + 2 * pd;
    std::vector<uint8_t> dil((size_t)dn[0] * dn[1] * dn[2]);
    for (int k = 0; k < dn[2]; ++k)
      for (int j = 0; j < dn[1]; ++j)
        for (int i = 0; i < dn[0]; ++i) {
          const double p[3] = {g.origin[0] + (i - pd) * g.h, g.origin[1] + (j - pd) * g.h, g.origin[2] + (k - pd) * g.h};
          double       gr[3];
          dil[i + (size_t)dn[0] * (j + (size_t)dn[1] * k)] = g.Eval(p, gr) > -rho;
        }
    LSGrid<double> gd;
    PetscCall(LSGridFromVoxels(dil, dn, g.h, 0, &gd));
    for (int a = 0; a < 3; ++a) gd.origin[a] = g.origin[a] - pd * g.h;
    for (size_t t = 0; t < m.nt(); ++t) {
      if (!keep[t]) continue;
      const Vec3 c = (MeshCorner(m, t, 0) + MeshCorner(m, t, 1) + MeshCorner(m, t, 2)) / 3;
      double     gr[3];
      if (gd.Eval(c.data(), gr) > rho + g.h) keep[t] = 0;
    }
  }
  std::vector<double> cum;
  std::vector<int>    tri;
  double              A = 0;
  for (size_t t = 0; t < m.nt(); ++t) {
    if (!keep[t]) continue;
    A += 0.5 * (MeshCorner(m, t, 1) - MeshCorner(m, t, 0)).cross(MeshCorner(m, t, 2) - MeshCorner(m, t, 0)).norm();
    cum.push_back(A);
    tri.push_back((int)t);
  }
  *carried = A;
  nodes->x.clear(), nodes->y.clear(), nodes->z.clear(), nodes->w.clear(), nodes->clusters.clear();
  const PetscInt N = opt.n;
  if (N <= 0 || A <= 0) PetscFunctionReturn(0);
  // Stratified area-weighted samples.
  const size_t      M = (size_t)std::max<PetscInt>(16 * N, 20000);
  std::vector<Vec3> s(M);
  Rng               rng{opt.seed};
  for (size_t i = 0; i < M; ++i) {
    const double u  = (i + rng.Next()) / M * A;
    const size_t t  = std::min(tri.size() - 1, (size_t)(std::lower_bound(cum.begin(), cum.end(), u) - cum.begin()));
    const size_t f  = (size_t)tri[t];
    double       r1 = std::sqrt(rng.Next()), r2 = rng.Next();
    s[i]            = (1 - r1) * MeshCorner(m, f, 0) + r1 * (1 - r2) * MeshCorner(m, f, 1) + r1 * r2 * MeshCorner(m, f, 2);
  }
  // Initial centres: every (M/N)-th sample of a space-filling (cell) order.
  const double      a0 = std::sqrt(A / N);
  std::vector<size_t> ord(M);
  for (size_t i = 0; i < M; ++i) ord[i] = i;
  auto morton = [&](const Vec3 &p) {
    uint64_t key = 0;
    int      c[3];
    for (int d = 0; d < 3; ++d) c[d] = std::max(0, std::min(1023, (int)((p[d] - g.origin[d]) / (0.5 * a0))));
    for (int b = 9; b >= 0; --b)
      for (int d = 0; d < 3; ++d) key = (key << 1) | ((c[d] >> b) & 1);
    return key;
  };
  std::vector<uint64_t> mk(M);
  for (size_t i = 0; i < M; ++i) mk[i] = morton(s[i]);
  std::sort(ord.begin(), ord.end(), [&](size_t x, size_t y) { return mk[x] < mk[y]; });
  std::vector<Vec3> c(N);
  for (PetscInt k = 0; k < N; ++k) c[k] = s[ord[(size_t)((k + 0.5) * M / N)]];
  // Lloyd iterations on the samples; centres projected back onto the surface.
  {
    double cubes = 1; // the centres' grid of cubes of side a0, from the samples' box (the centres stay near it)
    for (int d = 0; d < 3; ++d) {
      double mn = 1e300, mx = -1e300;
      for (const Vec3 &p : s) mn = std::min(mn, p[d]), mx = std::max(mx, p[d]);
      cubes *= std::floor(mx / a0) - std::floor(mn / a0) + 3;
    }
    PetscCall(ShapeCheckAllocation(cubes * sizeof(int), "Placing " + std::to_string(N) + " surface nodes (a grid of " + std::to_string((long long)cubes) + " cubes)"));
  }
  std::vector<int>    asg(M);
  std::vector<double> cnt(N);
  CubeGrid            grid;
  for (int it = 0; it < 6; ++it) {
    grid.Build(c, a0);
    std::vector<Vec3> sum(N, Vec3::Zero());
    std::fill(cnt.begin(), cnt.end(), 0.0);
    for (size_t i = 0; i < M; ++i) {
      asg[i] = grid.Nearest(c, s[i]);
      sum[asg[i]] += s[i], cnt[asg[i]] += 1;
    }
    if (it == 5) break;
    int big = (int)(std::max_element(cnt.begin(), cnt.end()) - cnt.begin());
    for (PetscInt k = 0; k < N; ++k) {
      if (cnt[k] > 0) {
        const Vec3 p = sum[k] / cnt[k];
        Vec3       q;
        LSProject(g, p.data(), q.data(), 4);
        c[k] = q;
      } else { // empty cluster: restart it next to the largest one
        c[k] = c[big] + 0.25 * a0 * Vec3(rng.Next() - 0.5, rng.Next() - 0.5, rng.Next() - 0.5);
        cnt[big] *= 0.5;
        big = (int)(std::max_element(cnt.begin(), cnt.end()) - cnt.begin());
      }
    }
  }
  const double wa = A / (double)M;
  for (PetscInt k = 0; k < N; ++k) {
    if (!(cnt[k] > 0)) continue;
    nodes->x.push_back(c[k][0]), nodes->y.push_back(c[k][1]), nodes->z.push_back(c[k][2]);
    nodes->w.push_back(cnt[k] * wa);
  }
  PetscCall(SurfaceNodesCluster(*nodes, opt.per_cluster));
  PetscFunctionReturn(0);
}

} // namespace reef
