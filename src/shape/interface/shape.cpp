// Shape registry, creation, viewing, node clustering and the shape library.
#include <reef/shape.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace reef {

static Registry ShapeList;

PetscErrorCode ShapeRegister(const char name[], ShapeCreateFn create)
{
  PetscFunctionBegin;
  PetscCall(ShapeList.Add(name, (void (*)(void))create));
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeCreate(MPI_Comm comm, const char prefix[], std::unique_ptr<Shape> *shape)
{
  return ShapeCreateFromType(comm, prefix, SHAPE_SPHERE, shape);
}

PetscErrorCode ShapeCreateFromType(MPI_Comm comm, const char prefix[], const char type[], std::unique_ptr<Shape> *shape)
{ return ObjectCreate(comm, prefix, "-shape_type", type, "Particle shape", ShapeList, shape); }

PetscErrorCode ShapeCreateType(MPI_Comm comm, const char prefix[], const char deftype[], std::unique_ptr<Shape> *shape)
{ return ObjectCreateType(comm, prefix, "-shape_type", deftype, "Particle shape", ShapeList, shape); }

PetscErrorCode ShapeSetFromOptions(Shape &shape)
{ return ObjectSetFromOptions(shape, "Particle shape"); }

PetscErrorCode Shape::View(PetscViewer viewer) const
{
  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(viewer, "Shape %s (prefix \"%s\")\n", type_.c_str(), prefix_.c_str()));
  if (template_) {
    const ShapeTemplate &t = *template_;
    PetscCall(PetscViewerASCIIPushTab(viewer));
    PetscCall(PetscViewerASCIIPrintf(viewer, "volume %g m^3 (apparent %g), equivalent diameter %g m, bounding radius %g m\n", t.volume, t.apparent_volume,
                                     t.equivalent_diameter, t.bounding_radius));
    PetscCall(PetscViewerASCIIPrintf(viewer, "principal inertia per unit density %g %g %g m^5; surface area %g m^2\n", t.inertia[0], t.inertia[1], t.inertia[2],
                                     t.surface_area));
    PetscCall(PetscViewerASCIIPrintf(viewer, "surface nodes %" PetscInt_FMT " in %zu clusters, carrying %g m^2; geometry memory %zu bytes\n", t.nodes.size(),
                                     t.nodes.clusters.size(), t.contact_area, t.geometry_bytes));
    PetscCall(PetscViewerASCIIPopTab(viewer));
  }
  PetscFunctionReturn(0);
}

// Recursive bisection along the widest extent; each leaf becomes one cluster.
static void Bisect(SurfaceNodes &nd, std::vector<PetscInt> &idx, PetscInt b, PetscInt e, PetscInt per, std::vector<std::pair<PetscInt, PetscInt>> &leaves)
{
  if (e - b <= per) {
    leaves.emplace_back(b, e);
    return;
  }
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (PetscInt k = b; k < e; ++k) {
    const double p[3] = {nd.x[idx[k]], nd.y[idx[k]], nd.z[idx[k]]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  int ax = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[ax] - lo[ax]) ax = a;
  const std::vector<double> &c = ax == 0 ? nd.x : ax == 1 ? nd.y : nd.z;
  const PetscInt m = b + (e - b) / 2;
  std::nth_element(idx.begin() + b, idx.begin() + m, idx.begin() + e, [&](PetscInt i, PetscInt j) { return c[i] < c[j]; });
  Bisect(nd, idx, b, m, per, leaves);
  Bisect(nd, idx, m, e, per, leaves);
}

PetscErrorCode SurfaceNodesCluster(SurfaceNodes &nd, PetscInt per)
{
  PetscFunctionBegin;
  const PetscInt n = nd.size();
  PetscCheck(per > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Nodes per cluster must be positive, got %" PetscInt_FMT, per);
  PetscCheck(nd.y.size() == (size_t)n && nd.z.size() == (size_t)n && nd.w.size() == (size_t)n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "Node arrays differ in length");
  std::vector<PetscInt> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<std::pair<PetscInt, PetscInt>> leaves;
  if (n) Bisect(nd, idx, 0, n, per, leaves);
  SurfaceNodes out;
  out.x.resize(n), out.y.resize(n), out.z.resize(n), out.w.resize(n);
  for (PetscInt k = 0; k < n; ++k) out.x[k] = nd.x[idx[k]], out.y[k] = nd.y[idx[k]], out.z[k] = nd.z[idx[k]], out.w[k] = nd.w[idx[k]];
  for (auto [b, e] : leaves) {
    NodeCluster c;
    c.begin = b, c.end = e;
    for (PetscInt k = b; k < e; ++k) c.c[0] += out.x[k], c.c[1] += out.y[k], c.c[2] += out.z[k];
    for (int a = 0; a < 3; ++a) c.c[a] /= (double)(e - b);
    for (PetscInt k = b; k < e; ++k) c.r = std::max(c.r, std::hypot(out.x[k] - c.c[0], out.y[k] - c.c[1], out.z[k] - c.c[2]));
    c.r *= 1 + 1e-12; // round-off must not cull a node on the bound
    out.clusters.push_back(c);
  }
  for (const NodeCluster &cl : out.clusters) out.rho = std::max(out.rho, std::sqrt(cl.c[0] * cl.c[0] + cl.c[1] * cl.c[1] + cl.c[2] * cl.c[2]) + cl.r);
  out.xyzw.resize(4 * (size_t)n);
  for (PetscInt k = 0; k < n; ++k) out.xyzw[4 * k] = out.x[k], out.xyzw[4 * k + 1] = out.y[k], out.xyzw[4 * k + 2] = out.z[k], out.xyzw[4 * k + 3] = out.w[k];
  nd = std::move(out);
  PetscFunctionReturn(0);
}

void SphereDirections(PetscInt n, std::vector<double> &x, std::vector<double> &y, std::vector<double> &z)
{
  const double ga = M_PI * (3.0 - std::sqrt(5.0)); // golden angle
  x.resize(n), y.resize(n), z.resize(n);
  for (PetscInt i = 0; i < n; ++i) {
    const double zz = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - zz * zz)), ph = ga * i;
    x[i] = r * std::cos(ph), y[i] = r * std::sin(ph), z[i] = zz;
  }
}

