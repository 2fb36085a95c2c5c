// SH templates: star centre search, shrinkage (section 4.2) kept as an affine
// map, principal frame, bounds, surface nodes evenly spread by area.
#include "shimpl.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace reef {

namespace {
double SHTemplateSdf(const ShapeTemplate &t, const double p[3], double g[3])
{
  double       gg[3];
  const double v = SHSdf(*static_cast<const SHGeometry *>(t.geometry.get()), p, gg);
  if (g) g[0] = gg[0], g[1] = gg[1], g[2] = gg[2];
  return v;
}

// Nearest-point search over a uniform grid of cells.
struct PointGrid {
  double           lo[3], cell;
  int              n[3];
  std::vector<int> head, next;
  const double    *x, *y, *z;
  void Build(const std::vector<double> &X, const std::vector<double> &Y, const std::vector<double> &Z, double c)
  {
    x = X.data(), y = Y.data(), z = Z.data(), cell = c;
    double hi[3] = {-1e300, -1e300, -1e300};
    lo[0] = lo[1] = lo[2] = 1e300;
    for (size_t i = 0; i < X.size(); ++i) {
      const double p[3] = {X[i], Y[i], Z[i]};
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    }
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, (int)((hi[a] - lo[a]) / cell) + 1);
    head.assign((size_t)n[0] * n[1] * n[2], -1), next.assign(X.size(), -1);
    for (size_t i = 0; i < X.size(); ++i) {
      const size_t c = Cell(X[i], Y[i], Z[i]);
      next[i] = head[c], head[c] = (int)i;
    }
  }
  int    Clamp(double v, int a) const { return std::min(n[a] - 1, std::max(0, (int)((v - lo[a]) / cell))); }
  size_t Cell(double px, double py, double pz) const { return (size_t)Clamp(px, 0) + (size_t)n[0] * ((size_t)Clamp(py, 1) + (size_t)n[1] * Clamp(pz, 2)); }
  int    Nearest(double px, double py, double pz) const
  {
    const int c[3] = {Clamp(px, 0), Clamp(py, 1), Clamp(pz, 2)};
    int       best = -1;
    double    bd = 1e300;
    for (int ring = 0; ring < std::max(n[0], std::max(n[1], n[2])); ++ring) {
      for (int k = c[2] - ring; k <= c[2] + ring; ++k)
        for (int j = c[1] - ring; j <= c[1] + ring; ++j)
          for (int i = c[0] - ring; i <= c[0] + ring; ++i) {
            if (std::max(std::abs(i - c[0]), std::max(std::abs(j - c[1]), std::abs(k - c[2]))) != ring) continue;
            if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) continue;
            for (int q = head[(size_t)i + (size_t)n[0] * ((size_t)j + (size_t)n[1] * k)]; q >= 0; q = next[q]) {
              const double d = (x[q] - px) * (x[q] - px) + (y[q] - py) * (y[q] - py) + (z[q] - pz) * (z[q] - pz);
              if (d < bd) bd = d, best = q;
            }
          }
      if (best >= 0 && std::sqrt(bd) < ring * cell) break;
    }
    return best;
  }
};
} // namespace

