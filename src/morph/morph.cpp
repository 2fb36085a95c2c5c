// Morphology descriptors of a voxel particle.
#include <reef/morph.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace reef {

namespace {

inline std::uint32_t Find(std::vector<std::uint32_t> &p, std::uint32_t x)
{
  while (p[x] != x) {
    p[x] = p[p[x]];
    x    = p[x];
  }
  return x;
}

// Local thickness (Hildebrand & Ruegsegger 1997) of the pore phase by painting the maximal
// balls of the distance ridge, largest first; a ball wholly inside the ball that first covered
// its centre is skipped. Pore bodies: ridge balls whose centre no larger ball covers.
void LocalThickness(const Mask &pore, std::vector<float> &thick, std::vector<float> &bodies)
{
  std::vector<float> d2;
  SquaredEDT(pore, 0, &d2);
  const std::int64_t nx = pore.n[0], ny = pore.n[1], nz = pore.n[2], np = nx * ny;
  struct Cand {
    float        d2;
    std::int64_t c;
  };
  std::vector<Cand> cand;
  for (std::int64_t k = 1; k + 1 < nz; ++k)
    for (std::int64_t j = 1; j + 1 < ny; ++j)
      for (std::int64_t i = 1; i + 1 < nx; ++i) {
        const std::int64_t c = i + nx * j + np * k;
        const float        v = d2[(size_t)c];
        if (v <= 0) continue;
        if (v >= d2[(size_t)c - 1] && v >= d2[(size_t)c + 1] && v >= d2[(size_t)(c - nx)] && v >= d2[(size_t)(c + nx)] && v >= d2[(size_t)(c - np)] &&
            v >= d2[(size_t)(c + np)])
          cand.push_back({v, c});
      }
  std::sort(cand.begin(), cand.end(), [](const Cand &a, const Cand &b) { return a.d2 > b.d2 || (a.d2 == b.d2 && a.c < b.c); });
  thick.assign((size_t)pore.size(), 0.0f);
  std::vector<std::int32_t> owner((size_t)pore.size(), -1);
  bodies.clear();
  for (size_t q = 0; q < cand.size(); ++q) {
    const std::int64_t c = cand[q].c;
    const std::int64_t ci = c % nx, cj = (c / nx) % ny, ck = c / np;
    const float        r = std::sqrt(cand[q].d2);
    const std::int32_t o = owner[(size_t)c];
    if (o >= 0) {
      const std::int64_t oc = cand[(size_t)o].c;
      const double       dx = (double)(oc % nx - ci), dy = (double)((oc / nx) % ny - cj), dz = (double)(oc / np - ck);
      if (std::sqrt(dx * dx + dy * dy + dz * dz) + r <= std::sqrt(cand[(size_t)o].d2)) continue;
    } else if (cand[q].d2 >= 2) bodies.push_back(2 * r - 1); // bodies from about two voxels across: smaller maxima are wall roughness
    const float        t = 2 * r - 1; // diameter of the ball that fits between voxel faces (voxels)
    const std::int64_t R = (std::int64_t)std::ceil(r);
    for (std::int64_t dk = -R; dk <= R; ++dk)
      for (std::int64_t dj = -R; dj <= R; ++dj)
        for (std::int64_t di = -R; di <= R; ++di) {
          if ((float)(di * di + dj * dj + dk * dk) >= cand[q].d2) continue;
          const std::int64_t ii = ci + di, jj = cj + dj, kk = ck + dk;
          if (ii < 0 || jj < 0 || kk < 0 || ii >= nx || jj >= ny || kk >= nz) continue;
          const std::int64_t v = ii + nx * jj + np * kk;
          if (thick[(size_t)v] < t) thick[(size_t)v] = t;
          if (owner[(size_t)v] < 0) owner[(size_t)v] = (std::int32_t)q;
        }
  }
  for (std::int64_t v = 0; v < pore.size(); ++v)
    if (pore.v[(size_t)v] && thick[(size_t)v] <= 0) thick[(size_t)v] = 2 * std::sqrt(d2[(size_t)v]) - 1;
}

} // namespace

