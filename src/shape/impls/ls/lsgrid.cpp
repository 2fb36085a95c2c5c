// Level-set grids: analytic distances, sampling, voxel EDT, resampling, void
// labels and mass properties with sub-cell accuracy.
#include <reef/ls.hpp>
#include <reef/shapelib.hpp>

#include <algorithm>
#include <limits>
#include <queue>

namespace reef {

double LSDistSphere(const Vec3 &p, double R) { return R - p.norm(); }

double LSDistBox(const Vec3 &p, const Vec3 &half)
{
  const Vec3 q = p.cwiseAbs() - half;
  if (q.maxCoeff() <= 0) return -q.maxCoeff();
  return -q.cwiseMax(0.0).norm();
}

// Distance to an ellipsoid (Eberly): the closest point is x_i = e_i^2 y_i / (t + e_i^2)
// where t is the largest root of sum (e_i y_i / (t + e_i^2))^2 = 1, t > -e_min^2.
// Zero coordinates are nudged off the axes so that the root stays bracketed.
double LSDistEllipsoid(const Vec3 &p, const Vec3 &e)
{
  Vec3 y = p.cwiseAbs();
  for (int a = 0; a < 3; ++a) y[a] = std::max(y[a], 1e-9 * e[a]);
  const double emin2 = e.cwiseProduct(e).minCoeff();
  auto         F     = [&](double t) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double r = e[a] * y[a] / (t + e[a] * e[a]);
      s += r * r;
    }
    return s - 1;
  };
  double lo = -emin2, hi = std::max(1e-30, y.norm() * e.maxCoeff());
  while (F(hi) > 0) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (F(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  Vec3         x;
  for (int a = 0; a < 3; ++a) x[a] = e[a] * e[a] * y[a] / (t + e[a] * e[a]);
  const double d      = (x - y).norm();
  const double inside = (p.cwiseQuotient(e)).squaredNorm() < 1;
  return inside ? d : -d;
}

double LSSuperellipsoidF(const Vec3 &p, const Vec3 &r, double epsE, double epsN)
{
  const double x = std::fabs(p[0] / r[0]), y = std::fabs(p[1] / r[1]), z = std::fabs(p[2] / r[2]);
  return std::pow(std::pow(x, 2 / epsE) + std::pow(y, 2 / epsE), epsE / epsN) + std::pow(z, 2 / epsN);
}

PetscErrorCode LSGridSample(const std::function<double(const Vec3 &)> &f, const Vec3 &lo, const Vec3 &hi, double h, int pad, LSGrid<double> *g)
{
  PetscFunctionBegin;
  PetscCheck(std::isfinite(h) && h > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Level-set spacing %g is not a positive length", h);
  PetscCheck(lo.allFinite() && hi.allFinite(), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Level-set box [%g, %g] x [%g, %g] x [%g, %g] is not finite", lo[0], hi[0], lo[1], hi[1],
             lo[2], hi[2]);
  {
    double nodes = 1;
    for (int a = 0; a < 3; ++a) nodes *= std::ceil((hi[a] - lo[a]) / h) + 1 + 2 * pad;
    PetscCall(ShapeCheckAllocation(nodes * sizeof(double), "Level-set grid of spacing " + std::to_string(h) + " m over a box of " + std::to_string(hi[0] - lo[0]) + " x " +
                                                             std::to_string(hi[1] - lo[1]) + " x " + std::to_string(hi[2] - lo[2]) + " m"));
  }
  for (int a = 0; a < 3; ++a) {
    const int cells = (int)std::ceil((hi[a] - lo[a]) / h - 1e-9);
    g->n[a]         = cells + 1 + 2 * pad;
    g->origin[a]    = 0.5 * (lo[a] + hi[a]) - 0.5 * (g->n[a] - 1) * h;
  }
  g->h = h, g->inv_h = 1 / h;
  PetscCallCXX(g->v.assign(g->Size(), 0.0));
  for (int k = 0; k < g->n[2]; ++k)
    for (int j = 0; j < g->n[1]; ++j)
      for (int i = 0; i < g->n[0]; ++i) g->v[g->Index(i, j, k)] = f(Vec3(g->origin[0] + i * h, g->origin[1] + j * h, g->origin[2] + k * h));
  PetscFunctionReturn(0);
}

// ---- voxels: exact squared EDT (SquaredEDT of src/geom) -------------------

// Squared distance (in voxels) from every voxel to the nearest voxel where mask is set.
static PetscErrorCode EDT3D(const std::vector<uint8_t> &mask, const int n[3], std::vector<double> &d2)
{
  PetscFunctionBegin;
  Mask m;
  m.n = {n[0], n[1], n[2]};
  m.v = mask;
  std::vector<float> f;
  PetscCall(SquaredEDT(m, 1, &f));
  d2.resize(f.size());
  for (size_t i = 0; i < f.size(); ++i) d2[i] = f[i] >= 1e30f ? std::numeric_limits<double>::infinity() : (double)f[i];
  PetscFunctionReturn(0);
}

PetscErrorCode LSGridFromVoxels(const std::vector<uint8_t> &solid, const int n[3], double voxel, int pad, LSGrid<double> *g)
{
  PetscFunctionBegin;
  PetscCheck((size_t)n[0] * n[1] * n[2] == solid.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "Voxel volume has %zu values, expected %d x %d x %d", solid.size(), n[0], n[1],
             n[2]);
  int m[3];
  for (int a = 0; a < 3; ++a) m[a] = n[a] + 2 * pad;
  PetscCall(ShapeCheckAllocation((double)m[0] * m[1] * m[2] * 26.0, "Level set of a " + std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) + " voxel volume"));
  std::vector<uint8_t> in((size_t)m[0] * m[1] * m[2], 0), out;
  size_t               count = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        if (solid[i + (size_t)n[0] * (j + (size_t)n[1] * k)]) in[(i + pad) + (size_t)m[0] * ((j + pad) + (size_t)m[1] * (k + pad))] = 1, ++count;
  PetscCheck(count > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Voxel volume has no solid voxel");
  out.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) out[i] = !in[i];
  std::vector<double> dsolid, dvoid;
  PetscCall(EDT3D(in, m, dsolid)); // distance to the nearest solid voxel
  PetscCall(EDT3D(out, m, dvoid)); // distance to the nearest empty voxel
  g->n[0] = m[0], g->n[1] = m[1], g->n[2] = m[2];
  g->h = voxel, g->inv_h = 1 / voxel;
  for (int a = 0; a < 3; ++a) g->origin[a] = (-pad + 0.5) * voxel - 0.5 * n[a] * voxel; // centred volume, nodes at voxel centres
  g->v.resize(in.size());
  // The surface lies half a voxel from the centres on either side of it.
  for (size_t i = 0; i < in.size(); ++i) g->v[i] = in[i] ? (std::sqrt(dvoid[i]) - 0.5) * voxel : -(std::sqrt(dsolid[i]) - 0.5) * voxel;
  PetscFunctionReturn(0);
}

PetscErrorCode LSGridResample(const LSGrid<double> &fine, double H, LSGrid<double> *c)
{
  PetscFunctionBegin;
  PetscCheck(H >= fine.h * (1 - 1e-12), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_spacing %g must not be finer than the source grid spacing %g", H, fine.h);
  for (int a = 0; a < 3; ++a) {
    const double L = (fine.n[a] - 1) * fine.h;
    c->n[a]        = (int)std::ceil(L / H - 1e-9) + 1;
    c->origin[a]   = fine.origin[a] + 0.5 * L - 0.5 * (c->n[a] - 1) * H;
  }
  c->h = H, c->inv_h = 1 / H;
  PetscCallCXX(c->v.assign(c->Size(), 0.0));
  // Box average over [X - H/2, X + H/2]^3 on m^3 points at about the fine spacing.
  const int m = std::max(1, (int)std::lround(H / fine.h));
  for (int k = 0; k < c->n[2]; ++k)
    for (int j = 0; j < c->n[1]; ++j)
      for (int i = 0; i < c->n[0]; ++i) {
        const double X[3] = {c->origin[0] + i * H, c->origin[1] + j * H, c->origin[2] + k * H};
        double       s    = 0, g[3];
        for (int kk = 0; kk < m; ++kk)
          for (int jj = 0; jj < m; ++jj)
            for (int ii = 0; ii < m; ++ii) {
              const double p[3] = {X[0] + ((ii + 0.5) / m - 0.5) * H, X[1] + ((jj + 0.5) / m - 0.5) * H, X[2] + ((kk + 0.5) / m - 0.5) * H};
              s += fine.Eval(p, g);
            }
        c->v[c->Index(i, j, k)] = s / (m * m * m);
      }
  PetscFunctionReturn(0);
}

int LSLabelVoids(const LSGrid<double> &g, std::vector<int> *label)
{
  std::vector<int> &L = *label;
  L.assign(g.Size(), 0);
  const int n0 = g.n[0], n1 = g.n[1], n2 = g.n[2];
  auto      flood = [&](size_t seed, int lab) {
    std::vector<size_t> st{seed};
    L[seed] = lab;
    while (!st.empty()) {
      const size_t id = st.back();
      st.pop_back();
      const int i = (int)(id % n0), j = (int)((id / n0) % n1), k = (int)(id / ((size_t)n0 * n1));
      // The edges of the Kuhn tetrahedra (axes, three face diagonals, one body
      // diagonal), so that components match the zero level of LSMarchingTets.
      static const int off[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
      int nb[14][3];
      for (int o = 0; o < 7; ++o)
        for (int a = 0; a < 3; ++a) nb[2 * o][a] = (a == 0 ? i : a == 1 ? j : k) + off[o][a], nb[2 * o + 1][a] = (a == 0 ? i : a == 1 ? j : k) - off[o][a];
      for (auto &q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= n0 || q[1] >= n1 || q[2] >= n2) continue;
        const size_t c = g.Index(q[0], q[1], q[2]);
        if (L[c] == 0 && !(g.v[c] > 0)) L[c] = lab, st.push_back(c);
      }
    }
  };
  for (int k = 0; k < n2; ++k)
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n0; ++i) {
        if (i && j && k && i < n0 - 1 && j < n1 - 1 && k < n2 - 1) continue;
        const size_t c = g.Index(i, j, k);
        if (L[c] == 0 && !(g.v[c] > 0)) flood(c, 1);
      }
  int next = 2;
  for (size_t c = 0; c < g.Size(); ++c)
    if (L[c] == 0 && !(g.v[c] > 0)) flood(c, next++);
  return next - 2;
}

// Moments of the region {Phi_I > 0} of one cell; when `fill` is set, the nodes of
// closed voids count as solid (apparent volume).
PetscErrorCode LSComputeMassProperties(const LSGrid<double> &g, int sub, LSMassProperties *mp)
{
  PetscFunctionBegin;
  std::vector<int> lab;
  mp->voids = LSLabelVoids(g, &lab);
  const double h = g.h, hs = h / sub, dV = hs * hs * hs;
  double       V = 0, Va = 0;
  Vec3         S = Vec3::Zero();
  Mat3         Q = Mat3::Zero();
  const size_t s1 = g.n[0], s2 = (size_t)g.n[0] * g.n[1];
  for (int k = 0; k + 1 < g.n[2]; ++k)
    for (int j = 0; j + 1 < g.n[1]; ++j)
      for (int i = 0; i + 1 < g.n[0]; ++i) {
        const size_t i0 = g.Index(i, j, k);
        const size_t id[8] = {i0, i0 + 1, i0 + s1, i0 + s1 + 1, i0 + s2, i0 + s2 + 1, i0 + s2 + s1, i0 + s2 + s1 + 1};
        double       a[8];
        int          npos = 0, nvoid = 0;
        for (int c = 0; c < 8; ++c) {
          a[c] = g.v[id[c]];
          npos += a[c] > 0;
          nvoid += lab[id[c]] >= 2;
        }
        if (nvoid) { // apparent volume: voids filled; count the cell's void part once
          double va = 0;
          for (int kk = 0; kk < sub; ++kk)
            for (int jj = 0; jj < sub; ++jj)
              for (int ii = 0; ii < sub; ++ii) {
                const double x = (ii + 0.5) / sub, y = (jj + 0.5) / sub, z = (kk + 0.5) / sub;
                // a corner of a closed void is treated as solid by flipping its sign
                double b[8];
                for (int c = 0; c < 8; ++c) b[c] = lab[id[c]] >= 2 ? std::fabs(a[c]) : a[c];
                const double X = 1 - x, Y = 1 - y, Z = 1 - z;
                const double val = Z * (Y * (X * b[0] + x * b[1]) + y * (X * b[2] + x * b[3])) + z * (Y * (X * b[4] + x * b[5]) + y * (X * b[6] + x * b[7]));
                if (val > 0) va += dV;
              }
          Va += va;
        }
        double amin = 1e300;
        for (int c = 0; c < 8; ++c) amin = std::min(amin, std::fabs(a[c]));
        const bool near = amin < 1.7320508075688772 * h; // the zero level may cross this cell
        if (npos == 0 && !near) continue;
        const Vec3 o(g.origin[0] + i * h, g.origin[1] + j * h, g.origin[2] + k * h);
        if (npos == 8 && !near) {
          const Vec3 c = o + Vec3::Constant(0.5 * h);
          const double v = h * h * h;
          V += v, S += v * c;
          Q += v * (c * c.transpose() + Mat3::Identity() * (h * h / 12));
          if (!nvoid) Va += v;
          continue;
        }
        // Sub-cell integration. Inside the grid the values are reconstructed by
        // tricubic Catmull-Rom interpolation (fourth-order for a smooth field),
        // at the border by the trilinear interpolant.
        const bool cubic = i >= 1 && j >= 1 && k >= 1 && i + 2 < g.n[0] && j + 2 < g.n[1] && k + 2 < g.n[2];
        double     st[4][4][4];
        if (cubic)
          for (int c = 0; c < 4; ++c)
            for (int b = 0; b < 4; ++b)
              for (int aa = 0; aa < 4; ++aa) st[c][b][aa] = g.v[g.Index(i - 1 + aa, j - 1 + b, k - 1 + c)];
        auto cr = [](double t, double w[4]) {
          const double t2 = t * t, t3 = t2 * t;
          w[0] = 0.5 * (-t3 + 2 * t2 - t), w[1] = 0.5 * (3 * t3 - 5 * t2 + 2), w[2] = 0.5 * (-3 * t3 + 4 * t2 + t), w[3] = 0.5 * (t3 - t2);
        };
        double cv = 0;
        // separable contraction of the stencil: x, then y, then z
        static thread_local std::vector<double> W, rx, ry;
        if ((int)W.size() != 4 * sub) {
          W.resize(4 * sub);
          for (int q = 0; q < sub; ++q) cr((q + 0.5) / sub, &W[4 * q]);
        }
        if (cubic) {
          rx.resize(16 * sub), ry.resize(4 * sub * sub);
          for (int c = 0; c < 4; ++c)
            for (int b = 0; b < 4; ++b)
              for (int ii = 0; ii < sub; ++ii) {
                const double *w = &W[4 * ii], *r = st[c][b];
                rx[(c * 4 + b) * sub + ii] = w[0] * r[0] + w[1] * r[1] + w[2] * r[2] + w[3] * r[3];
              }
          for (int c = 0; c < 4; ++c)
            for (int jj = 0; jj < sub; ++jj)
              for (int ii = 0; ii < sub; ++ii) {
                const double *w = &W[4 * jj];
                ry[(c * sub + jj) * sub + ii] = w[0] * rx[(c * 4 + 0) * sub + ii] + w[1] * rx[(c * 4 + 1) * sub + ii] + w[2] * rx[(c * 4 + 2) * sub + ii] + w[3] * rx[(c * 4 + 3) * sub + ii];
              }
        }
        for (int kk = 0; kk < sub; ++kk)
          for (int jj = 0; jj < sub; ++jj)
            for (int ii = 0; ii < sub; ++ii) {
              const double x = (ii + 0.5) / sub, y = (jj + 0.5) / sub, z = (kk + 0.5) / sub, X = 1 - x, Y = 1 - y, Z = 1 - z;
              double       val;
              if (cubic) {
                const double *w = &W[4 * kk];
                val = w[0] * ry[(0 * sub + jj) * sub + ii] + w[1] * ry[(1 * sub + jj) * sub + ii] + w[2] * ry[(2 * sub + jj) * sub + ii] + w[3] * ry[(3 * sub + jj) * sub + ii];
              } else val = Z * (Y * (X * a[0] + x * a[1]) + y * (X * a[2] + x * a[3])) + z * (Y * (X * a[4] + x * a[5]) + y * (X * a[6] + x * a[7]));
              if (!(val > 0)) continue;
              const Vec3 c = o + Vec3(x, y, z) * h;
              cv += dV, S += dV * c;
              Q += dV * (c * c.transpose() + Mat3::Identity() * (hs * hs / 12));
            }
        V += cv;
        if (!nvoid) Va += cv;
      }
  PetscCheck(V > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Level set has no interior (Phi > 0 nowhere on the grid)");
  mp->volume = V, mp->apparent_volume = Va;
  mp->centroid = S / V;
  const Mat3 Qc = Q - V * mp->centroid * mp->centroid.transpose();
  mp->inertia   = Mat3::Identity() * Qc.trace() - Qc;
  // Principal axes, sorted by extent: smallest moment (longest axis) first.
  const double offd = std::max({std::fabs(mp->inertia(0, 1)), std::fabs(mp->inertia(0, 2)), std::fabs(mp->inertia(1, 2))});
  if (offd <= 1e-9 * mp->inertia.diagonal().maxCoeff()) {
    int p[3] = {0, 1, 2};
    std::stable_sort(p, p + 3, [&](int x, int y) { return mp->inertia(x, x) < mp->inertia(y, y) * (1 - 1e-9); });
    mp->axes.setZero();
    for (int c = 0; c < 3; ++c) mp->axes(p[c], c) = 1, mp->principal[c] = mp->inertia(p[c], p[c]);
  } else {
    Eigen::SelfAdjointEigenSolver<Mat3> es(mp->inertia);
    mp->principal = es.eigenvalues();
    mp->axes      = es.eigenvectors();
  }
  if (mp->axes.determinant() < 0) mp->axes.col(2) *= -1;
  // Surface areas of all zero levels; void surfaces are those facing a closed void.
  Mesh             m;
  std::vector<int> tl;
  LSMarchingTets(g, &m, &lab, &tl);
  mp->area = 0, mp->void_area = 0;
  for (size_t t = 0; t < m.nt(); ++t) {
    const double a = 0.5 * (MeshCorner(m, t, 1) - MeshCorner(m, t, 0)).cross(MeshCorner(m, t, 2) - MeshCorner(m, t, 0)).norm();
    mp->area += a;
    if (tl[t] >= 2) mp->void_area += a;
  }
  PetscFunctionReturn(0);
}

} // namespace reef
