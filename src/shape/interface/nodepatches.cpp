// Node patches: each node's osculating sphere, fitted to its template's SDF,
// and the neighbours of its partition-of-unity weight (reef/private/patches.hpp).
#include <reef/private/patches.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace reef {

namespace {
// Support radius of a node's weight, in node spacings (sqrt of the node's area):
// every point of the surface lies in the support of ~8 nodes.
constexpr double PATCH_SUPPORT = 1.6;
// A node whose fitted radius exceeds this many bounding radii is flat: a point.
constexpr double PATCH_FLAT = 4.0;
// Largest departure of the fitted sphere from the SDF near the surface, in grain
// sizes (4 nm on a 4 mm grain). A patch is evaluated at its sphere's deepest
// point, up to a support radius from its node: where neighbouring spheres differ
// (an ellipsoid: by ~(k1 - k2) h^2 / 4, microns) a patch would be microns deep
// while the grain rests a tenth of a micron deep, and carry a force many times
// the true one. Only surfaces that are spheres to well within the resting depth
// (a sphere's grid, an SH fit of a sphere) get patches.
constexpr double PATCH_TOLERANCE = 1e-6;

// Samples of the SDF around p within radius r: the template's exact lattice (an LS
// grid's nodes, free of the interpolation's error), else a lattice of spacing r/2.
void Samples(const ShapeTemplate &t, const double p[3], double r, std::vector<Eigen::Vector4d> &s)
{
  s.clear();
  double h = 0.5 * r, o[3] = {p[0], p[1], p[2]};
  int    lo[3], hi[3];
  if (t.sdf_lattice_h > 0) {
    h = t.sdf_lattice_h;
    for (int a = 0; a < 3; ++a) {
      o[a]  = t.sdf_lattice_origin[a];
      lo[a] = std::max(0, (int)std::ceil((p[a] - r - o[a]) / h));
      hi[a] = std::min(t.sdf_lattice_n[a] - 1, (int)std::floor((p[a] + r - o[a]) / h));
    }
  } else
    for (int a = 0; a < 3; ++a) lo[a] = -2, hi[a] = 2;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const double q[3] = {o[0] + i * h, o[1] + j * h, o[2] + k * h};
        const double d2   = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
        if (d2 > r * r) continue;
        s.emplace_back(q[0], q[1], q[2], t.sdf(t, q, nullptr));
      }
}
} // namespace

