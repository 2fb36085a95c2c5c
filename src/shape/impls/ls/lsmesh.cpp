// Meshes for level sets: the reader with its closed-surface check, the zero level
// of a grid (IsoSurface of src/geom) and the exact signed distance of a closed mesh.
#include <reef/ls.hpp>
#include <reef/shapelib.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace reef {

PetscErrorCode LSMeshRead(MPI_Comm comm, const std::string &path, Mesh *m)
{
  PetscFunctionBegin;
  PetscCall(MeshRead(path, "-shape_ls_file", m));
  PetscCall(MeshCheckClosed(*m, path, "-shape_ls_file"));
  PetscFunctionReturn(0);
}

void LSMarchingTets(const LSGrid<double> &g, Mesh *m, const std::vector<int> *nodelabel, std::vector<int> *trilabel)
{
  const std::int64_t n[3] = {g.n[0], g.n[1], g.n[2]};
  IsoSurface(g.v.data(), n, g.origin, g.h, 0.0, m, nodelabel ? nodelabel->data() : nullptr, trilabel);
}

PetscErrorCode LSGridCheck(const LSGrid<double> &g, const std::string &what)
{
  PetscFunctionBegin;
  PetscCheck(std::isfinite(g.h) && g.h > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: grid spacing %g is not a positive length", what.c_str(), g.h);
  for (int a = 0; a < 3; ++a) PetscCheck(std::isfinite(g.origin[a]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: grid origin is not finite", what.c_str());
  for (size_t i = 0; i < g.v.size(); ++i)
    PetscCheck(std::isfinite(g.v[i]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: grid value %zu (node %zu, %zu, %zu) is %g; level-set values must be finite", what.c_str(), i,
               i % (size_t)g.n[0], (i / (size_t)g.n[0]) % (size_t)g.n[1], i / ((size_t)g.n[0] * g.n[1]), g.v[i]);
  PetscFunctionReturn(0);
}

// ---- exact distance to a closed mesh -----------------------------------------

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
static Vec3 ClosestOnTriangle(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c)
{
  const Vec3   ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3   bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3   cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

PetscErrorCode LSGridFromMesh(const Mesh &m0, const Mat3 &Rot, const Vec3 &shift, double h, int pad, LSGrid<double> *g)
{
  PetscFunctionBegin;
  PetscCheck(m0.nt() >= 4, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "A closed mesh needs at least 4 triangles, this one has %zu", m0.nt());
  std::vector<Vec3> w(m0.nv());
  Vec3              lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t i = 0; i < w.size(); ++i) {
    w[i] = Rot.transpose() * (MeshVertex(m0, i) - shift);
    lo   = lo.cwiseMin(w[i]), hi = hi.cwiseMax(w[i]);
  }
  PetscCheck(std::isfinite(h) && h > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Level-set spacing %g is not a positive length", h);
  {
    double nodes = 1;
    for (int a = 0; a < 3; ++a) nodes *= std::ceil((hi[a] - lo[a]) / h) + 1 + 2 * pad;
    PetscCall(ShapeCheckAllocation(nodes * 5 * sizeof(double), "Level-set grid of a mesh (spacing " + std::to_string(h) + " m)"));
  }
  PetscCall(LSGridSample([](const Vec3 &) { return 0.0; }, lo, hi, h, pad, g));
  const size_t        N = g->Size();
  std::vector<double> d(N, std::numeric_limits<double>::infinity());
  std::vector<int>    best(N, -1);
  auto node = [&](int i, int j, int k) { return Vec3(g->origin[0] + i * h, g->origin[1] + j * h, g->origin[2] + k * h); };
  auto tryt = [&](size_t id, const Vec3 &p, int t) {
    const auto  *f  = &m0.tri[3 * (size_t)t];
    const double dd = (ClosestOnTriangle(p, w[f[0]], w[f[1]], w[f[2]]) - p).norm();
    if (dd < d[id]) d[id] = dd, best[id] = t;
  };
  // 1. exact in a band of 1.5 cells around every triangle
  const double band = 1.5 * h;
  for (int t = 0; t < (int)m0.nt(); ++t) {
    const auto *f = &m0.tri[3 * (size_t)t];
    Vec3        a = w[f[0]].cwiseMin(w[f[1]]).cwiseMin(w[f[2]]) - Vec3::Constant(band);
    Vec3        b = w[f[0]].cwiseMax(w[f[1]]).cwiseMax(w[f[2]]) + Vec3::Constant(band);
    int         l[3], u[3];
    for (int c = 0; c < 3; ++c) {
      l[c] = std::max(0, (int)std::ceil((a[c] - g->origin[c]) / h));
      u[c] = std::min(g->n[c] - 1, (int)std::floor((b[c] - g->origin[c]) / h));
    }
    for (int k = l[2]; k <= u[2]; ++k)
      for (int j = l[1]; j <= u[1]; ++j)
        for (int i = l[0]; i <= u[0]; ++i) tryt(g->Index(i, j, k), node(i, j, k), t);
  }
  // 2. closest-triangle propagation (fast sweeping in the 8 diagonal orders, twice)
  for (int round = 0; round < 2; ++round)
    for (int s = 0; s < 8; ++s) {
      const int di = s & 1 ? -1 : 1, dj = s & 2 ? -1 : 1, dk = s & 4 ? -1 : 1;
      for (int kk = 0; kk < g->n[2]; ++kk) {
        const int k = dk > 0 ? kk : g->n[2] - 1 - kk;
        for (int jj = 0; jj < g->n[1]; ++jj) {
          const int j = dj > 0 ? jj : g->n[1] - 1 - jj;
          for (int ii = 0; ii < g->n[0]; ++ii) {
            const int    i  = di > 0 ? ii : g->n[0] - 1 - ii;
            const size_t id = g->Index(i, j, k);
            const Vec3   p  = node(i, j, k);
            const int    nb[3][3] = {{i - di, j, k}, {i, j - dj, k}, {i, j, k - dk}};
            for (auto &q : nb) {
              if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= g->n[0] || q[1] >= g->n[1] || q[2] >= g->n[2]) continue;
              const int t = best[g->Index(q[0], q[1], q[2])];
              if (t >= 0 && t != best[id]) tryt(id, p, t);
            }
          }
        }
      }
    }
  // 3. sign by the parity of crossings along each x line (lines nudged off the
  //    grid by an irrational fraction of h so that no line hits an edge exactly)
  const double        ey = 0.7071067811865476e-7 * h, ez = 0.5772156649015329e-7 * h;
  std::vector<std::vector<double>> cross((size_t)g->n[1] * g->n[2]);
  for (size_t t = 0; t < m0.nt(); ++t) {
    const auto *f = &m0.tri[3 * t];
    const Vec3 &A = w[f[0]], &B = w[f[1]], &C = w[f[2]];
    const double ylo = std::min({A[1], B[1], C[1]}), yhi = std::max({A[1], B[1], C[1]});
    const double zlo = std::min({A[2], B[2], C[2]}), zhi = std::max({A[2], B[2], C[2]});
    const int    j0 = std::max(0, (int)std::ceil((ylo - ey - g->origin[1]) / h)), j1 = std::min(g->n[1] - 1, (int)std::floor((yhi - ey - g->origin[1]) / h));
    const int    k0 = std::max(0, (int)std::ceil((zlo - ez - g->origin[2]) / h)), k1 = std::min(g->n[2] - 1, (int)std::floor((zhi - ez - g->origin[2]) / h));
    const double det = (B[1] - A[1]) * (C[2] - A[2]) - (C[1] - A[1]) * (B[2] - A[2]);
    if (det == 0) continue;
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        const double y = g->origin[1] + j * h + ey, z = g->origin[2] + k * h + ez;
        const double u = ((y - A[1]) * (C[2] - A[2]) - (C[1] - A[1]) * (z - A[2])) / det;
        const double v = ((B[1] - A[1]) * (z - A[2]) - (y - A[1]) * (B[2] - A[2])) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        cross[j + (size_t)g->n[1] * k].push_back(A[0] + u * (B[0] - A[0]) + v * (C[0] - A[0]));
      }
  }
  for (int k = 0; k < g->n[2]; ++k)
    for (int j = 0; j < g->n[1]; ++j) {
      auto &cx = cross[j + (size_t)g->n[1] * k];
      std::sort(cx.begin(), cx.end());
      size_t c = 0;
      for (int i = 0; i < g->n[0]; ++i) {
        const double x = g->origin[0] + i * h;
        while (c < cx.size() && cx[c] < x) ++c;
        const size_t id = g->Index(i, j, k);
        g->v[id]        = (c & 1) ? d[id] : -d[id];
      }
    }
  PetscFunctionReturn(0);
}

} // namespace reef