PetscErrorCode MaskSmoothSurface(const Mask &m, int iters, double band, double slack, Field *phi)
{
  PetscFunctionBegin;
  PetscCall(MaskSignedDistance(m, phi));
  for (auto &x : phi->v) x = (float)(x / m.h); // voxel units
  phi->h                    = m.h;
  const std::int64_t nx = m.n[0], ny = m.n[1], np = nx * m.n[1], nz = m.n[2];
  std::vector<std::int64_t> b;
  for (std::int64_t k = 1; k + 1 < nz; ++k)
    for (std::int64_t j = 1; j + 1 < ny; ++j)
      for (std::int64_t i = 1; i + 1 < nx; ++i) {
        const std::int64_t c = i + nx * j + np * k;
        if (std::fabs(phi->v[(size_t)c]) <= band) b.push_back(c);
      }
  std::vector<float> nv(b.size()), lo(b.size()), hi(b.size());
  float             *P = phi->v.data();
  for (size_t q = 0; q < b.size(); ++q) {
    const float p0 = P[b[q]];
    lo[q] = m.v[(size_t)b[q]] ? std::max(0.0f, p0 - (float)slack) : p0 - (float)slack;
    hi[q] = m.v[(size_t)b[q]] ? p0 + (float)slack : std::min(0.0f, p0 + (float)slack);
  }
  for (int it = 0; it < iters; ++it) {
    for (size_t q = 0; q < b.size(); ++q) {
      const std::int64_t c = b[q];
      float              a = (P[c - 1] + P[c + 1] + P[c - nx] + P[c + nx] + P[c - np] + P[c + np]) * (1.0f / 6.0f);
      nv[q]                = std::clamp(a, lo[q], hi[q]); // each voxel stays on its side, within slack
    }
    for (size_t q = 0; q < b.size(); ++q) P[b[q]] = nv[q];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MorphRoundness(const Field &phi, const Mesh &mesh, double r_ins, double min_area, double tol, int passes, double *roundness, int *ncorners)
{
  PetscFunctionBegin;
  const size_t nv = mesh.nv();
  const std::int64_t nx = phi.n[0], ny = phi.n[1], nz = phi.n[2];
  std::vector<double> kmax(nv, 0.0), varea(nv, 0.0);
  auto F = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    i = std::clamp<std::int64_t>(i, 0, nx - 1);
    j = std::clamp<std::int64_t>(j, 0, ny - 1);
    k = std::clamp<std::int64_t>(k, 0, nz - 1);
    return (double)phi.v[(size_t)phi.idx(i, j, k)];
  };
  for (size_t v = 0; v < nv; ++v) {
    double u[3];
    for (int a = 0; a < 3; ++a) u[a] = mesh.x[3 * v + a] / phi.h - phi.origin[a] - 0.5;
    const std::int64_t i0 = (std::int64_t)std::floor(u[0]), j0 = (std::int64_t)std::floor(u[1]), k0 = (std::int64_t)std::floor(u[2]);
    const double       fx = u[0] - i0, fy = u[1] - j0, fz = u[2] - k0;
    Eigen::Vector3d    g = Eigen::Vector3d::Zero();
    Eigen::Matrix3d    H = Eigen::Matrix3d::Zero();
    for (int c = 0; c < 8; ++c) {
      const int          a = c & 1, bb = (c >> 1) & 1, d = (c >> 2) & 1;
      const double       w = (a ? fx : 1 - fx) * (bb ? fy : 1 - fy) * (d ? fz : 1 - fz);
      const std::int64_t i = i0 + a, j = j0 + bb, k = k0 + d;
      const double       f0 = F(i, j, k);
      g(0) += w * 0.5 * (F(i + 1, j, k) - F(i - 1, j, k));
      g(1) += w * 0.5 * (F(i, j + 1, k) - F(i, j - 1, k));
      g(2) += w * 0.5 * (F(i, j, k + 1) - F(i, j, k - 1));
      H(0, 0) += w * (F(i + 1, j, k) - 2 * f0 + F(i - 1, j, k));
      H(1, 1) += w * (F(i, j + 1, k) - 2 * f0 + F(i, j - 1, k));
      H(2, 2) += w * (F(i, j, k + 1) - 2 * f0 + F(i, j, k - 1));
      H(0, 1) += w * 0.25 * (F(i + 1, j + 1, k) - F(i + 1, j - 1, k) - F(i - 1, j + 1, k) + F(i - 1, j - 1, k));
      H(0, 2) += w * 0.25 * (F(i + 1, j, k + 1) - F(i + 1, j, k - 1) - F(i - 1, j, k + 1) + F(i - 1, j, k - 1));
      H(1, 2) += w * 0.25 * (F(i, j + 1, k + 1) - F(i, j + 1, k - 1) - F(i, j - 1, k + 1) + F(i, j - 1, k - 1));
    }
    H(1, 0) = H(0, 1);
    H(2, 0) = H(0, 2);
    H(2, 1) = H(1, 2);
    const double gn = g.norm();
    if (gn < 1e-12) continue;
    const Eigen::Vector3d n = g / gn;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
    const Eigen::Matrix3d K = -(P * H * P) / gn; // shape operator, > 0 for convex (voxel units)
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(K, Eigen::EigenvaluesOnly);
    kmax[v] = es.eigenvalues().maxCoeff() / phi.h;
  }
  // Vertex areas and one-ring neighbours (two passes of averaging calm the estimate).
  std::vector<std::vector<std::uint32_t>> nbr(nv);
  for (size_t t = 0; t < mesh.nt(); ++t) {
    const std::uint32_t *T = &mesh.tri[3 * t];
    const double        *a = &mesh.x[3 * (size_t)T[0]], *b = &mesh.x[3 * (size_t)T[1]], *c = &mesh.x[3 * (size_t)T[2]];
    Eigen::Vector3d      e1(b[0] - a[0], b[1] - a[1], b[2] - a[2]), e2(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    const double         A = 0.5 * e1.cross(e2).norm();
    for (int q = 0; q < 3; ++q) {
      varea[T[q]] += A / 3;
      nbr[T[q]].push_back(T[(q + 1) % 3]);
    }
  }
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<double> s(nv);
    for (size_t v = 0; v < nv; ++v) {
      double acc = kmax[v];
      for (auto w : nbr[v]) acc += kmax[w];
      s[v] = acc / (1 + nbr[v].size());
    }
    kmax.swap(s);
  }
  std::vector<std::uint32_t> par(nv);
  std::iota(par.begin(), par.end(), 0u);
  const double kc = 1.0 / ((1.0 - tol) * r_ins); // eq. 5 with a numerical margin
  for (size_t v = 0; v < nv; ++v)
    if (kmax[v] > kc)
      for (auto w : nbr[v])
        if (kmax[w] > kc) {
          std::uint32_t a = Find(par, (std::uint32_t)v), b = Find(par, w);
          if (a != b) par[std::max(a, b)] = std::min(a, b);
        }
  std::vector<double> rk(nv, 0.0), ra(nv, 0.0);
  for (size_t v = 0; v < nv; ++v)
    if (kmax[v] > kc) {
      const std::uint32_t r = Find(par, (std::uint32_t)v);
      rk[r]                 = std::max(rk[r], kmax[v]);
      ra[r] += varea[v];
    }
  double sum = 0;
  int    N   = 0;
  for (size_t v = 0; v < nv; ++v)
    if (rk[v] > 0 && ra[v] >= min_area) {
      sum += 1.0 / rk[v];
      ++N;
    }
  *roundness = N ? sum / (N * r_ins) : 1.0;
  *ncorners  = N;
  PetscFunctionReturn(0);
}

// Radius of the largest sphere inside the grain: EDT candidates refined against the surface
// (the smoothed field phi whose zero level is mesh); the EDT estimate where there is no usable surface.
static PetscErrorCode MaxInscribedRadius(const Mask &A, const Field &phi, const Mesh &mesh, double h, std::int64_t nA, double *radius)
{
  PetscFunctionBegin;
  std::vector<float> d2;
  PetscCall(SquaredEDT(A, 0, &d2));
  float dmax = 0;
  for (std::int64_t i = 0; i < A.size(); ++i)
    if (A.v[(size_t)i]) dmax = std::max(dmax, d2[(size_t)i]);
  const float               lim = std::pow(std::max(0.0f, std::sqrt(dmax) - 1.5f), 2.0f);
  std::vector<std::pair<float, std::int64_t>> cand;
  for (std::int64_t i = 0; i < A.size(); ++i)
    if (A.v[(size_t)i] && d2[(size_t)i] >= lim) cand.push_back({d2[(size_t)i], i});
  std::sort(cand.begin(), cand.end(), [](auto &a, auto &b) { return a.first > b.first; });
  if (cand.size() > 64) cand.resize(64);
  // Without a usable surface: the EDT estimate (distance from the deepest voxel centre to the nearest background voxel face).
  const double edt_best = (std::sqrt((double)dmax) - 0.5) * h;
  double       best     = edt_best;
  // The smoothed field whose zero level is the mesh, trilinear at p (metres from the volume's
  // first voxel corner; nodes at voxel centres); <= 0 outside the grain and off the crop.
  auto inside = [&](const double p[3]) {
    double       u[3];
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      u[a] = p[a] / h - (double)phi.origin[a] - 0.5;
      c[a] = (std::int64_t)std::floor(u[a]);
      if (!(c[a] >= 0 && c[a] + 1 < phi.n[a])) return false;
      u[a] -= (double)c[a];
    }
    double f = 0;
    for (int q = 0; q < 8; ++q) {
      const int a = q & 1, b = (q >> 1) & 1, d = (q >> 2) & 1;
      f += (a ? u[0] : 1 - u[0]) * (b ? u[1] : 1 - u[1]) * (d ? u[2] : 1 - u[2]) * phi.v[(size_t)phi.idx(c[0] + a, c[1] + b, c[2] + d)];
    }
    return f > 0;
  };
  if (mesh.nt()) {
    // Distance from p to the surface (its triangles); the centre is then refined off the voxel
    // lattice by a pattern search, over the triangles of a shell round the best candidate. The
    // centre stays inside the surface: outside it (a few-voxel grain, whose smoothed surface can
    // miss the voxel centres) the distance grows without bound and the search would never end.
    // Triangles, not vertices: on the few vertices of a tiny grain a vertex distance exceeds the
    // half-width of the grain.
    auto tridist2 = [&](const double p[3], size_t t) {
      const std::uint32_t *T = &mesh.tri[3 * t];
      const Eigen::Vector3d P(p[0], p[1], p[2]), A0(&mesh.x[3 * (size_t)T[0]]), B0(&mesh.x[3 * (size_t)T[1]]), C0(&mesh.x[3 * (size_t)T[2]]);
      // Closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
      const Eigen::Vector3d ab = B0 - A0, ac = C0 - A0, ap = P - A0;
      const double          d1 = ab.dot(ap), d2 = ac.dot(ap);
      if (d1 <= 0 && d2 <= 0) return (P - A0).squaredNorm();
      const Eigen::Vector3d bp = P - B0;
      const double          d3 = ab.dot(bp), d4 = ac.dot(bp);
      if (d3 >= 0 && d4 <= d3) return (P - B0).squaredNorm();
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0 && d1 >= 0 && d3 <= 0) return (P - (A0 + d1 / (d1 - d3) * ab)).squaredNorm();
      const Eigen::Vector3d cp = P - C0;
      const double          d5 = ab.dot(cp), d6 = ac.dot(cp);
      if (d6 >= 0 && d5 <= d6) return (P - C0).squaredNorm();
      const double vb = d5 * d2 - d1 * d6;
      if (vb <= 0 && d2 >= 0 && d6 <= 0) return (P - (A0 + d2 / (d2 - d6) * ac)).squaredNorm();
      const double va = d3 * d6 - d5 * d4;
      if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return (P - (B0 + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (C0 - B0))).squaredNorm();
      const double den = 1 / (va + vb + vc);
      return (P - (A0 + ab * (vb * den) + ac * (vc * den))).squaredNorm();
    };
    // To the triangles of sub, or (sub null: the candidates, ranked cheaply) to every vertex.
    auto dist = [&](const double p[3], const std::vector<std::uint32_t> *sub) {
      double dm = 1e300;
      if (sub)
        for (std::uint32_t t : *sub) dm = std::min(dm, tridist2(p, t));
      else
        for (size_t v = 0; v < mesh.nv(); ++v) {
          const double dx = mesh.x[3 * v] - p[0], dy = mesh.x[3 * v + 1] - p[1], dz = mesh.x[3 * v + 2] - p[2];
          dm              = std::min(dm, dx * dx + dy * dy + dz * dz);
        }
      return std::sqrt(dm);
    };
    double bp[3] = {0, 0, 0};
    best         = -1;
    for (auto &c : cand) {
      const std::int64_t i = c.second % A.n[0], j = (c.second / A.n[0]) % A.n[1], k = c.second / (A.n[0] * A.n[1]);
      const double       p[3] = {(A.origin[0] + i + 0.5) * h, (A.origin[1] + j + 0.5) * h, (A.origin[2] + k + 0.5) * h};
      if (!inside(p)) continue;
      const double d = dist(p, nullptr);
      if (d > best) {
        best = d;
        for (int a = 0; a < 3; ++a) bp[a] = p[a];
      }
    }
    if (best < 0) best = std::min(edt_best, 0.5 * std::cbrt((double)nA) * h); // no candidate inside the smoothed surface
    else {
      std::vector<std::uint32_t> shell; // triangles with a vertex near the best candidate's sphere
      for (size_t t = 0; t < mesh.nt(); ++t)
        for (int c = 0; c < 3; ++c) {
          const size_t v  = mesh.tri[3 * t + c];
          const double dx = mesh.x[3 * v] - bp[0], dy = mesh.x[3 * v + 1] - bp[1], dz = mesh.x[3 * v + 2] - bp[2];
          if (std::sqrt(dx * dx + dy * dy + dz * dz) < best + 4 * h) {
            shell.push_back((std::uint32_t)t);
            break;
          }
        }
      best = dist(bp, &shell); // the vertex distance exceeds the distance to the surface
      // Each move increases the distance and stays inside a bounded surface, so the search ends;
      // the cap (far more moves than the 1.5 voxels between a candidate and the centre need) only guards it.
      for (double step = 0.5 * h; step > 0.02 * h; step *= 0.5) {
        bool moved = true;
        for (int moves = 0; moved && moves < 256; ++moves) {
          moved = false;
          for (int dk = -1; dk <= 1; ++dk)
            for (int dj = -1; dj <= 1; ++dj)
              for (int di = -1; di <= 1; ++di) {
                if (!di && !dj && !dk) continue;
                const double p[3] = {bp[0] + di * step, bp[1] + dj * step, bp[2] + dk * step};
                if (!inside(p)) continue;
                const double d = dist(p, &shell);
                if (d > best * (1 + 1e-9)) {
                  best = d;
                  for (int a = 0; a < 3; ++a) bp[a] = p[a];
                  moved = true;
                }
              }
        }
      }
    }
  }
  *radius = best;
  PetscFunctionReturn(0);
}