PetscErrorCode NodePatchesBuild(const ShapeTemplate &t, NodePatches *P)
{
  PetscFunctionBegin;
  const SurfaceNodes &nd = t.nodes;
  const PetscInt      N  = nd.size();
  PetscCheck(t.sdf, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Node patches of shape %s: the template has no SDF", t.name.c_str());
  P->cx.assign(N, 0), P->cy.assign(N, 0), P->cz.assign(N, 0), P->kappa.assign(N, 0), P->h2inv.assign(N, 0);
  std::vector<double> h(N);
  double              hmax = 0;
  for (PetscInt i = 0; i < N; ++i) h[i] = PATCH_SUPPORT * std::sqrt(nd.w[i]), hmax = std::max(hmax, h[i]), P->h2inv[i] = 1 / (h[i] * h[i]);
  const double cell = t.sdf_lattice_h;
  // Osculating sphere of node i: least squares over the samples of
  // (R - Phi)^2 = |x - c|^2, linear in (c, R, R^2 - |c|^2), exact on a sphere's SDF
  // (R < 0 on a concave surface). Coordinates relative to the node.
  std::vector<Eigen::Vector4d> s;
  double                       res2 = 0, margin = 0;
  PetscInt                     npatch = 0;
  // A probe of 32 nodes spread over the surface first: a template none of whose
  // probes is a sphere (most grains) is not fitted further, so a large library of
  // irregular grains costs 32 fits per template.
  const PetscInt       stride = std::max<PetscInt>(1, N / 32);
  std::vector<PetscInt> order;
  for (PetscInt i = 0; i < N; i += stride) order.push_back(i);
  std::vector<char> probed(N, 0);
  for (PetscInt i : order) probed[i] = 1;
  for (size_t o = 0; o < (size_t)N + order.size(); ++o) {
    PetscInt i;
    if (o < order.size()) i = order[o];
    else {
      if (o == order.size() && npatch == 0) break;
      i = (PetscInt)(o - order.size());
      if (probed[i]) continue;
    }
    const double p[3] = {nd.x[i], nd.y[i], nd.z[i]};
    const double r    = std::max(h[i], 2.5 * cell);
    Samples(t, p, r, s);
    if (s.size() < 10) continue;
    Eigen::MatrixXd A(s.size(), 5);
    Eigen::VectorXd b(s.size());
    for (size_t k = 0; k < s.size(); ++k) {
      const double x = s[k][0] - p[0], y = s[k][1] - p[1], z = s[k][2] - p[2], phi = s[k][3];
      const double d2 = (x * x + y * y + z * z) / (r * r), wt = (1 - d2) * (1 - d2) + 1e-3;
      A.row(k) << 2 * x * wt, 2 * y * wt, 2 * z * wt, -2 * phi * wt, wt;
      b[k] = (x * x + y * y + z * z - phi * phi) * wt;
    }
    const Eigen::VectorXd u = A.colPivHouseholderQr().solve(b);
    const double          R = u[3];
    if (!(R > 1e-6 * t.bounding_radius) || !(R < PATCH_FLAT * t.bounding_radius) || !std::isfinite(u.squaredNorm())) continue;
    const double c[3] = {u[0], u[1], u[2]}, cn = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    double       rs = 0, ws = 0, emax = 0;
    for (size_t k = 0; k < s.size(); ++k) {
      const double x = s[k][0] - p[0] - c[0], y = s[k][1] - p[1] - c[1], z = s[k][2] - p[2] - c[2];
      const double d2 = ((s[k][0] - p[0]) * (s[k][0] - p[0]) + (s[k][1] - p[1]) * (s[k][1] - p[1]) + (s[k][2] - p[2]) * (s[k][2] - p[2])) / (r * r), wt = (1 - d2) * (1 - d2);
      const double e = R - std::sqrt(x * x + y * y + z * z) - s[k][3];
      if (std::fabs(s[k][3]) > std::max(cell, 0.5 * r)) continue; // the surface's neighbourhood only
      rs += wt * e * e, ws += wt, emax = std::max(emax, std::fabs(e));
    }
    // A sphere that departs from the surface near the node (a face, an edge, a corner,
    // an ellipsoid's anisotropy) leaves the node a point.
    if (!(ws > 0) || !(emax <= PATCH_TOLERANCE * t.equivalent_diameter)) continue;
    double g[3];
    t.sdf(t, p, g); // grad Phi points inwards: the centre must lie behind the node
    if (!(c[0] * g[0] + c[1] * g[1] + c[2] * g[2] > 0)) continue;
    P->cx[i] = p[0] + c[0], P->cy[i] = p[1] + c[1], P->cz[i] = p[2] + c[2], P->kappa[i] = 1 / R;
    // |q - x_i| < h_i on the sphere gives delta_i - d_i <= h_i^2 / (2 R) + |eps|, eps = |x_i - c| - R.
    const double eps = cn - R;
    margin           = std::max(margin, h[i] * h[i] / (2 * R) + std::fabs(eps) + 1e-9 * t.bounding_radius);
    res2 += rs / ws, ++npatch;
  }
  P->margin = margin, P->npatch = npatch, P->rms_fit = npatch ? std::sqrt(res2 / npatch) : 0;
  if (npatch == N && N > 0) {
    double c[3] = {0, 0, 0}, R = 0;
    for (PetscInt i = 0; i < N; ++i) c[0] += P->cx[i] / N, c[1] += P->cy[i] / N, c[2] += P->cz[i] / N, R += 1 / (P->kappa[i] * N);
    bool one = true;
    for (PetscInt i = 0; i < N && one; ++i)
      one = std::fabs(P->cx[i] - c[0]) < 1e-9 * R && std::fabs(P->cy[i] - c[1]) < 1e-9 * R && std::fabs(P->cz[i] - c[2]) < 1e-9 * R && std::fabs(1 / P->kappa[i] - R) < 1e-9 * R;
    P->whole_sphere = one, P->sphere_R = R;
    for (int a = 0; a < 3; ++a) P->sphere_c[a] = c[a];
  }
  // Neighbours through a hash of cells of size 2 hmax.
  const double                                 cs = 2 * hmax;
  std::unordered_map<long long, std::vector<PetscInt>> cells;
  auto key = [&](long long a, long long b, long long c) { return (a * 73856093LL) ^ (b * 19349663LL) ^ (c * 83492791LL); };
  auto idx = [&](double v) { return (long long)std::floor(v / cs); };
  for (PetscInt i = 0; i < N; ++i) cells[key(idx(nd.x[i]), idx(nd.y[i]), idx(nd.z[i]))].push_back(i);
  P->off.assign(N + 1, 0), P->nbr.clear();
  for (PetscInt i = 0; i < N; ++i) {
    const long long a = idx(nd.x[i]), b = idx(nd.y[i]), c = idx(nd.z[i]);
    std::vector<PetscInt> mine;
    for (long long da = -1; da <= 1; ++da)
      for (long long db = -1; db <= 1; ++db)
        for (long long dc = -1; dc <= 1; ++dc) {
          auto it = cells.find(key(a + da, b + db, c + dc));
          if (it == cells.end()) continue;
          for (PetscInt j : it->second) {
            if (j == i) continue;
            const double dx = nd.x[i] - nd.x[j], dy = nd.y[i] - nd.y[j], dz = nd.z[i] - nd.z[j], hr = h[i] + h[j];
            if (dx * dx + dy * dy + dz * dz < hr * hr) mine.push_back(j);
          }
        }
    std::sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end()); // hash collisions may list a cell twice
    P->nbr.insert(P->nbr.end(), mine.begin(), mine.end());
    P->off[i + 1] = (PetscInt)P->nbr.size();
  }
  PetscFunctionReturn(0);
}

} // namespace reef