// Nodes within eps of the supporting plane of direction u: their area, and
// their weighted centroid and covariance (for the plane fit).
static double SupportBand(const SurfaceNodes &nd, const Eigen::Vector3d &u, double eps, Eigen::Matrix3d *cov)
{
  double h = -PETSC_MAX_REAL;
  for (PetscInt i = 0; i < nd.size(); ++i) h = std::max(h, u[0] * nd.x[i] + u[1] * nd.y[i] + u[2] * nd.z[i]);
  double          a = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (PetscInt i = 0; i < nd.size(); ++i) {
    const Eigen::Vector3d x(nd.x[i], nd.y[i], nd.z[i]);
    if (u.dot(x) < h - eps) continue;
    a += nd.w[i], m += nd.w[i] * x, S += nd.w[i] * x * x.transpose();
  }
  if (cov && a > 0) *cov = S / a - (m / a) * (m / a).transpose();
  return a;
}

double SurfaceNodesFlattestPatch(const SurfaceNodes &nd, double eps, double dir[3], double *spread)
{
  if (nd.size() == 0 || !(eps > 0)) return 0;
  // Start from a spread of directions and fit the plane of the band around the
  // support point, narrowing it, so that a face is found however it is oriented.
  std::vector<double> dx, dy, dz;
  SphereDirections(128, dx, dy, dz);
  double          best = 0;
  Eigen::Vector3d bu(0, 0, 1);
  for (size_t k = 0; k < dx.size(); ++k) {
    Eigen::Vector3d u(dx[k], dy[k], dz[k]);
    for (const double f : {50.0, 10.0, 2.0}) {
      Eigen::Matrix3d C;
      if (SupportBand(nd, u, f * eps, &C) <= 0) break;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      Eigen::Vector3d n = es.eigenvectors().col(0); // smallest spread: the patch normal
      if (n.dot(u) < 0) n = -n;
      if (n.dot(u) < 0.5) break; // not a patch facing u (an edge or a corner)
      u = n;
    }
    const double a = SupportBand(nd, u, eps, nullptr);
    if (a > best) best = a, bu = u;
  }
  if (dir) dir[0] = bu[0], dir[1] = bu[1], dir[2] = bu[2];
  if (spread) { // the patch's largest in-plane second moment about its centre
    Eigen::Matrix3d C;
    *spread = SupportBand(nd, bu, eps, &C) > 0 ? Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().maxCoeff() : 0;
  }
  return best;
}

PetscInt ShapeLibrary::Draw(double u) const
{
  if (templates_.size() <= 1) return 0;
  const double target = u * cumulative_.back();
  const auto   it     = std::upper_bound(cumulative_.begin(), cumulative_.end(), target);
  return std::min<PetscInt>((PetscInt)(it - cumulative_.begin()), Size() - 1);
}

double ShapeLibrary::MaxBoundingRadius() const
{
  double r = 0;
  for (auto &t : templates_) r = std::max(r, t->bounding_radius);
  return r;
}

} // namespace reef
