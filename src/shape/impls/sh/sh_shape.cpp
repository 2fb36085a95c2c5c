// Shape "sh": spherical-harmonic particle (paper section 3.2.1), built from an
// analytic surface, a mesh, a level-set template or a coefficient file.
#include "shimpl.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

namespace reef {
namespace {

const char *const SHFromTypes[] = {"sphere", "ellipsoid", "mesh", "ls", "file", "SHFrom", "SH_FROM_", nullptr};
enum SHFrom { SH_FROM_SPHERE, SH_FROM_ELLIPSOID, SH_FROM_MESH, SH_FROM_LS, SH_FROM_FILE };
const char *const SHEvalTypes[] = {"exact", "table", "SHEvalMode", "SH_EVAL_", nullptr};

// Ray from o along unit u against the ellipsoid sum (x_i / a_i)^2 = 1.
SHRaySample EllipsoidRay(const double ax[3], const double o[3], const double u[3])
{
  double qa = 0, qb = 0, qc = -1;
  for (int i = 0; i < 3; ++i) qa += u[i] * u[i] / (ax[i] * ax[i]), qb += 2 * o[i] * u[i] / (ax[i] * ax[i]), qc += o[i] * o[i] / (ax[i] * ax[i]);
  const double disc = qb * qb - 4 * qa * qc;
  if (!(qc < 0) || disc < 0) return {-1, 0};
  return {(-qb + std::sqrt(disc)) / (2 * qa), 1};
}

class ShapeSH : public Shape {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    PetscInt  n = 3;
    PetscBool set;
    char      buf[PETSC_MAX_PATH_LEN];
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Spherical-harmonic shape options");
    PetscCall(PetscOptionsEnum("-shape_sh_from", "Surface the coefficients are fitted to", "ShapeSH", SHFromTypes, (PetscEnum)from_, (PetscEnum *)&from_, NULL));
    PetscCall(PetscOptionsReal("-shape_sh_radius", "Sphere radius (m)", "ShapeSH", radius_, &radius_, NULL));
    PetscCall(PetscOptionsRealArray("-shape_sh_axes", "Ellipsoid semi-axes a,b,c (m)", "ShapeSH", axes_, &n, &set));
    PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sshape_sh_axes needs three semi-axes a,b,c, got %" PetscInt_FMT " values", prefix_.c_str(), n);
    PetscCall(PetscStrncpy(buf, file_.c_str(), sizeof(buf)));
    PetscCall(PetscOptionsString("-shape_sh_file", "Mesh (.stl/.obj/.off) or coefficient file (.csv/.h5)", "ShapeSH", buf, buf, sizeof(buf), NULL));
    file_ = buf;
    PetscCall(PetscStrncpy(buf, name_.c_str(), sizeof(buf)));
    PetscCall(PetscOptionsString("-shape_sh_name", "Template name (group of an HDF5 shape library)", "ShapeSH", buf, buf, sizeof(buf), NULL));
    name_ = buf;
    PetscCall(PetscOptionsReal("-shape_sh_scale", "Length scale applied to mesh coordinates (e.g. 1e-3 for mm)", "ShapeSH", scale_, &scale_, NULL));
    PetscCall(PetscOptionsInt("-shape_sh_degree", "SH degree N (with -shape_sh_from file: truncates the stored degree)", "ShapeSH", opt_.degree, &opt_.degree, &degree_set_));
    PetscCall(PetscOptionsInt("-shape_sh_quadrature", "Gauss points in cos(theta) of the fit (0: automatic)", "ShapeSH", opt_.nq, &opt_.nq, NULL));
    PetscCall(PetscOptionsInt("-shape_sh_nodes", "Surface nodes", "ShapeSH", opt_.nodes, &opt_.nodes, NULL));
    PetscCall(PetscOptionsInt("-shape_sh_nodes_per_cluster", "Nodes per culling cluster", "ShapeSH", opt_.per_cluster, &opt_.per_cluster, NULL));
    PetscCall(PetscStrncpy(buf, "1", sizeof(buf)));
    PetscCall(PetscOptionsString("-shape_sh_shrink", "Shrink factor of the major axis before the fit, kept as a stretch in the shape: 1 (none), auto or a value in (0,1]",
                                 "ShapeSH", buf, buf, sizeof(buf), &set));
    if (set) {
      if (!std::strcmp(buf, "auto")) opt_.shrink = 0;
      else {
        char *end = nullptr;
        opt_.shrink = std::strtod(buf, &end);
        PetscCheck(end && *end == 0 && opt_.shrink > 0 && opt_.shrink <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
                   "-%sshape_sh_shrink must be auto or a number in (0, 1], got \"%s\"", prefix_.c_str(), buf);
      }
    }
    PetscCall(PetscOptionsEnum("-shape_sh_eval", "Evaluation of r(theta, phi): exact series or bicubic table", "ShapeSH", SHEvalTypes, (PetscEnum)table_,
                               (PetscEnum *)&table_, NULL));
    PetscCall(PetscOptionsInt("-shape_sh_table_ntheta", "Table resolution in cells per pi of angle (the cube map has (2n+1)/3 cells per face edge)", "ShapeSH", opt_.geom.table_ntheta, &opt_.geom.table_ntheta, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }

  const SHTemplateOptions &Options() const { return opt_; }
  PetscBool                DegreeSet() const { return degree_set_; }
  bool                     Table() const { return table_ == 1; }
  void                     SetDegree(int degree) { opt_.degree = degree, degree_set_ = PETSC_TRUE; }
  void                     SetNodes(PetscInt nodes) { opt_.nodes = nodes; }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    const char *pf = prefix_.c_str();
    PetscCheck(opt_.degree >= 0 && opt_.degree <= 60, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_degree must lie in [0, 60], got %" PetscInt_FMT, pf, (PetscInt)opt_.degree);
    PetscCheck(opt_.nodes >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_nodes must be >= 0, got %" PetscInt_FMT, pf, opt_.nodes);
    PetscCheck(opt_.per_cluster > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_nodes_per_cluster must be > 0, got %" PetscInt_FMT, pf, opt_.per_cluster);
    PetscCheck(opt_.geom.table_ntheta >= 8, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_table_ntheta (table cells per pi of angle) must be >= 8, got %d", pf, opt_.geom.table_ntheta);
    opt_.geom.table = table_ == 1;
    opt_.name = name_;
    SHSource src;
    Mesh     mesh;
    std::shared_ptr<const ShapeTemplate> lst;
    switch (from_) {
    case SH_FROM_SPHERE: {
      PetscCheck(radius_ > 0 && std::isfinite(radius_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_radius must be a positive length in m, got %g", pf, radius_);
      const double R = radius_;
      src.what = "sphere";
      src.extent = R;
      src.ray = [R](const double o[3], const double u[3]) {
        const double ax[3] = {R, R, R};
        return EllipsoidRay(ax, o, u);
      };
    } break;
    case SH_FROM_ELLIPSOID: {
      for (int a = 0; a < 3; ++a)
        PetscCheck(axes_[a] > 0 && std::isfinite(axes_[a]), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_axes must be three positive semi-axes in m, got %g,%g,%g", pf,
                   axes_[0], axes_[1], axes_[2]);
      const double ax[3] = {axes_[0], axes_[1], axes_[2]};
      src.what = "ellipsoid";
      src.extent = std::cbrt(ax[0] * ax[1] * ax[2]);
      src.ray = [ax](const double o[3], const double u[3]) { return EllipsoidRay(ax, o, u); };
    } break;
    case SH_FROM_MESH: {
      PetscCheck(!file_.empty(), comm_, PETSC_ERR_ARG_WRONG, "-%sshape_sh_from mesh needs -%sshape_sh_file (.stl, .obj or .off)", pf, pf);
      PetscCheck(scale_ > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_scale must be positive, got %g", pf, scale_);
      PetscCall(TriMeshRead(file_, &mesh));
      for (double &v : mesh.x) v *= scale_;
      SHMassProperties mp;
      TriMeshMassProperties(mesh, &mp);
      PetscCheck(mp.volume > 0, comm_, PETSC_ERR_ARG_WRONG, "Mesh %s encloses no volume", file_.c_str());
      std::copy(mp.centroid, mp.centroid + 3, src.centre_guess);
      src.extent = std::cbrt(mp.volume);
      src.what = "mesh " + file_;
      auto m = std::make_shared<Mesh>(std::move(mesh));
      src.ray = [m](const double o[3], const double u[3]) { return TriMeshRay(*m, o, u); };
    } break;
    case SH_FROM_LS: {
      // The level-set source reads its own options under the extra prefix "shsrc_".
      std::unique_ptr<Shape> ls;
      PetscCall(ShapeCreateFromType(comm_, (prefix_ + "shsrc_").c_str(), SHAPE_LS, &ls));
      PetscCheck(ls->Type() == SHAPE_LS, comm_, PETSC_ERR_ARG_WRONG, "-%sshape_sh_from ls: the source under prefix %sshsrc_ must be of type ls, got %s", pf, pf,
                 ls->Type().c_str());
      PetscCall(ls->SetUp());
      lst = ls->Template();
      PetscCheck(lst && lst->sdf, comm_, PETSC_ERR_ARG_WRONG, "Level-set source has no SDF");
      const double Rb = 1.5 * lst->bounding_radius, h = 1e-3 * lst->equivalent_diameter;
      src.what = "level set " + lst->name;
      src.extent = lst->equivalent_diameter;
      src.ray = [lst, Rb, h](const double o[3], const double u[3]) {
        return SdfRay([&](const double p[3]) { return lst->sdf(*lst, p, nullptr); }, o, u, Rb, h);
      };
    } break;
    case SH_FROM_FILE: {
      PetscCheck(!file_.empty(), comm_, PETSC_ERR_ARG_WRONG, "-%sshape_sh_from file needs -%sshape_sh_file (.csv or .h5)", pf, pf);
      SHCoeffs c;
      double   A[9], o[3];
      const bool csv = file_.size() > 4 && file_.substr(file_.size() - 4) == ".csv";
      if (csv) PetscCall(SHReadCSV(file_, &c, A, o));
      else PetscCall(SHReadHDF5(file_, name_, &c, A, o));
      // The stored degree is the file's; an explicit lower -shape_sh_degree truncates.
      if (degree_set_ && opt_.degree < c.degree) c = c.truncated(opt_.degree);
      PetscCall(SHTemplateCreate(c, A, o, opt_, false, &template_));
      PetscFunctionReturn(0);
    }
    }
    PetscCall(SHTemplateCreateFromSource(src, opt_, &template_, &report_));
    PetscFunctionReturn(0);
  }

  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(Shape::View(v));
    if (template_) {
      const SHGeometry &G = *static_cast<const SHGeometry *>(template_->geometry.get());
      PetscCall(PetscViewerASCIIPushTab(v));
      PetscCall(PetscViewerASCIIPrintf(v, "SH degree %d from %s, evaluation %s, a_0^0 = %g, %s map; fit residual rms %g max %g m\n", G.coeffs.degree, SHFromTypes[from_],
                                       G.use_table ? "table" : "exact", G.coeffs.a[0], G.affine ? "affine" : "identity", report_.rms_residual,
                                       report_.max_residual));
      PetscCall(PetscViewerASCIIPopTab(v));
    }
    PetscFunctionReturn(0);
  }

private:
  SHFrom            from_ = SH_FROM_SPHERE;
  PetscInt          table_ = 0;
  double            radius_ = 0.005, scale_ = 1;
  PetscReal         axes_[3] = {0.005, 0.004, 0.003};
  std::string       file_, name_ = "sh";
  SHTemplateOptions opt_;
  SHFitReport       report_;
  PetscBool         degree_set_ = PETSC_FALSE;
};

} // namespace

PetscErrorCode SHTemplateOptionsFromOptions(MPI_Comm comm, const char prefix[], SHTemplateOptions *opt, PetscBool *degree_set)
{
  ShapeSH s;
  PetscFunctionBegin;
  s.SetIdentity(comm, SHAPE_SH, prefix ? prefix : "");
  PetscOptionsBegin(comm, prefix, "Spherical-harmonic shape options", "ShapeSH");
  PetscCall(s.SetFromOptions(PetscOptionsObject));
  PetscOptionsEnd();
  *opt = s.Options();
  opt->geom.table = s.Table();
  if (degree_set) *degree_set = s.DegreeSet();
  PetscCheck(opt->nodes >= 0 && opt->per_cluster > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_nodes must be >= 0 and -%sshape_sh_nodes_per_cluster > 0", prefix ? prefix : "",
             prefix ? prefix : "");
  PetscFunctionReturn(0);
}

void ShapeSHSetDegree(Shape &shape, int degree)
{
  if (auto *p = dynamic_cast<ShapeSH *>(&shape)) p->SetDegree(degree);
}

void ShapeSHSetNodes(Shape &shape, PetscInt nodes)
{
  if (auto *p = dynamic_cast<ShapeSH *>(&shape)) p->SetNodes(nodes);
}

PetscErrorCode ShapeCreate_SH(std::unique_ptr<Shape> *s)
{
  PetscFunctionBegin;
  PetscCallCXX(*s = std::make_unique<ShapeSH>());
  PetscFunctionReturn(0);
}

} // namespace reef
