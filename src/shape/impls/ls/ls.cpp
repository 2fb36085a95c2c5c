// Shape "ls": level-set particles. Builds the grid from an analytic shape, a
// voxel volume, a triangle mesh or a grid file, moves it to the principal
// frame, computes mass properties and surface nodes, and stores the values
// in the requested precision.
#include <reef/private/lseval.hpp>
#include <reef/shapelib.hpp>


#include <algorithm>
#include <cstring>
#include <fstream>

namespace reef {

void LSIntrudeKernel(const NarrowInput &in, const PetscInt *jobs, PetscInt njobs, Intrusions &out)
{
  thread_local std::vector<PetscInt> part[3];
  for (auto &p : part) p.clear();
  for (PetscInt j = 0; j < njobs; ++j) {
    const PetscInt   k = jobs[j] >> 1, dir = jobs[j] & 1;
    const LSGeometry &g = *static_cast<const LSGeometry *>((*in.state)[2 * k + dir].shape->geometry.get());
    part[(int)g.precision].push_back(jobs[j]);
  }
  if (!part[0].empty()) IntrudeKernel<LSEval<double>>(in, part[0].data(), (PetscInt)part[0].size(), out);
  if (!part[1].empty()) IntrudeKernel<LSEval<float>>(in, part[1].data(), (PetscInt)part[1].size(), out);
  if (!part[2].empty()) IntrudeKernel<LSEval<int8_t>>(in, part[2].data(), (PetscInt)part[2].size(), out);
}

PetscErrorCode LSGeometryCreate(const LSGrid<double> &g, LSPrecision prec, double band, std::shared_ptr<LSGeometry> *out)
{
  PetscFunctionBegin;
  auto geo       = std::make_shared<LSGeometry>();
  geo->precision = prec;
  auto copyhdr   = [&](auto &d) {
    for (int a = 0; a < 3; ++a) d.n[a] = g.n[a], d.origin[a] = g.origin[a];
    d.h = g.h, d.inv_h = g.inv_h;
  };
  // Double and float grids carry their interpolant's own gradient bound outside the
  // shape (1.18-1.36 for YADE's superellipsoids, against the general sqrt(3)): the culls
  // and clearances of the narrow phase then reach farther. int8 grids keep sqrt(3)
  // (saturated cells defer to the coarse grid).
  if (prec == LSPrecision::Double) {
    auto d = std::make_shared<LSGrid<double>>(g);
    d->lip  = LSGridLipschitz(*d);
    LSGridFaceBounds(*d);
    geo->gd = d;
  } else if (prec == LSPrecision::Float) {
    auto f = std::make_shared<LSGrid<float>>();
    copyhdr(*f);
    f->v.assign(g.v.begin(), g.v.end());
    double e = 0;
    for (size_t i = 0; i < g.v.size(); ++i) e = std::max(e, std::fabs((double)f->v[i] - g.v[i]));
    f->err  = e;
    f->lip  = LSGridLipschitz(*f);
    LSGridFaceBounds(*f);
    geo->gf = f;
  } else {
    // 8-bit fixed point over +-band cells; a coarse float grid elsewhere.
    auto q = std::make_shared<LSGrid<int8_t>>();
    copyhdr(*q);
    q->scale = band * g.h / 126.0;
    q->err   = 0.5 * q->scale;
    q->v.resize(g.v.size());
    for (size_t i = 0; i < g.v.size(); ++i) {
      const double c = g.v[i] / q->scale;
      q->v[i]        = (int8_t)(std::fabs(c) > 126.49 ? (c > 0 ? 127 : -127) : std::lround(c));
    }
    auto c = std::make_shared<LSGrid<float>>();
    c->h = LS_COARSE_STRIDE * g.h, c->inv_h = 1 / c->h;
    for (int a = 0; a < 3; ++a) c->n[a] = (g.n[a] - 1 + LS_COARSE_STRIDE - 1) / LS_COARSE_STRIDE + 1, c->origin[a] = g.origin[a];
    c->v.resize(c->Size());
    for (int k = 0; k < c->n[2]; ++k)
      for (int j = 0; j < c->n[1]; ++j)
        for (int i = 0; i < c->n[0]; ++i) {
          const double p[3] = {c->origin[0] + i * c->h, c->origin[1] + j * c->h, c->origin[2] + k * c->h};
          double       gr[3];
          c->v[c->Index(i, j, k)] = (float)g.Eval(p, gr);
        }
    q->coarse = c;
    geo->gi   = q;
  }
  *out = geo;
  PetscFunctionReturn(0);
}

static double LSTemplateSdf(const ShapeTemplate &t, const double p[3], double g[3])
{
  double gg[3];
  const double v = static_cast<const LSGeometry *>(t.geometry.get())->Eval(p, gg);
  if (g) g[0] = gg[0], g[1] = gg[1], g[2] = gg[2];
  return v;
}

// Grid file: text header "reefls 1", "n n0 n1 n2", "origin x y z", "spacing h", "data",
// then n0 n1 n2 little-endian doubles (x fastest).
static PetscErrorCode LSGridRead(const std::string &path, LSGrid<double> *g)
{
  PetscFunctionBegin;
  std::ifstream in(path, std::ios::binary);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open level-set file %s (-shape_ls_file)", path.c_str());
  std::string w;
  int         ver = 0;
  in >> w >> ver;
  PetscCheck(w == "reefls" && ver == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s is not a ReefDEM level-set file (header \"reefls 1\" expected)", path.c_str());
  std::string kn, ko, ks, kd;
  long long   n[3] = {0, 0, 0};
  in >> kn >> n[0] >> n[1] >> n[2] >> ko >> g->origin[0] >> g->origin[1] >> g->origin[2] >> ks >> g->h >> kd;
  in.get();
  PetscCheck(in && kn == "n" && ko == "origin" && ks == "spacing" && kd == "data", PETSC_COMM_SELF, PETSC_ERR_FILE_READ,
             "%s: bad level-set header (expected lines \"n N0 N1 N2\", \"origin X Y Z\", \"spacing H\", \"data\")", path.c_str());
  for (int a = 0; a < 3; ++a)
    PetscCheck(n[a] > 1 && n[a] < (1LL << 31), PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: grid size n %lld %lld %lld; each must lie in [2, 2^31)", path.c_str(), n[0], n[1], n[2]);
  PetscCheck(std::isfinite(g->h) && g->h > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: spacing %g is not a positive length", path.c_str(), g->h);
  PetscCall(ShapeCheckAllocation((double)n[0] * (double)n[1] * (double)n[2] * sizeof(double), path + ": level-set grid of " + std::to_string(n[0]) + " x " +
                                                                                                 std::to_string(n[1]) + " x " + std::to_string(n[2]) + " nodes"));
  {
    const auto here = in.tellg();
    in.seekg(0, std::ios::end);
    const double left = (double)(in.tellg() - here);
    in.seekg(here);
    PetscCheck(left >= (double)n[0] * n[1] * n[2] * sizeof(double), PETSC_COMM_SELF, PETSC_ERR_FILE_READ,
               "%s: the header announces %lld x %lld x %lld values (%.4g bytes) but the file holds %.4g bytes of data", path.c_str(), n[0], n[1], n[2],
               (double)n[0] * n[1] * n[2] * sizeof(double), left);
  }
  for (int a = 0; a < 3; ++a) g->n[a] = (int)n[a];
  g->inv_h = 1 / g->h;
  g->v.resize(g->Size());
  in.read(reinterpret_cast<char *>(g->v.data()), g->v.size() * sizeof(double));
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: ended before its %zu values", path.c_str(), g->v.size());
  PetscCall(LSGridCheck(*g, path));
  PetscFunctionReturn(0);
}

// A group of an HDF5 shape library as reef-ct writes it ("FILE.h5:/p0003", or
// ".../p0003/ls_200um"): attributes spacing, origin, dims and the dataset phi
// (z, y, x; x fastest), Phi > 0 inside.
static PetscErrorCode LSGridReadLibrary(const std::string &spec, LSGrid<double> *g)
{
  ShapeLibraryGrid L;
  PetscFunctionBegin;
  const size_t colon = spec.rfind(".h5:");
  PetscCheck(colon != std::string::npos, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-shape_ls_file %s: a shape library entry is FILE.h5:/GROUP", spec.c_str());
  PetscCall(ShapeLibraryReadGrid(spec.substr(0, colon + 3), spec.substr(colon + 4), &L)); // the library module reads every HDF5 group
  for (int a = 0; a < 3; ++a) g->n[a] = (int)L.dims[a], g->origin[a] = L.origin[a];
  g->h = L.spacing, g->inv_h = 1 / L.spacing;
  g->v.assign(L.phi.begin(), L.phi.end());
  PetscCall(LSGridCheck(*g, spec));
  PetscFunctionReturn(0);
}

PetscErrorCode LSGridWrite(const std::string &path, const LSGrid<double> &g)
{
  PetscFunctionBegin;
  std::ofstream out(path, std::ios::binary);
  PetscCheck(out, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write level-set file %s", path.c_str());
  out.precision(17);
  out << "reefls 1\nn " << g.n[0] << " " << g.n[1] << " " << g.n[2] << "\norigin " << g.origin[0] << " " << g.origin[1] << " " << g.origin[2] << "\nspacing " << g.h << "\ndata\n";
  out.write(reinterpret_cast<const char *>(g.v.data()), g.v.size() * sizeof(double));
  PetscFunctionReturn(0);
}

// Surface of an implicit function as a mesh: marching tetrahedra on a fine grid.
static PetscErrorCode MeshFromImplicit(const std::function<double(const Vec3 &)> &f, const Vec3 &ext, double hf, Mesh *m)
{
  PetscFunctionBegin;
  LSGrid<double> g;
  PetscCall(LSGridSample(f, -ext, ext, hf, 2, &g));
  LSMarchingTets(g, m);
  PetscFunctionReturn(0);
}

PetscErrorCode LSTemplateBuildParts(MPI_Comm comm, const LSBuildSpec &sp, LSTemplateParts *parts)
{
  std::function<double(const Vec3 &)> phi; // exact SDF of analytic sources
  Mesh                                mesh;
  bool                                use_mesh = false;
  Vec3                                ext      = Vec3::Zero(); // half extents of the source
  LSGrid<double>                      G0;
  const int                           pad = 2;

  PetscFunctionBegin;
  const std::string &from = sp.from;
  if (from == "sphere") {
    PetscCheck(sp.radius > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_radius must be a positive length in m, got %g", sp.radius);
    PetscCheck(std::isfinite(sp.radius), comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_radius must be a finite length in m, got %g", sp.radius);
    const double R = sp.radius, r = sp.hollow;
    PetscCheck(r >= 0 && r < R, comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_hollow %g must be in [0, radius %g)", r, R);
    phi = r > 0 ? std::function<double(const Vec3 &)>([R, r](const Vec3 &p) { return std::min(R - p.norm(), p.norm() - r); })
                : std::function<double(const Vec3 &)>([R](const Vec3 &p) { return R - p.norm(); });
    ext = Vec3::Constant(R);
  } else if (from == "ellipsoid" || from == "box" || from == "superellipsoid") {
    const Vec3 a = sp.axes;
    PetscCheck(a.allFinite() && a[0] > 0 && a[1] > 0 && a[2] > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_axes must be three positive semi-axes a,b,c in m, got %g,%g,%g", a[0], a[1], a[2]);
    ext = a;
    if (from == "ellipsoid") phi = [a](const Vec3 &p) { return LSDistEllipsoid(p, a); };
    else if (from == "box") phi = [a](const Vec3 &p) { return LSDistBox(p, a); };
    else {
      const double e = sp.epsE, n = sp.epsN;
      PetscCheck(e > 0 && n > 0 && e <= 2 && n <= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_epsilons e,n must lie in (0, 2] (convex superellipsoids), got %g,%g", e, n);
      // The distance comes from a fine surface mesh of the inside-outside function.
      auto         F  = [a, e, n](const Vec3 &p) { return 1 - std::pow(LSSuperellipsoidF(p, a, e, n), n / 2); };
      const double hs = sp.spacing > 0 ? sp.spacing : 2 * a.minCoeff() / sp.cells;
      PetscCall(MeshFromImplicit(F, a, (sp.build_spacing > 0 ? sp.build_spacing : hs) / 4, &mesh));
      use_mesh = true;
    }
  } else if (from == "mesh") {
    if (sp.mesh) {
      mesh = *sp.mesh;
      PetscCall(MeshCheckClosed(mesh, sp.name, "level-set source"));
    } else {
      PetscCheck(!sp.file.empty(), comm, PETSC_ERR_ARG_WRONG, "-shape_ls_from mesh needs -shape_ls_file FILE.stl|.obj|.ply");
      PetscCall(LSMeshRead(comm, sp.file, &mesh));
    }
    use_mesh = true;
  } else if (from == "voxels") {
    PetscCheck(sp.voxel > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_from voxels needs -shape_ls_voxel SIZE (m), got %g", sp.voxel);
    std::vector<uint8_t> vox = sp.vox;
    int                  n[3] = {sp.vox_n[0], sp.vox_n[1], sp.vox_n[2]};
    if (vox.empty()) {
      PetscCheck(!sp.file.empty() && n[0] > 0 && n[1] > 0 && n[2] > 0, comm, PETSC_ERR_ARG_WRONG,
                 "-shape_ls_from voxels needs -shape_ls_file FILE.raw (uint8, x fastest, nonzero = solid) and -shape_ls_voxel_dims nx,ny,nz");
      std::ifstream in(sp.file, std::ios::binary);
      PetscCheck(in, comm, PETSC_ERR_FILE_OPEN, "Cannot open voxel file %s (-shape_ls_file)", sp.file.c_str());
      vox.resize((size_t)n[0] * n[1] * n[2]);
      in.read(reinterpret_cast<char *>(vox.data()), vox.size());
      PetscCheck(in, comm, PETSC_ERR_FILE_READ, "Voxel file %s holds fewer than %d x %d x %d bytes (-shape_ls_voxel_dims)", sp.file.c_str(), n[0], n[1], n[2]);
    }
    PetscCall(LSGridFromVoxels(vox, n, sp.voxel, pad, &G0));
  } else if (from == "grid") {
    PetscCheck(sp.grid, comm, PETSC_ERR_ARG_NULL, "Level-set source \"grid\" given without a grid");
    G0 = *sp.grid;
    PetscCheck(G0.n[0] > 1 + 2 * pad && G0.n[1] > 1 + 2 * pad && G0.n[2] > 1 + 2 * pad, comm, PETSC_ERR_ARG_WRONG, "%s: a level-set grid of %d x %d x %d nodes is too small",
               sp.name.c_str(), G0.n[0], G0.n[1], G0.n[2]);
    PetscCall(LSGridCheck(G0, sp.name));
  } else if (from == "file") {
    PetscCheck(!sp.file.empty(), comm, PETSC_ERR_ARG_WRONG, "-shape_ls_from file needs -shape_ls_file FILE (a reefls grid, or LIB.h5:/GROUP of a shape library)");
    if (sp.file.find(".h5:") != std::string::npos) PetscCall(LSGridReadLibrary(sp.file, &G0));
    else PetscCall(LSGridRead(sp.file, &G0));
  } else SETERRQ(comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "-shape_ls_from %s is unknown; valid: sphere, ellipsoid, superellipsoid, box, voxels, mesh, file", from.c_str());

  // Spacings: the source is built at hb, then averaged to h (h >= hb).
  double minext;
  if (use_mesh) {
    Vec3 lo = Vec3::Constant(1e300), hi = -lo;
    for (size_t i = 0; i < mesh.nv(); ++i) lo = lo.cwiseMin(MeshVertex(mesh, i)), hi = hi.cwiseMax(MeshVertex(mesh, i));
    minext = (hi - lo).minCoeff();
  } else if (phi) minext = 2 * ext.minCoeff();
  else minext = (G0.n[0] - 1 - 2 * pad) * G0.h; // grid sources: their own spacing
  double h = sp.spacing > 0 ? sp.spacing : (phi || use_mesh ? minext / sp.cells : G0.h);
  double hb = phi || use_mesh ? (sp.build_spacing > 0 ? std::min(sp.build_spacing, h) : h) : G0.h;
  PetscCheck(h >= hb * (1 - 1e-9), comm, PETSC_ERR_ARG_OUTOFRANGE, "-shape_ls_spacing %g is finer than the source spacing %g (voxel size or file spacing)", h, hb);
  (void)minext;

  if (phi) PetscCall(LSGridSample(phi, -ext, ext, hb, pad, &G0));
  else if (use_mesh) PetscCall(LSGridFromMesh(mesh, Mat3::Identity(), Vec3::Zero(), hb, pad, &G0));

  // Principal frame from the source grid.
  LSMassProperties mp0;
  PetscCall(LSComputeMassProperties(G0, 6, &mp0));
  const Vec3 c = mp0.centroid;
  const Mat3 Q = mp0.axes;
  LSGrid<double> G1;
  const double   L = G0.h * std::max({G0.n[0], G0.n[1], G0.n[2]});
  if (c.norm() < 1e-12 * L && (Q - Mat3::Identity()).norm() < 1e-14) G1 = G0;
  else {
    Vec3 lo = Vec3::Constant(1e300), hi = -lo;
    for (int k = 0; k < G0.n[2]; ++k)
      for (int j = 0; j < G0.n[1]; ++j)
        for (int i = 0; i < G0.n[0]; ++i)
          if (G0.v[G0.Index(i, j, k)] > -G0.h) {
            const Vec3 y = Q.transpose() * (Vec3(G0.origin[0] + i * G0.h, G0.origin[1] + j * G0.h, G0.origin[2] + k * G0.h) - c);
            lo = lo.cwiseMin(y), hi = hi.cwiseMax(y);
          }
    if (use_mesh) PetscCall(LSGridFromMesh(mesh, Q, c, hb, pad, &G1));
    else if (phi) PetscCall(LSGridSample([&](const Vec3 &y) { return phi(c + Q * y); }, lo, hi, hb, pad, &G1));
    else
      PetscCall(LSGridSample(
        [&](const Vec3 &y) {
          const Vec3 x = c + Q * y;
          double     g[3];
          return G0.Eval(x.data(), g);
        },
        lo, hi, hb, pad, &G1));
  }
  LSGrid<double> G;
  if (h > hb * (1 + 1e-9)) PetscCall(LSGridResample(G1, h, &G));
  else G = std::move(G1);
  // Every boundary node must be outside, so that the outside extension never claims inside.
  for (int k = 0; k < G.n[2]; ++k)
    for (int j = 0; j < G.n[1]; ++j)
      for (int i = 0; i < G.n[0]; ++i)
        if (i == 0 || j == 0 || k == 0 || i == G.n[0] - 1 || j == G.n[1] - 1 || k == G.n[2] - 1)
          PetscCheck(G.v[G.Index(i, j, k)] < 0, comm, PETSC_ERR_PLIB, "Level-set grid boundary node (%d,%d,%d) is not outside the shape (Phi = %g)", i, j, k,
                     G.v[G.Index(i, j, k)]);
  LSMassProperties &mp = parts->mp;
  PetscCall(LSComputeMassProperties(G, 8, &mp));
  // Put the origin at the centroid of the final grid.
  for (int a = 0; a < 3; ++a) G.origin[a] -= mp.centroid[a];
  mp.centroid.setZero();
  {
    Mesh zl;
    LSMarchingTets(G, &zl);
    double rb = 0;
    for (size_t i = 0; i < zl.nv(); ++i) rb = std::max(rb, MeshVertex(zl, i).norm());
    parts->bounding_radius = rb + 0.25 * G.h;
  }
  parts->carried = 0;
  PetscCall(LSSurfaceNodes(G, sp.nodes, &parts->nodes, &parts->carried));
  parts->grid = std::move(G);
  PetscFunctionReturn(0);
}

PetscErrorCode LSTemplateFromParts(const LSBuildSpec &sp, const LSTemplateParts &parts, std::shared_ptr<ShapeTemplate> *out, LSMassProperties *mpout)
{
  PetscFunctionBegin;
  const std::string    &from = sp.from;
  const LSGrid<double> &G    = parts.grid;
  const LSMassProperties &mp = parts.mp;
  auto t  = std::make_shared<ShapeTemplate>();
  t->kind = ShapeKind::LevelSet;
  t->type = SHAPE_LS;
  t->name = !sp.name.empty() ? sp.name : from == "mesh" || from == "file" || (from == "voxels" && !sp.file.empty()) ? sp.file : from;
  t->volume              = mp.volume;
  t->apparent_volume     = mp.apparent_volume;
  t->inertia             = mp.inertia.diagonal();
  t->equivalent_diameter = std::cbrt(6 * mp.volume / M_PI);
  t->surface_area        = mp.area;
  t->bounding_radius     = parts.bounding_radius;
  t->nodes               = parts.nodes;
  t->contact_area        = parts.carried;
  std::shared_ptr<LSGeometry> geo;
  PetscCall(LSGeometryCreate(G, sp.precision, sp.band, &geo));
  t->geometry_bytes = geo->Bytes();
  t->geometry       = geo;
  t->sdf            = LSTemplateSdf;
  t->sdf_lattice_h  = G.h;
  for (int a = 0; a < 3; ++a) t->sdf_lattice_origin[a] = G.origin[a], t->sdf_lattice_n[a] = G.n[a];
  if (mpout) *mpout = mp;
  *out = t;
  PetscFunctionReturn(0);
}

PetscErrorCode LSTemplateCreate(MPI_Comm comm, const LSBuildSpec &sp, std::shared_ptr<ShapeTemplate> *out, LSMassProperties *mpout)
{
  LSTemplateParts parts;
  PetscFunctionBegin;
  PetscCall(LSTemplateBuildParts(comm, sp, &parts));
  PetscCall(LSTemplateFromParts(sp, parts, out, mpout));
  PetscFunctionReturn(0);
}

namespace {

class ShapeLS : public Shape {
public:
  PetscErrorCode SetFromOptions(PetscOptionItems *PetscOptionsObject) override
  {
    const char *froms[] = {"sphere", "ellipsoid", "superellipsoid", "box", "voxels", "mesh", "file"};
    const char *precs[] = {"double", "float", "int8"};
    const char *voids[] = {"all", "open", "none"};
    PetscInt    ifrom = 0, iprec = (PetscInt)sp_.precision, ivoid = (PetscInt)sp_.nodes.voids, nv;
    char        file[PETSC_MAX_PATH_LEN] = "";
    PetscReal   v3[3];
    PetscBool   set;
    PetscFunctionBegin;
    PetscOptionsHeadBegin(PetscOptionsObject, "Level-set shape options");
    PetscCall(PetscOptionsEList("-shape_ls_from", "Source of the level set", "ShapeLS", froms, 7, froms[ifrom], &ifrom, NULL));
    sp_.from = froms[ifrom];
    PetscCall(PetscOptionsReal("-shape_ls_radius", "Sphere radius (m)", "ShapeLS", sp_.radius, &sp_.radius, NULL));
    PetscCall(PetscOptionsReal("-shape_ls_hollow", "Radius of a closed spherical void inside the sphere (m, 0: none)", "ShapeLS", sp_.hollow, &sp_.hollow, NULL));
    nv = 3;
    for (int a = 0; a < 3; ++a) v3[a] = sp_.axes[a]; // the defaults -help shows
    PetscCall(PetscOptionsRealArray("-shape_ls_axes", "Semi-axes a,b,c (m) of ellipsoid, superellipsoid, box (half sides)", "ShapeLS", v3, &nv, &set));
    if (set) {
      PetscCheck(nv == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sshape_ls_axes needs 3 values a,b,c, got %" PetscInt_FMT, prefix_.c_str(), nv);
      sp_.axes = Vec3(v3[0], v3[1], v3[2]);
    }
    nv = 2;
    v3[0] = sp_.epsE, v3[1] = sp_.epsN;
    PetscCall(PetscOptionsRealArray("-shape_ls_epsilons", "Superellipsoid exponents epsE,epsN (YADE's order)", "ShapeLS", v3, &nv, &set));
    if (set) {
      PetscCheck(nv == 2, comm_, PETSC_ERR_ARG_SIZ, "-%sshape_ls_epsilons needs 2 values e,n, got %" PetscInt_FMT, prefix_.c_str(), nv);
      sp_.epsE = v3[0], sp_.epsN = v3[1];
    }
    PetscCall(PetscOptionsString("-shape_ls_file", "Mesh (.stl/.obj/.ply), voxel (.raw) or grid (reefls) file", "ShapeLS", file, file, sizeof(file), &set));
    if (set) sp_.file = file;
    nv = 3;
    for (int a = 0; a < 3; ++a) v3[a] = sp_.vox_n[a];
    PetscCall(PetscOptionsRealArray("-shape_ls_voxel_dims", "Voxel volume dimensions nx,ny,nz", "ShapeLS", v3, &nv, &set));
    if (set) {
      PetscCheck(nv == 3, comm_, PETSC_ERR_ARG_SIZ, "-%sshape_ls_voxel_dims needs 3 values, got %" PetscInt_FMT, prefix_.c_str(), nv);
      for (int a = 0; a < 3; ++a) sp_.vox_n[a] = (int)v3[a];
    }
    PetscCall(PetscOptionsReal("-shape_ls_voxel", "Voxel size of the volume (m)", "ShapeLS", sp_.voxel, &sp_.voxel, NULL));
    PetscCall(PetscOptionsReal("-shape_ls_spacing", "Grid spacing (m); coarser than the source means averaging", "ShapeLS", sp_.spacing, &sp_.spacing, NULL));
    PetscCall(PetscOptionsInt("-shape_ls_cells", "Cells across the smallest extent when -shape_ls_spacing is not set", "ShapeLS", sp_.cells, &sp_.cells, NULL));
    PetscCall(PetscOptionsReal("-shape_ls_build_spacing", "Spacing of the source grid before averaging (m, 0: same)", "ShapeLS", sp_.build_spacing, &sp_.build_spacing, NULL));
    PetscCall(PetscOptionsEList("-shape_ls_precision", "Storage of the grid values", "ShapeLS", precs, 3, precs[iprec], &iprec, NULL));
    sp_.precision = (LSPrecision)iprec;
    PetscCall(PetscOptionsReal("-shape_ls_band", "int8 storage: half-width of the fine band (cells)", "ShapeLS", sp_.band, &sp_.band, NULL));
    PetscCall(PetscOptionsInt("-shape_ls_nodes", "Surface nodes", "ShapeLS", sp_.nodes.n, &sp_.nodes.n, NULL));
    PetscCall(PetscOptionsEList("-shape_ls_void_nodes", "Which void surfaces carry nodes", "ShapeLS", voids, 3, voids[ivoid], &ivoid, NULL));
    sp_.nodes.voids = (LSVoidNodes)ivoid;
    PetscCall(PetscOptionsReal("-shape_ls_open_radius", "Closing radius that tells open pores from the outer surface (m, 0: 0.15 d)", "ShapeLS", sp_.nodes.open_radius,
                               &sp_.nodes.open_radius, NULL));
    PetscCall(PetscOptionsInt("-shape_ls_cluster", "Nodes per culling cluster", "ShapeLS", sp_.nodes.per_cluster, &sp_.nodes.per_cluster, NULL));
    PetscOptionsHeadEnd();
    PetscFunctionReturn(0);
  }
  const LSBuildSpec &Spec() const { return sp_; }
  PetscErrorCode SetUp() override
  {
    PetscFunctionBegin;
    PetscCheck(std::isfinite(sp_.spacing) && std::isfinite(sp_.build_spacing) && std::isfinite(sp_.voxel), comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "-%sshape_ls_spacing, -%sshape_ls_build_spacing and -%sshape_ls_voxel must be finite lengths (m)", prefix_.c_str(), prefix_.c_str(), prefix_.c_str());
    PetscCheck(sp_.nodes.n >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_ls_nodes must be >= 0, got %" PetscInt_FMT, prefix_.c_str(), sp_.nodes.n);
    PetscCheck(sp_.cells >= 4, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_ls_cells must be >= 4, got %" PetscInt_FMT, prefix_.c_str(), sp_.cells);
    PetscCheck(sp_.spacing >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_ls_spacing must be >= 0 m, got %g", prefix_.c_str(), sp_.spacing);
    PetscCheck(sp_.band >= 2 && sp_.band <= 60, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_ls_band must be in [2, 60] cells, got %g", prefix_.c_str(), sp_.band);
    std::shared_ptr<ShapeTemplate> t;
    PetscCall(LSTemplateCreate(comm_, sp_, &t, &mp_));
    template_ = t;
    PetscFunctionReturn(0);
  }
  PetscErrorCode View(PetscViewer v) const override
  {
    PetscFunctionBegin;
    PetscCall(Shape::View(v));
    if (template_) {
      const LSGeometry &g  = *static_cast<const LSGeometry *>(template_->geometry.get());
      const char       *pn = g.precision == LSPrecision::Double ? "double" : g.precision == LSPrecision::Float ? "float" : "int8 band + coarse float";
      const int        *n  = g.precision == LSPrecision::Double ? g.gd->n : g.precision == LSPrecision::Float ? g.gf->n : g.gi->n;
      const double      h  = g.precision == LSPrecision::Double ? g.gd->h : g.precision == LSPrecision::Float ? g.gf->h : g.gi->h;
      PetscCall(PetscViewerASCIIPushTab(v));
      PetscCall(PetscViewerASCIIPrintf(v, "level set from %s: %d x %d x %d nodes, spacing %g m, %s, %zu bytes per template (shared by its particles)\n", sp_.from.c_str(), n[0],
                                       n[1], n[2], h, pn, template_->geometry_bytes));
      PetscCall(PetscViewerASCIIPrintf(v, "closed voids %d (area %g m^2); void nodes: %s\n", mp_.voids, mp_.void_area,
                                       sp_.nodes.voids == LSVoidNodes::All ? "all" : sp_.nodes.voids == LSVoidNodes::Open ? "open" : "none"));
      PetscCall(PetscViewerASCIIPopTab(v));
    }
    PetscFunctionReturn(0);
  }

private:
  LSBuildSpec      sp_;
  LSMassProperties mp_;
};

} // namespace

PetscErrorCode LSBuildSpecFromOptions(MPI_Comm comm, const char prefix[], LSBuildSpec *spec)
{
  ShapeLS s;
  PetscFunctionBegin;
  s.SetIdentity(comm, SHAPE_LS, prefix ? prefix : "");
  PetscOptionsBegin(comm, prefix, "Level-set shape options", "ShapeLS");
  PetscCall(s.SetFromOptions(PetscOptionsObject));
  PetscOptionsEnd();
  *spec = s.Spec();
  PetscFunctionReturn(0);
}

PetscErrorCode ShapeCreate_LS(std::unique_ptr<Shape> *s)
{
  PetscFunctionBegin;
  PetscCallCXX(*s = std::make_unique<ShapeLS>());
  PetscFunctionReturn(0);
}

} // namespace reef