PetscErrorCode SHSurfaceNodes(const SHGeometry &G, PetscInt n, double area, SurfaceNodes *nd)
{
  PetscFunctionBegin;
  *nd = SurfaceNodes();
  if (n <= 0) PetscFunctionReturn(0);
  // Candidates: a fine Fibonacci set of fit-space directions with their area shares.
  const PetscInt      K = std::max<PetscInt>(12 * n, 4000);
  std::vector<double> ux, uy, uz, X(K), Y(K), Z(K), a(K);
  SphereDirections(K, ux, uy, uz);
  double sum = 0;
  for (PetscInt j = 0; j < K; ++j) {
    const double u[3] = {ux[j], uy[j], uz[j]};
    double       x[3], nn[3];
    a[j] = SHSurfacePoint(G, u, x, nn) * 4 * M_PI / K;
    X[j] = x[0], Y[j] = x[1], Z[j] = x[2], sum += a[j];
  }
  // Start: systematic resampling by area along the spiral, then weighted Lloyd
  // iterations on the surface (cells of nearest candidates, centres projected back).
  std::vector<double> nx(n), ny(n), nz(n), w(n);
  {
    double   acc = 0, target = 0.5 * sum / n;
    PetscInt k = 0;
    for (PetscInt j = 0; j < K && k < n; ++j) {
      acc += a[j];
      while (k < n && acc >= target) nx[k] = X[j], ny[k] = Y[j], nz[k] = Z[j], ++k, target += sum / n;
    }
    for (; k < n; ++k) nx[k] = X[K - 1], ny[k] = Y[K - 1], nz[k] = Z[K - 1];
  }
  const double        spacing = std::sqrt(sum / n);
  std::vector<int>    owner(K);
  std::vector<double> cx(n), cy(n), cz(n);
  for (int it = 0; it < 10; ++it) {
    PointGrid pg;
    pg.Build(nx, ny, nz, 1.5 * spacing);
    std::fill(w.begin(), w.end(), 0.0), std::fill(cx.begin(), cx.end(), 0.0), std::fill(cy.begin(), cy.end(), 0.0), std::fill(cz.begin(), cz.end(), 0.0);
    for (PetscInt j = 0; j < K; ++j) {
      const int q = pg.Nearest(X[j], Y[j], Z[j]);
      owner[j] = q, w[q] += a[j], cx[q] += a[j] * X[j], cy[q] += a[j] * Y[j], cz[q] += a[j] * Z[j];
    }
    if (it == 9) break;
    // Empty cells restart at the candidate farthest from its node.
    for (PetscInt q = 0; q < n; ++q) {
      if (w[q] > 0) {
        const double p[3] = {cx[q] / w[q], cy[q] / w[q], cz[q] / w[q]};
        double       s[3];
        SHProjectToSurface(G, p, s);
        nx[q] = s[0], ny[q] = s[1], nz[q] = s[2];
      } else {
        PetscInt far = 0;
        double   fd = -1;
        for (PetscInt j = 0; j < K; ++j) {
          const int    o = owner[j];
          const double d = std::hypot(X[j] - nx[o], Y[j] - ny[o], Z[j] - nz[o]);
          if (d > fd) fd = d, far = j;
        }
        nx[q] = X[far], ny[q] = Y[far], nz[q] = Z[far], owner[far] = (int)q;
      }
    }
  }
  // Weights: area of each node's cell, rescaled to the quadrature area.
  const double scale = area > 0 ? area / sum : 1.0;
  for (PetscInt q = 0; q < n; ++q) {
    if (!(w[q] > 0)) continue; // an empty final cell carries no area: drop it
    nd->x.push_back(nx[q]), nd->y.push_back(ny[q]), nd->z.push_back(nz[q]), nd->w.push_back(w[q] * scale);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SHTemplateCreate(const SHCoeffs &c, const double A[9], const double o[3], const SHTemplateOptions &opt, bool keep_frame,
                                std::shared_ptr<ShapeTemplate> *out)
{
  PetscFunctionBegin;
  auto              G = std::make_shared<SHGeometry>();
  SHGeometryOptions g0 = opt.geom;
  g0.table = false;
  g0.bound_ntheta = 16;
  PetscCall(SHGeometryCreate(c, A, o, g0, G.get()));
  SHMassProperties mp;
  PetscCall(SHComputeMassProperties(*G, 0, &mp));
  double An[9], on[3];
  std::copy(G->A, G->A + 9, An), std::copy(G->o, G->o + 3, on);
  if (!keep_frame) {
    using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    Eigen::Map<const M3> I(mp.inertia);
    const double         tr = I.trace();
    double               off = std::max(std::fabs(I(0, 1)), std::max(std::fabs(I(0, 2)), std::fabs(I(1, 2))));
    Eigen::Matrix3d      E = Eigen::Matrix3d::Identity();
    const bool sorted = I(0, 0) <= I(1, 1) * (1 + 1e-12) && I(1, 1) <= I(2, 2) * (1 + 1e-12);
    if (!(off <= 1e-13 * tr && sorted)) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es{Eigen::Matrix3d(I)};
      E = es.eigenvectors(); // ascending moments: long axis first
      if (E.determinant() < 0) E.col(2) *= -1;
    }
    // Body frame x_b = E^T (x - c): y = A E (x_b - E^T (o - c)).
    Eigen::Map<const M3> Am(G->A);
    M3                   AE = Am * E;
    Eigen::Vector3d      d  = E.transpose() * (Eigen::Vector3d(G->o[0], G->o[1], G->o[2]) - Eigen::Vector3d(mp.centroid[0], mp.centroid[1], mp.centroid[2]));
    for (int k = 0; k < 9; ++k) An[k] = std::fabs(AE.data()[k]) < 1e-15 ? 0.0 : AE.data()[k];
    for (int k = 0; k < 3; ++k) on[k] = d[k];
  }
  PetscCall(SHGeometryCreate(c, An, on, opt.geom, G.get()));
  PetscCall(SHComputeMassProperties(*G, 0, &mp));
  auto t = std::make_shared<ShapeTemplate>();
  t->kind = ShapeKind::Harmonic;
  t->type = SHAPE_SH;
  t->name = opt.name;
  t->volume = t->apparent_volume = mp.volume;
  t->inertia = Eigen::Vector3d(mp.inertia[0], mp.inertia[4], mp.inertia[8]);
  t->bounding_radius = G->rbound;
  t->equivalent_diameter = std::cbrt(6 * mp.volume / M_PI);
  t->surface_area = mp.area;
  PetscCall(SHSurfaceNodes(*G, opt.nodes, mp.area, &t->nodes));
  if (t->nodes.size()) PetscCall(SurfaceNodesCluster(t->nodes, opt.per_cluster));
  t->contact_area = std::accumulate(t->nodes.w.begin(), t->nodes.w.end(), 0.0);
  t->geometry_bytes = G->Bytes();
  t->geometry = G;
  t->sdf = SHTemplateSdf;
  *out = t;
  PetscFunctionReturn(0);
}

// Bad rays on a coarse Gauss grid from centre o.
static int CountBadRays(const SHSource &src, const double o[3], int nq)
{
  std::vector<double> gx, gw;
  GaussLegendre(nq, gx, gw);
  int bad = 0;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < 2 * nq; ++j) {
      const double st = std::sqrt(1 - gx[i] * gx[i]), ph = M_PI * j / nq, u[3] = {st * std::cos(ph), st * std::sin(ph), gx[i]};
      const SHRaySample s = src.ray(o, u);
      if (s.crossings != 1 || !(s.r > 0)) ++bad;
    }
  return bad;
}

