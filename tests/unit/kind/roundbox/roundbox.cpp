// The rounded-box kind (roundbox.hpp): template, registration, library type and builder.
#include "roundbox.hpp"

#include <cmath>

namespace roundbox {

using namespace reef;

namespace {

ShapeKind kind_ = ShapeKind::Sphere; // set by RoundBoxRegister

double ColdSdf(const ShapeTemplate &t, const double p[3], double g[3])
{
  double gg[3];
  const double v = RoundBoxEval(t).Sdf(p, g ? g : gg);
  return v;
}

// Surface nodes: the six faces of the inner box moved out by r, quarter cylinders along
// its twelve edges and sphere octants at its eight corners, cell centres with their areas.
void Nodes(const Geometry &G, double s, SurfaceNodes &n)
{
  auto add = [&](double x, double y, double z, double w) { n.x.push_back(x), n.y.push_back(y), n.z.push_back(z), n.w.push_back(w); };
  auto cells = [&](double len) { return std::max(1, (int)std::ceil(len / s)); };
  const double *h = G.h, r = G.r;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3, ni = cells(2 * h[i]), nj = cells(2 * h[j]);
    const int nk = cells(2 * h[k]), nq = cells(0.5 * M_PI * r);
    for (int sg = -1; sg <= 1; sg += 2) // faces normal to k
      for (int a = 0; a < ni; ++a)
        for (int b = 0; b < nj; ++b) {
          double p[3];
          p[k] = sg * (h[k] + r), p[i] = -h[i] + (a + 0.5) * 2 * h[i] / ni, p[j] = -h[j] + (b + 0.5) * 2 * h[j] / nj;
          add(p[0], p[1], p[2], (2 * h[i] / ni) * (2 * h[j] / nj));
        }
    for (int si = -1; si <= 1; si += 2) // edges along k
      for (int sj = -1; sj <= 1; sj += 2)
        for (int a = 0; a < nk; ++a)
          for (int b = 0; b < nq; ++b) {
            const double th = (b + 0.5) * 0.5 * M_PI / nq;
            double       p[3];
            p[k] = -h[k] + (a + 0.5) * 2 * h[k] / nk, p[i] = si * (h[i] + r * std::cos(th)), p[j] = sj * (h[j] + r * std::sin(th));
            add(p[0], p[1], p[2], (2 * h[k] / nk) * (0.5 * M_PI * r / nq));
          }
  }
  const int nt = std::max(2, (int)std::ceil(0.5 * M_PI * r / s)), np = nt;
  for (int c = 0; c < 8; ++c) // corners
    for (int a = 0; a < nt; ++a)
      for (int b = 0; b < np; ++b) {
        const double th = (a + 0.5) * 0.5 * M_PI / nt, ph = (b + 0.5) * 0.5 * M_PI / np;
        const double sx = c & 1 ? 1 : -1, sy = c & 2 ? 1 : -1, sz = c & 4 ? 1 : -1;
        add(sx * (h[0] + r * std::sin(th) * std::cos(ph)), sy * (h[1] + r * std::sin(th) * std::sin(ph)), sz * (h[2] + r * std::cos(th)),
            r * r * std::sin(th) * (0.5 * M_PI / nt) * (0.5 * M_PI / np));
      }
}

// Library type "roundbox": the parameters as attributes roundbox_half (3) and roundbox_radius.
PetscErrorCode LibraryWrite(ShapeLibraryGroup &g, const ShapeLibraryEntry &e)
{
  PetscFunctionBegin;
  auto h = e.params.find("roundbox_half"), r = e.params.find("roundbox_radius");
  if (h == e.params.end() || r == e.params.end()) PetscFunctionReturn(0); // another type's group
  PetscCheck(h->second.size() == 3 && r->second.size() == 1, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "%s: roundbox_half needs 3 values, roundbox_radius 1", g.Where().c_str());
  PetscCheck(g.PutReal("roundbox_half", h->second.data(), 3) && g.PutReal("roundbox_radius", r->second.data(), 1), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s: writing the rounded box failed",
             g.Where().c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode LibraryRead(const ShapeLibraryGroup &g, ShapeLibraryEntry *e)
{
  PetscFunctionBegin;
  if (!g.Count("roundbox_half")) PetscFunctionReturn(0);
  std::vector<double> h(3), r(1);
  PetscCheck(g.GetReal("roundbox_half", h.data(), 3) && g.GetReal("roundbox_radius", r.data(), 1), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: a rounded box needs roundbox_half (3 values) and roundbox_radius", g.Where().c_str());
  e->params["roundbox_half"] = h, e->params["roundbox_radius"] = r;
  PetscFunctionReturn(0);
}

PetscErrorCode LibraryCheck(const ShapeLibraryEntry &e, const std::string &where)
{
  PetscFunctionBegin;
  PetscCheck(e.params.count("roundbox_half") && e.params.count("roundbox_radius"), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: type roundbox but no roundbox_half", where.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode Build(MPI_Comm comm, const char prefix[], const ShapeLibraryEntry &e, std::shared_ptr<ShapeTemplate> *t)
{
  PetscReal spacing = 5e-4;
  PetscFunctionBegin;
  PetscCall(LibraryCheck(e, e.name));
  PetscCall(PetscOptionsGetReal(NULL, prefix, "-shape_roundbox_spacing", &spacing, NULL));
  const std::vector<double> &h = e.params.at("roundbox_half");
  std::shared_ptr<ShapeTemplate> s;
  PetscCall(TemplateCreate(h.data(), e.params.at("roundbox_radius")[0], spacing, &s));
  s->name = e.name;
  *t      = s;
  (void)comm;
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode TemplateCreate(const double h[3], double r, double spacing, std::shared_ptr<ShapeTemplate> *out)
{
  PetscFunctionBegin;
  PetscCheck(h[0] >= h[1] && h[1] >= h[2] && h[2] >= 0 && r > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "A rounded box needs h0 >= h1 >= h2 >= 0 and r > 0");
  auto G = std::make_shared<Geometry>();
  for (int a = 0; a < 3; ++a) G->h[a] = h[a];
  G->r   = r;
  auto t = std::make_shared<ShapeTemplate>();
  t->kind = kind_, t->type = TYPE, t->name = TYPE, t->geometry = G, t->sdf = ColdSdf;
  t->geometry_bytes = sizeof(Geometry);
  // Volume (Steiner's formula) and the inertia per unit density by midpoint quadrature.
  const double V = 8 * h[0] * h[1] * h[2] + 8 * r * (h[0] * h[1] + h[1] * h[2] + h[2] * h[0]) + 2 * M_PI * r * r * (h[0] + h[1] + h[2]) + 4.0 / 3.0 * M_PI * r * r * r;
  const int    N = 96;
  double       I[3] = {0, 0, 0}, e[3];
  for (int a = 0; a < 3; ++a) e[a] = h[a] + r;
  const double dv = 8 * e[0] * e[1] * e[2] / ((double)N * N * N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      for (int k = 0; k < N; ++k) {
        const double p[3] = {-e[0] + (i + 0.5) * 2 * e[0] / N, -e[1] + (j + 0.5) * 2 * e[1] / N, -e[2] + (k + 0.5) * 2 * e[2] / N};
        if (!(ColdSdf(*t, p, nullptr) > 0)) continue;
        I[0] += (p[1] * p[1] + p[2] * p[2]) * dv, I[1] += (p[0] * p[0] + p[2] * p[2]) * dv, I[2] += (p[0] * p[0] + p[1] * p[1]) * dv;
      }
  t->volume = t->apparent_volume = V;
  t->inertia             = Eigen::Vector3d(I[0], I[1], I[2]);
  t->bounding_radius     = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) + r;
  t->equivalent_diameter = std::cbrt(6 * V / M_PI);
  t->surface_area        = 8 * (h[0] * h[1] + h[1] * h[2] + h[2] * h[0]) + 4 * M_PI * r * (h[0] + h[1] + h[2]) + 4 * M_PI * r * r;
  Nodes(*G, spacing, t->nodes);
  t->contact_area = 0;
  for (double w : t->nodes.w) t->contact_area += w;
  PetscCall(SurfaceNodesCluster(t->nodes, 32));
  *out = t;
  PetscFunctionReturn(0);
}

PetscErrorCode RoundBoxRegister(ShapeKind *kind)
{
  ShapeKindOps ops;
  PetscFunctionBegin;
  ops.kernel = IntrudeKernel<RoundBoxEval>; // a box is neither isotropic nor exact: the node path
  PetscCall(ShapeKindRegister(TYPE, ops, &kind_));
  ShapeLibraryType lt;
  lt.name = TYPE, lt.attrs = {"roundbox_radius"}, lt.write = LibraryWrite, lt.read = LibraryRead, lt.check = LibraryCheck;
  PetscCall(ShapeLibraryRegisterType(lt));
  PetscCall(ShapeLibraryRegisterBuilder(TYPE, Build));
  if (kind) *kind = kind_;
  PetscFunctionReturn(0);
}

ShapeKind Kind() { return kind_; }

ShapeLibraryEntry Entry(const std::string &name, const double h[3], double r)
{
  ShapeLibraryEntry e;
  e.name = name, e.type = TYPE, e.provenance = "test";
  e.params["roundbox_half"]   = {h[0], h[1], h[2]};
  e.params["roundbox_radius"] = {r};
  return e;
}

} // namespace roundbox
