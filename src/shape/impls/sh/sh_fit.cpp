// Fitting SH coefficients: projection of a sampled radial function (rays from
// a star centre against a mesh, an SDF or an analytic surface) and weighted
// least squares from surface points, with detection of non-star-shaped input.
#include "shimpl.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace reef {

PetscErrorCode SHFitRadial(const SHRadialFn &rfun, int N, int nq, SHCoeffs *c, SHFitReport *rep)
{
  PetscFunctionBegin;
  PetscCheck(N >= 0 && N <= 200, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH degree must lie in [0, 200], got %d", N);
  if (nq <= 0) nq = std::max(64, 2 * N + 4);
  PetscCheck(nq > N, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH fit needs more than %d Gauss points in theta for degree %d, got %d", N, N, nq);
  const int           np = 2 * nq;
  std::vector<double> gx, gw, r((size_t)nq * np), P((N + 1) * (N + 2) / 2), cm(N + 1), sm(N + 1);
  PetscCallCXX(GaussLegendre(nq, gx, gw));
  SHFitReport rp;
  rp.rays = nq * np;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < np; ++j) {
      const double st = std::sqrt(1 - gx[i] * gx[i]), ph = 2 * M_PI * j / np, u[3] = {st * std::cos(ph), st * std::sin(ph), gx[i]};
      const SHRaySample s = rfun(u);
      if (s.crossings != 1 || !(s.r > 0)) {
        if (!rp.bad_rays) std::copy(u, u + 3, rp.worst_dir);
        rp.bad_rays++;
      }
      r[(size_t)i * np + j] = s.r;
    }
  if (rep) *rep = rp;
  PetscCheck(rp.bad_rays == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Surface is not star-shaped about the chosen centre: %d of %d rays cross it more than once or not at all (first along %.3f %.3f %.3f); "
             "an SH radius function cannot represent it",
             rp.bad_rays, rp.rays, rp.worst_dir[0], rp.worst_dir[1], rp.worst_dir[2]);
  c->degree = N;
  PetscCallCXX(c->a.assign(SHCount(N), 0.0));
  for (int i = 0; i < nq; ++i) {
    std::fill(cm.begin(), cm.end(), 0.0), std::fill(sm.begin(), sm.end(), 0.0);
    for (int j = 0; j < np; ++j) {
      const double ph = 2 * M_PI * j / np, v = r[(size_t)i * np + j] * 2 * M_PI / np;
      for (int m = 0; m <= N; ++m) cm[m] += v * std::cos(m * ph), sm[m] += v * std::sin(m * ph);
    }
    SHLegendre(N, gx[i], P.data());
    for (int n = 0; n <= N; ++n)
      for (int m = 0; m <= n; ++m) {
        const double pw = gw[i] * P[n * (n + 1) / 2 + m] / SHNorm2(m);
        c->a[SHIndex(n, m)] += pw * cm[m];
        if (m > 0) c->a[SHIndex(n, -m)] += pw * sm[m];
      }
  }
  if (rep) {
    // Residuals at the samples.
    SHGeometry       G;
    SHGeometryOptions go;
    go.bound_ntheta = 16;
    PetscCall(SHGeometryCreate(*c, nullptr, nullptr, go, &G));
    double s2 = 0, mx = 0;
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < np; ++j) {
        const double st = std::sqrt(1 - gx[i] * gx[i]), ph = 2 * M_PI * j / np, u[3] = {st * std::cos(ph), st * std::sin(ph), gx[i]};
        double       gR[3];
        const double e = SHRadialExact(G, u, gR) - r[(size_t)i * np + j];
        s2 += gw[i] * (2 * M_PI / np) * e * e, mx = std::max(mx, std::fabs(e));
      }
    rep->rms_residual = std::sqrt(s2 / (4 * M_PI)), rep->max_residual = mx;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SHFitPoints(const std::vector<double> &xyz, const double o[3], int N, SHCoeffs *c, SHFitReport *rep)
{
  PetscFunctionBegin;
  const size_t n = xyz.size() / 3;
  const int    K = SHCount(N);
  PetscCheck(N >= 0 && N <= 60, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "SH point fit degree must lie in [0, 60], got %d", N);
  PetscCheck(n >= (size_t)(2 * K), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "SH point fit of degree %d needs at least %d points, got %zu", N, 2 * K, n);
  std::vector<double> u(3 * n), rho(n);
  double              r2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double y[3] = {xyz[3 * i] - o[0], xyz[3 * i + 1] - o[1], xyz[3 * i + 2] - o[2]}, ry = Norm3(y);
    PetscCheck(ry > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Surface point %zu coincides with the SH centre", i);
    rho[i] = ry, r2 += ry * ry;
    for (int a = 0; a < 3; ++a) u[3 * i + a] = y[a] / ry;
  }
  // Angular bins of about equal solid angle (rings in cos(theta)), ~20 points each.
  const int nb_target = std::max(8, (int)(n / 20));
  const int nrings = std::max(2, (int)std::lround(std::sqrt((double)nb_target)));
  std::vector<int> ring_off(nrings + 1, 0), ring_n(nrings);
  for (int k = 0; k < nrings; ++k) { // equal-area rings in z, equal sectors: every bin has solid angle 4 pi / nbins
    ring_n[k]       = std::max(1, nb_target / nrings);
    ring_off[k + 1] = ring_off[k] + ring_n[k];
  }
  const int                     nbins = ring_off[nrings];
  std::vector<std::vector<int>> bins(nbins);
  std::vector<int>              bin_of(n);
  for (size_t i = 0; i < n; ++i) {
    const double z = u[3 * i + 2];
    int          k = std::min(nrings - 1, std::max(0, (int)((z + 1) / 2 * nrings)));
    double       ph = std::atan2(u[3 * i + 1], u[3 * i]);
    if (ph < 0) ph += 2 * M_PI;
    const int s = std::min(ring_n[k] - 1, (int)(ph / (2 * M_PI) * ring_n[k]));
    bin_of[i] = ring_off[k] + s;
    bins[bin_of[i]].push_back((int)i);
  }
  // Layers: within a bin the radii of a single sheet are dense; a gap much wider
  // than the point spacing means a ray meets the surface more than once.
  const double h = std::sqrt(4 * M_PI * (r2 / n) / n);
  SHFitReport  rp;
  rp.rays = nbins;
  std::copy(o, o + 3, rp.centre);
  for (int b = 0; b < nbins; ++b) {
    std::vector<double> rr;
    for (int i : bins[b]) rr.push_back(rho[i]);
    std::sort(rr.begin(), rr.end());
    for (size_t k = 1; k < rr.size(); ++k)
      if (rr[k] - rr[k - 1] > 4 * h) {
        if (!rp.bad_rays) std::copy(&u[3 * bins[b][0]], &u[3 * bins[b][0]] + 3, rp.worst_dir);
        rp.bad_rays++;
        break;
      }
  }
  if (rep) *rep = rp;
  PetscCheck(rp.bad_rays == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "Surface points are not star-shaped about (%g, %g, %g): in %d of %d direction bins they lie on several layers (first near %.3f %.3f %.3f), "
             "gap > 4 x point spacing %g",
             o[0], o[1], o[2], rp.bad_rays, nbins, rp.worst_dir[0], rp.worst_dir[1], rp.worst_dir[2], h);
  // Solid-angle weights: each point carries its bin's solid angle shared with the bin's other points.
  std::vector<double> w(n);
  for (int k = 0; k < nrings; ++k)
    for (int s = 0; s < ring_n[k]; ++s) {
      const int b = ring_off[k] + s;
      for (int i : bins[b]) w[i] = (4 * M_PI / nrings / ring_n[k]) / bins[b].size();
    }
  Eigen::MatrixXd     B(n, K);
  Eigen::VectorXd     rhs(n);
  std::vector<double> Y(K);
  for (size_t i = 0; i < n; ++i) {
    SHBasis(N, &u[3 * i], Y.data());
    const double sw = std::sqrt(w[i]);
    for (int k = 0; k < K; ++k) B(i, k) = sw * Y[k];
    rhs[i] = sw * rho[i];
  }
  Eigen::MatrixXd Gm = B.transpose() * B;
  Eigen::VectorXd bb = B.transpose() * rhs;
  const double    ridge = 1e-12 * Gm.diagonal().maxCoeff();
  Gm.diagonal().array() += ridge;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(Gm);
  PetscCheck(ldlt.info() == Eigen::Success, PETSC_COMM_SELF, PETSC_ERR_LIB, "SH point fit: normal equations could not be factored");
  Eigen::VectorXd a = ldlt.solve(bb);
  c->degree = N;
  PetscCallCXX(c->a.assign(a.data(), a.data() + K));
  if (rep) {
    Eigen::VectorXd res = (B * a - rhs);
    double          s2 = 0, mx = 0;
    for (size_t i = 0; i < n; ++i) {
      const double e = res[i] / std::sqrt(w[i]);
      s2 += w[i] * e * e, mx = std::max(mx, std::fabs(e));
    }
    rep->rms_residual = std::sqrt(s2 / (4 * M_PI)), rep->max_residual = mx;
  }
  PetscFunctionReturn(0);
}

// ---------------------------------------------------------------- triangle meshes

PetscErrorCode TriMeshRead(const std::string &path, Mesh *m)
{
  PetscFunctionBegin;
  PetscCall(MeshRead(path, "-shape_sh_file", m));
  PetscCall(MeshCheckClosed(*m, path, "-shape_sh_file"));
  PetscFunctionReturn(0);
}

void TriMeshMassProperties(const Mesh &m, SHMassProperties *mp)
{
  // Signed tetrahedra from the origin (exact for closed, consistently oriented meshes).
  double V = 0, s1[3] = {0, 0, 0}, s2[9] = {0}, A = 0;
  for (size_t t = 0; t < m.nt(); ++t) {
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    const double  cr[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
    const double  dv = (a[0] * cr[0] + a[1] * cr[1] + a[2] * cr[2]) / 6;
    const double  e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double  n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    A += 0.5 * Norm3(n);
    V += dv;
    for (int i = 0; i < 3; ++i) {
      s1[i] += dv * (a[i] + b[i] + c[i]) / 4;
      for (int j = 0; j < 3; ++j) // second moment of the tetrahedron (0, a, b, c)
        s2[3 * i + j] += dv / 20 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + (a[i] + b[i] + c[i]) * (a[j] + b[j] + c[j]));
    }
  }
  if (V < 0) { // inward orientation
    V = -V;
    for (auto &x : s1) x = -x;
    for (auto &x : s2) x = -x;
  }
  mp->volume = V, mp->area = A;
  for (int i = 0; i < 3; ++i) mp->centroid[i] = s1[i] / V;
  double J[9], tr = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J[3 * i + j] = s2[3 * i + j] - V * mp->centroid[i] * mp->centroid[j];
  tr = J[0] + J[4] + J[8];
  for (int i = 0; i < 9; ++i) mp->inertia[i] = (i % 4 == 0 ? tr : 0) - J[i];
}

SHRaySample TriMeshRay(const Mesh &m, const double o[3], const double u[3])
{
  // Moller-Trumbore against every triangle; exits and entries counted apart,
  // hits closer than a tolerance merged (rays through shared edges and vertices).
  std::vector<std::pair<double, int>> hits;
  for (size_t t = 0; t < m.nt(); ++t) {
    const double *a = &m.x[3 * (size_t)m.tri[3 * t]], *b = &m.x[3 * (size_t)m.tri[3 * t + 1]], *c = &m.x[3 * (size_t)m.tri[3 * t + 2]];
    const double  e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double  pv[3] = {u[1] * e2[2] - u[2] * e2[1], u[2] * e2[0] - u[0] * e2[2], u[0] * e2[1] - u[1] * e2[0]};
    const double  det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (det == 0) continue;
    const double tv[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    const double bu = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
    if (bu < -1e-12 || bu > 1 + 1e-12) continue;
    const double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
    const double bv = (u[0] * qv[0] + u[1] * qv[1] + u[2] * qv[2]) / det;
    if (bv < -1e-12 || bu + bv > 1 + 1e-12) continue;
    const double tt = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
    if (tt <= 0) continue;
    hits.emplace_back(tt, det > 0 ? -1 : 1); // sign of n . u with n = e1 x e2: det = -(n . u)
  }
  std::sort(hits.begin(), hits.end());
  SHRaySample s{-1, 0};
  double      last = -1;
  int         lastsgn = 0;
  for (auto &h : hits) {
    if (lastsgn == h.second && h.first - last < 1e-9 * std::max(1.0, h.first)) continue;
    s.crossings++, s.r = h.first, last = h.first, lastsgn = h.second;
  }
  return s;
}

SHRaySample SdfRay(const std::function<double(const double[3])> &phi, const double o[3], const double u[3], double rmax, double h)
{
  SHRaySample s{-1, 0};
  auto        at = [&](double t) {
    const double p[3] = {o[0] + t * u[0], o[1] + t * u[1], o[2] + t * u[2]};
    return phi(p);
  };
  double t0 = 0, f0 = at(0);
  if (!(f0 > 0)) return s; // the centre is not inside
  while (t0 < rmax) {
    const double t1 = std::min(rmax, t0 + std::max(0.9 * std::fabs(f0), h)), f1 = at(t1);
    if ((f0 > 0) != (f1 > 0)) {
      double a = t0, b = t1, fa = f0;
      for (int it = 0; it < 60 && b - a > 1e-14 * b; ++it) {
        const double mth = 0.5 * (a + b), fm = at(mth);
        if ((fm > 0) == (fa > 0)) a = mth, fa = fm;
        else b = mth;
      }
      s.crossings++;
      if (f0 > 0) s.r = 0.5 * (a + b);
    }
    t0 = t1, f0 = f1;
    if (t1 >= rmax) break;
  }
  if (f0 > 0) s.crossings = -1; // still inside at rmax: the bound was too small
  return s;
}

} // namespace reef