PetscErrorCode SHTemplateCreateFromSource(const SHSource &src, const SHTemplateOptions &opt, std::shared_ptr<ShapeTemplate> *t, SHFitReport *rep)
{
  PetscFunctionBegin;
  PetscCheck(src.ray, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "SH source %s has no ray function", src.what.c_str());
  // Star centre: the guess (centroid) first, then points along the axes around it.
  std::vector<std::array<double, 3>> cand;
  cand.push_back({src.centre_guess[0], src.centre_guess[1], src.centre_guess[2]});
  for (double f : {0.05, 0.1, 0.15, 0.2, 0.3})
    for (int a = 0; a < 3; ++a)
      for (int sg : {1, -1}) {
        std::array<double, 3> p = cand[0];
        for (int b = 0; b < 3; ++b) p[b] += sg * f * src.extent * src.frame[3 * b + a];
        cand.push_back(p);
      }
  int    best = -1, bestbad = 1 << 30;
  for (size_t k = 0; k < cand.size(); ++k) {
    const int bad = CountBadRays(src, cand[k].data(), 12);
    if (bad < bestbad) bestbad = bad, best = (int)k;
    if (bad == 0) break;
  }
  PetscCheck(bestbad == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "%s is not star-shaped about its centroid nor about %zu points around it: at best %d of %d rays cross the surface more than once "
             "(or miss it); an SH radius function cannot represent it",
             src.what.c_str(), cand.size() - 1, bestbad, 12 * 24);
  const double *o = cand[best].data();
  // Fit about o in the input frame.
  SHCoeffs    c;
  SHFitReport r0;
  auto        plain = [&](const double u[3]) { return src.ray(o, u); };
  PetscCall(SHFitRadial(plain, opt.degree, opt.nq, &c, &r0));
  std::copy(o, o + 3, r0.centre);
  double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  if (opt.shrink != 1) {
    // Principal frame and equivalent-ellipsoid semi-axes of the input.
    Eigen::Matrix3d E;
    double          ax[3];
    {
      SHGeometry        G;
      SHGeometryOptions go;
      go.bound_ntheta = 16;
      PetscCall(SHGeometryCreate(c, nullptr, o, go, &G));
      SHMassProperties mp;
      PetscCall(SHComputeMassProperties(G, 0, &mp));
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> I(mp.inertia);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>                  es{Eigen::Matrix3d(I)};
      E = es.eigenvectors();
      if (src.have_frame) E = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(src.frame);
      Eigen::Vector3d mom = (E.transpose() * Eigen::Matrix3d(I) * E).diagonal();
      for (int a = 0; a < 3; ++a) ax[a] = std::sqrt(std::max(0.0, 5 * (mom.sum() - 2 * mom[a]) / (2 * mp.volume)));
    }
    const double k = opt.shrink > 0 ? opt.shrink : std::min(1.0, ax[1] / ax[0]);
    PetscCheck(k > 0 && k <= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH shrink factor must lie in (0, 1], got %g", k);
    // y = A (x - o), A = diag(k, 1, 1) E^T shrinks the major axis by k.
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Am = Eigen::Vector3d(k, 1, 1).asDiagonal() * E.transpose();
    Eigen::Matrix3d                              Mi = Am.inverse();
    for (int q = 0; q < 9; ++q) A[q] = Am.data()[q];
    auto shrunk = [&](const double u[3]) {
      Eigen::Vector3d v = Mi * Eigen::Vector3d(u[0], u[1], u[2]);
      const double    lv = v.norm();
      v /= lv;
      const double   vv[3] = {v[0], v[1], v[2]};
      SHRaySample    s = src.ray(o, vv);
      if (s.r > 0) s.r /= lv; // |y| = t |A v|, |A v| = 1 / |M u|
      return s;
    };
    PetscCall(SHFitRadial(shrunk, opt.degree, opt.nq, &c, &r0));
    std::copy(o, o + 3, r0.centre);
  }
  std::copy(A, A + 9, r0.A);
  if (rep) *rep = r0;
  PetscCall(SHTemplateCreate(c, A, o, opt, false, t));
  PetscFunctionReturn(0);
}

PetscErrorCode SHSurfaceMesh(const SHGeometry &G, int level, Mesh *m)
{
  PetscFunctionBegin;
  PetscCheck(level >= 0 && level <= 8, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH surface mesh level %d; valid levels are 0..8", level);
  // Icosahedron, then each triangle split in four with midpoints pushed onto the unit sphere.
  const double        t = (1 + std::sqrt(5.0)) / 2;
  std::vector<double> u = {-1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1};
  std::vector<std::uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                                  3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  auto normalise = [&](size_t i) {
    const double l = std::sqrt(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] + u[3 * i + 2] * u[3 * i + 2]);
    for (int a = 0; a < 3; ++a) u[3 * i + a] /= l;
  };
  for (size_t i = 0; i < u.size() / 3; ++i) normalise(i);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto       it  = mid.find(key);
      if (it != mid.end()) return it->second;
      const std::uint32_t id = (std::uint32_t)(u.size() / 3);
      for (int c = 0; c < 3; ++c) u.push_back(0.5 * (u[3 * a + c] + u[3 * b + c]));
      normalise(id);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::uint32_t> g;
    for (size_t k = 0; k < f.size() / 3; ++k) {
      const std::uint32_t a = f[3 * k], b = f[3 * k + 1], c = f[3 * k + 2], ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f.swap(g);
  }
  m->x.resize(u.size());
  for (size_t i = 0; i < u.size() / 3; ++i) {
    double x[3], nrm[3];
    SHSurfacePoint(G, &u[3 * i], x, nrm);
    for (int a = 0; a < 3; ++a) m->x[3 * i + a] = x[a];
  }
  m->tri = f;
  if (MeshVolume(*m) < 0) // a mirroring map (det A < 0) turns the triangles inside out
    for (size_t k = 0; k < m->nt(); ++k) std::swap(m->tri[3 * k + 1], m->tri[3 * k + 2]);
  PetscFunctionReturn(0);
}

double SHMinRadius(const SHGeometry &G, int ndir)
{
  std::vector<double> x, y, z;
  SphereDirections(ndir, x, y, z);
  double rmin = 1e300;
  for (int i = 0; i < ndir; ++i) {
    const double u[3] = {x[i], y[i], z[i]};
    double       gR[3];
    rmin = std::min(rmin, SHRadialExact(G, u, gR));
  }
  return rmin;
}

} // namespace reef