PetscErrorCode MorphCompute(const Mask &apparent, const Mask *solid, const MorphOptions &opt, Morphology *M, Mesh *surface)
{
  PetscFunctionBegin;
  const double       h   = apparent.h;
  const std::int64_t pad = (std::int64_t)std::ceil(opt.band) + 3;
  Mask               A   = apparent;
  PetscCall(MaskPad(&A, pad));
  *M = Morphology();
  // Counts, centroid and second moments of the apparent shape.
  double       s[3] = {0, 0, 0}, ss[3][3] = {{0}};
  std::int64_t nA   = 0;
  for (std::int64_t k = 0; k < A.n[2]; ++k)
    for (std::int64_t j = 0; j < A.n[1]; ++j)
      for (std::int64_t i = 0; i < A.n[0]; ++i)
        if (A.v[(size_t)A.idx(i, j, k)]) {
          const double p[3] = {(double)i, (double)j, (double)k};
          ++nA;
          for (int a = 0; a < 3; ++a) {
            s[a] += p[a];
            for (int b = 0; b < 3; ++b) ss[a][b] += p[a] * p[b];
          }
        }
  PetscCheck(nA > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Morphology of an empty particle crop");
  M->apparent_voxels = nA;
  M->apparent_volume = (double)nA * h * h * h;
  if (solid) {
    std::int64_t nS = 0;
    for (auto x : solid->v) nS += x != 0;
    M->solid_voxels = nS;
    M->solid_volume = (double)nS * h * h * h;
    M->porosity     = 1.0 - (double)nS / (double)nA;
  } else {
    M->solid_voxels = nA;
    M->solid_volume = M->apparent_volume;
  }
  M->equivalent_diameter = std::cbrt(6 * M->apparent_volume / M_PI);
  Eigen::Matrix3d C;
  for (int a = 0; a < 3; ++a) {
    M->centroid[a] = (A.origin[a] + s[a] / nA + 0.5) * h;
    for (int b = 0; b < 3; ++b) C(a, b) = ss[a][b] / nA - (s[a] / nA) * (s[b] / nA);
  }
  // Smooth surface, mesh, area and volume.
  Field phi;
  Mesh  mesh;
  PetscCall(MaskSmoothSurface(A, opt.smooth_iters, opt.band, opt.slack, &phi));
  PetscCall(MeshIsosurface(phi, 0.0, &mesh));
  M->area   = MeshArea(mesh);
  M->volume = MeshVolume(mesh);
  if (M->area > 0) M->sphericity = std::cbrt(36 * M_PI * M->volume * M->volume) / M->area;
  // Principal frame and bounding box of the surface in it (eq. 1-2).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  double                                         lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t v = 0; v < mesh.nv(); ++v)
    for (int a = 0; a < 3; ++a) {
      const double p = es.eigenvectors().col(a).dot(Eigen::Vector3d(mesh.x[3 * v], mesh.x[3 * v + 1], mesh.x[3 * v + 2]));
      lo[a]          = std::min(lo[a], p);
      hi[a]          = std::max(hi[a], p);
    }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return hi[a] - lo[a] > hi[b] - lo[b]; });
  for (int q = 0; q < 3; ++q) {
    M->L[q] = mesh.nv() ? hi[order[q]] - lo[order[q]] : 0;
    for (int a = 0; a < 3; ++a) M->axes[q][a] = es.eigenvectors()(a, order[q]);
  }
  if (M->L[0] > 0) {
    M->a_yx = M->L[1] / M->L[0];
    M->a_zx = M->L[2] / M->L[0];
  }
  // Maximum inscribed sphere: EDT candidates refined against the surface vertices.
  PetscCall(MaxInscribedRadius(A, phi, mesh, h, nA, &M->r_ins));
  if (opt.roundness && mesh.nv() && M->r_ins > 0) {
    const double amin = opt.corner_min_area > 0 ? opt.corner_min_area : 2 * h * h;
    Field ps = phi;
    PetscCall(FieldGaussian(&ps, std::max(opt.curv_sigma, opt.curv_rel * M->r_ins / h)));
    PetscCall(MorphRoundness(ps, mesh, M->r_ins, amin, opt.corner_tol, opt.curv_passes, &M->roundness, &M->ncorners));
  }
  // Pore sizes from the local thickness of the void-filled minus solid voxels.
  if (solid && opt.pores && M->porosity > 0) {
    PetscCheck(solid->n == apparent.n && solid->origin == apparent.origin, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
               "Solid and apparent crops must share one grid");
    Mask S = *solid;
    PetscCall(MaskPad(&S, pad));
    Mask P = A;
    for (std::int64_t i = 0; i < P.size(); ++i) P.v[(size_t)i] = A.v[(size_t)i] && !S.v[(size_t)i];
    std::vector<float> thick, bodies;
    PetscCallCXX(LocalThickness(P, thick, bodies));
    float tmax = 0;
    for (std::int64_t i = 0; i < P.size(); ++i)
      if (P.v[(size_t)i]) tmax = std::max(tmax, thick[(size_t)i]);
    const int nb = std::max(1, (int)std::ceil(tmax));
    M->pore_edges.resize(nb + 1);
    for (int q = 0; q <= nb; ++q) M->pore_edges[q] = (q + 0.5) * h; // bin q holds thickness (q + 1) voxels
    M->pore_volume_fraction.assign(nb, 0.0);
    M->pore_bodies.assign(nb, 0);
    double tot = 0, mean = 0;
    for (std::int64_t i = 0; i < P.size(); ++i)
      if (P.v[(size_t)i]) {
        const int q = std::min(nb - 1, std::max(0, (int)std::floor(thick[(size_t)i] + 0.5) - 1));
        M->pore_volume_fraction[q] += 1;
        tot += 1;
        mean += thick[(size_t)i];
      }
    for (auto &x : M->pore_volume_fraction) x /= std::max(tot, 1.0);
    M->pore_mean_thickness = tot > 0 ? mean / tot * h : 0;
    for (float b : bodies) M->pore_bodies[std::min(nb - 1, std::max(0, (int)std::floor(b + 0.5) - 1))]++;
  }
  if (surface) *surface = std::move(mesh);
  PetscFunctionReturn(0);
}

} // namespace reef
