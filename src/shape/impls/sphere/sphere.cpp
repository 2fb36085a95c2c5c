// Shape "sphere": analytic SDF Phi = R - |x| and Fibonacci surface nodes.
#include <reef/private/narrowphase.hpp>
#include <reef/shape.hpp>
#include <reef/shapelib.hpp>

#include <cmath>

namespace reef {
namespace {

class ShapeSphere : public Shape {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Sphere options");
    PetscCall(PetscOptionsReal("-shape_sphere_radius", "Radius (m)", "ShapeSphere", radius_, &radius_, NULL));
    PetscCall(PetscOptionsInt("-shape_sphere_nodes", "Surface nodes for the SDF contact path", "ShapeSphere", nodes_, &nodes_, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(radius_ > 0 && std::isfinite(radius_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sphere_radius must be a positive length in m, got %g", prefix_.c_str(), radius_);
    PetscCheck(nodes_ >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sphere_nodes must be >= 0, got %" PetscInt_FMT, prefix_.c_str(), nodes_);
    PetscCall(SphereTemplateCreate(radius_, nodes_, &template_));
    PetscFunctionReturn(0);
  }

  void SetRadius(double r) { radius_ = r; }

private:
  double   radius_ = 0.005;
  PetscInt nodes_  = 1000;
};

double SphereSdf(const ShapeTemplate &t, const double p[3], double g[3])
{
  double gg[3];
  const double v = SphereEval(t).Sdf(p, gg);
  if (g) g[0] = gg[0], g[1] = gg[1], g[2] = gg[2];
  return v;
}

// Two spheres: their one exact record (SpherePairRecord).
void SphereExactPair(const ShapeTemplate &ta, const double xa[3], const ShapeTemplate &tb, const double xb[3], Intrusions &rec)
{
  SpherePairRecord(xa, ta.bounding_radius, xb, tb.bounding_radius, rec);
}

// A sphere at height h above a plane: overlap R - h, the point midway through it.
void SphereExactPlane(const ShapeTemplate &t, const double x[3], const double n[3], double h, Intrusions &rec)
{
  const double delta = t.bounding_radius - h;
  if (!(delta > 0)) return;
  const double s     = t.bounding_radius - 0.5 * delta;
  const double pt[3] = {x[0] - s * n[0], x[1] - s * n[1], x[2] - s * n[2]};
  rec.push(0, delta, n, pt, 1.0);
}

} // namespace

ShapeKindOps SphereKindOps()
{
  ShapeKindOps ops;
  ops.kernel      = IntrudeKernel<SphereEval>; // the node path (-contact_sphere_analytic 0)
  ops.isotropic   = true;
  ops.exact_pair  = SphereExactPair;
  ops.exact_plane = SphereExactPlane;
  ops.fused       = true;
  return ops;
}

PetscErrorCode SphereTemplateCreate(double R, PetscInt nodes, std::shared_ptr<ShapeTemplate> *out)
{
  PetscFunctionBegin;
  auto t = std::make_shared<ShapeTemplate>();
  t->kind = ShapeKind::Sphere;
  t->type = SHAPE_SPHERE;
  t->name = "sphere";
  t->volume = t->apparent_volume = 4.0 / 3.0 * M_PI * R * R * R;
  const double I = 0.4 * t->volume * R * R; // per unit density
  t->inertia = Eigen::Vector3d(I, I, I);
  t->bounding_radius = R;
  t->equivalent_diameter = 2 * R;
  t->surface_area = t->contact_area = 4 * M_PI * R * R;
  t->geometry = std::make_shared<SphereGeometry>(SphereGeometry{R});
  t->geometry_bytes = sizeof(SphereGeometry);
  t->sdf = SphereSdf;
  SurfaceNodes &nd = t->nodes;
  SphereDirections(nodes, nd.x, nd.y, nd.z);
  nd.w.assign(nodes, nodes ? t->surface_area / nodes : 0.0);
  for (PetscInt i = 0; i < nodes; ++i) nd.x[i] *= R, nd.y[i] *= R, nd.z[i] *= R;
  PetscCall(SurfaceNodesCluster(nd, 32));
  *out = t;
  PetscFunctionReturn(0);
}

void ShapeSphereSetRadius(Shape &s, double radius)
{
  if (auto *p = dynamic_cast<ShapeSphere *>(&s)) p->SetRadius(radius);
}

PetscErrorCode ShapeCreate_Sphere(std::unique_ptr<Shape> *s)
{
  PetscFunctionBegin;
  PetscCallCXX(*s = std::make_unique<ShapeSphere>());
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeLibraryBuild_Sphere(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t)
{
  PetscInt nodes = 1000;
  PetscFunctionBegin;
  double r = e.radius > 0 ? e.radius : 0.5 * e.equivalent_diameter;
  PetscCheck(r > 0, comm, PETSC_ERR_ARG_WRONG, "Group %s: no radius or equivalent diameter to make a sphere of", e.name.c_str());
  PetscCall(PetscOptionsGetInt(NULL, prefix, "-shape_sphere_nodes", &nodes, NULL));
  std::shared_ptr<ShapeTemplate> s;
  PetscCall(SphereTemplateCreate(r, nodes, &s));
  *t = s;
  PetscFunctionReturn(0);
}

// The sphere type and kind, registered from here (ReefCoreInitialize calls it).
PetscErrorCode ShapeSphereRegisterAll()
{
  PetscFunctionBegin;
  PetscCall(ShapeRegister(SHAPE_SPHERE, ShapeCreate_Sphere));
  PetscCall(NarrowPhaseRegisterKind(ShapeKind::Sphere, SphereKindOps())); // nodes, exact contacts, the fused kernel
  PetscCall(ShapeLibraryRegisterBuilder(SHAPE_SPHERE, ShapeLibraryBuild_Sphere)); // -shape_library_as sphere
  PetscFunctionReturn(0);
}

} // namespace reef
