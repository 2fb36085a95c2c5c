// Shape-library files, the geometry layer's readers and checks, and the RF-SH statistics.
#include <reef/ls.hpp>
#include <reef/rfsh.hpp>
#include <reef/sim.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

using namespace reef;

namespace {

std::string Tmp(const std::string &name)
{
  static std::string dir;
  if (dir.empty()) {
    char t[] = "/tmp/reef_rfsh_XXXXXX";
    dir      = mkdtemp(t);
  }
  return dir + "/" + name;
}

struct Captured {
  std::string msg;
};
PetscErrorCode Capture(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  auto *c = (Captured *)ctx;
  if (p == PETSC_ERROR_INITIAL && mess && c->msg.empty()) c->msg = mess;
  return n;
}
template <class F>
std::string ErrorOf(F f)
{
  Captured c;
  PetscPushErrorHandler(Capture, &c);
  PetscErrorCode ierr = f();
  PetscPopErrorHandler();
  return ierr ? (c.msg.empty() ? std::string("(error without message)") : c.msg) : std::string();
}
void WriteText(const std::string &path, const std::string &s) { std::ofstream(path) << s; }

const double Y00 = 0.28209479177387814;

// A sphere of radius R as degree-N SH coefficients.
ShapeLibraryEntry SphereSH(const std::string &name, double R, int N, double weight)
{
  ShapeLibraryEntry e;
  e.name = name, e.type = SHAPE_SH, e.weight = weight, e.provenance = "test";
  e.sh_degree = N;
  e.sh_coeffs.assign((size_t)SHCount(N), 0.0);
  e.sh_coeffs[0] = R / Y00;
  return e;
}

const char *CUBE_OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                       "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

} // namespace

TEST(ShapeLibrary, RoundTripAndLoadWithWeights)
{
  ASSERT_EQ(ReefInitializePackage(), 0);
  std::vector<ShapeLibraryEntry> es;
  es.push_back(SphereSH("a", 2e-3, 4, 3.0));
  ShapeLibraryEntry s;
  s.name = "b", s.type = SHAPE_SPHERE, s.radius = 1.5e-3, s.weight = 1.0, s.morph["sphericity"] = 1;
  es.push_back(s);
  ShapeLibraryEntry l;
  l.name = "c", l.type = SHAPE_LS, l.weight = 2.0, l.provenance = "ct", l.label = 7;
  const int n = 17;
  const double h = 2.5e-4, R = 1.6e-3;
  l.ls.dims[0] = l.ls.dims[1] = l.ls.dims[2] = n, l.ls.spacing = h;
  for (int a = 0; a < 3; ++a) l.ls.origin[a] = -0.5 * (n - 1) * h;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) l.ls.phi.push_back((float)(R - std::sqrt(std::pow(l.ls.origin[0] + i * h, 2) + std::pow(l.ls.origin[1] + j * h, 2) + std::pow(l.ls.origin[2] + k * h, 2))));
  es.push_back(l);
  ASSERT_EQ(ShapeLibraryWrite(Tmp("lib.h5"), es, {{"source", "test"}}), 0);
  std::vector<ShapeLibraryEntry> back;
  ASSERT_EQ(ShapeLibraryRead(Tmp("lib.h5"), true, &back), 0);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].sh_degree, 4);
  EXPECT_DOUBLE_EQ(back[0].sh_coeffs[0], 2e-3 / Y00);
  EXPECT_DOUBLE_EQ(back[0].weight, 3.0);
  EXPECT_EQ(back[1].type, "sphere");
  EXPECT_DOUBLE_EQ(back[1].morph.at("sphericity"), 1.0);
  EXPECT_EQ(back[2].label, 7);
  EXPECT_EQ(back[2].ls.phi.size(), (size_t)n * n * n);
  EXPECT_EQ(back[2].ls.phi[(size_t)n * n * 8 + n * 8 + 8], (float)R);
  // Loaded into a library as native types: weights carried, volumes of the three spheres.
  ShapeLibrary         lib;
  ShapeLibraryLoadInfo info;
  PetscOptionsSetValue(NULL, "-shape_sh_nodes", "50");
  PetscOptionsSetValue(NULL, "-shape_ls_nodes", "50");
  ASSERT_EQ(ShapeLibraryLoad(PETSC_COMM_SELF, NULL, Tmp("lib.h5"), "native", &lib, &info), 0);
  PetscOptionsClearValue(NULL, "-shape_sh_nodes");
  PetscOptionsClearValue(NULL, "-shape_ls_nodes");
  ASSERT_EQ(lib.Size(), 3);
  EXPECT_DOUBLE_EQ(lib.Weight(0), 3.0);
  EXPECT_DOUBLE_EQ(lib.Weight(2), 2.0);
  EXPECT_NEAR(lib[0].volume, 4 * M_PI / 3 * 8e-9, 1e-6 * 4 * M_PI / 3 * 8e-9);
  EXPECT_NEAR(lib[1].volume, 4 * M_PI / 3 * std::pow(1.5e-3, 3), 1e-9 * lib[1].volume);
  EXPECT_NEAR(lib[2].volume, 4 * M_PI / 3 * std::pow(R, 3), 0.02 * lib[2].volume); // a 13-cell-wide grid
  EXPECT_EQ(lib[0].kind, ShapeKind::Harmonic);
  EXPECT_EQ(lib[2].kind, ShapeKind::LevelSet);
  // The SH sphere as a level set: the exact distance to its surface mesh.
  ShapeLibrary lib2;
  PetscOptionsSetValue(NULL, "-shape_ls_nodes", "50");
  ASSERT_EQ(ShapeLibraryLoad(PETSC_COMM_SELF, NULL, Tmp("lib.h5"), "ls", &lib2, &info), 0);
  PetscOptionsClearValue(NULL, "-shape_ls_nodes");
  EXPECT_EQ(lib2[0].kind, ShapeKind::LevelSet);
  EXPECT_NEAR(lib2[0].volume, 4 * M_PI / 3 * 8e-9, 0.02 * 4 * M_PI / 3 * 8e-9);
  // -shape_library_as sh of a group without coefficients names the group.
  ShapeLibrary lib3;
  const std::string e = ErrorOf([&] { return ShapeLibraryLoad(PETSC_COMM_SELF, NULL, Tmp("lib.h5"), "sh", &lib3, &info); });
  EXPECT_NE(e.find("group b"), std::string::npos) << e;
}

TEST(ShapeLibrary, CorruptGroupsAreNamed)
{
  ShapeLibraryEntry a = SphereSH("good", 1e-3, 2, 1), b = SphereSH("bad", 1e-3, 2, 1);
  ASSERT_EQ(ShapeLibraryWrite(Tmp("c1.h5"), {a, b}, {}), 0);
  // Break "bad" through the writer's own primitives: a degree 3 label on 9 coefficients.
  b.sh_degree = 3;
  std::string e = ErrorOf([&] { return ShapeLibraryWrite(Tmp("c2.h5"), {a, b}, {}); });
  EXPECT_NE(e.find("group bad"), std::string::npos) << e;
  std::vector<ShapeLibraryEntry> back;
  e = ErrorOf([&] { return ShapeLibraryRead(Tmp("missing.h5"), false, &back); });
  EXPECT_NE(e.find("missing.h5 does not exist"), std::string::npos) << e;
  WriteText(Tmp("text.h5"), "not hdf5");
  e = ErrorOf([&] { return ShapeLibraryRead(Tmp("text.h5"), false, &back); });
  EXPECT_NE(e.find("is not an HDF5 file"), std::string::npos) << e;
  b            = SphereSH("nan", 1e-3, 2, 1);
  b.sh_coeffs[4] = NAN;
  ASSERT_EQ(ShapeLibraryWrite(Tmp("c3.h5"), {a, b}, {}), 0);
  e = ErrorOf([&] { return ShapeLibraryRead(Tmp("c3.h5"), false, &back); });
  EXPECT_NE(e.find("group nan: SH coefficient 4 is nan"), std::string::npos) << e;
  b        = SphereSH("w", 1e-3, 2, 1);
  b.weight = -1;
  e        = ErrorOf([&] { return ShapeLibraryWrite(Tmp("c4.h5"), {b}, {}); });
  EXPECT_NE(e.find("weight -1"), std::string::npos) << e;
}

TEST(Geom, MeshReadersAndClosedCheck)
{
  WriteText(Tmp("cube.obj"), CUBE_OBJ);
  Mesh m;
  ASSERT_EQ(MeshRead(Tmp("cube.obj"), "test", &m), 0);
  EXPECT_DOUBLE_EQ(MeshVolume(m), 1.0);
  EXPECT_DOUBLE_EQ(MeshArea(m), 6.0);
  EXPECT_EQ(MeshOpenEdges(m), 0u);
  for (const char *ext : {"stl", "ply", "obj"}) {
    const std::string p = Tmp(std::string("cube_w.") + ext);
    ASSERT_EQ(MeshWrite(p, m), 0);
    Mesh r;
    ASSERT_EQ(MeshRead(p, "test", &r), 0) << ext;
    EXPECT_EQ(r.nv(), 8u) << ext; // STL corners merged
    EXPECT_NEAR(MeshVolume(r), 1.0, 1e-6) << ext;
    EXPECT_EQ(MeshOpenEdges(r), 0u) << ext;
  }
  // One triangle: read, then refused as open, naming the file.
  WriteText(Tmp("one.stl"), "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  ASSERT_EQ(MeshRead(Tmp("one.stl"), "test", &m), 0);
  std::string e = ErrorOf([&] { return MeshCheckClosed(m, Tmp("one.stl"), "-shape_ls_file"); });
  EXPECT_NE(e.find("is open"), std::string::npos) << e;
  EXPECT_NE(e.find("3 of its edges"), std::string::npos) << e;
  // The cube without its top: open. A NaN vertex: refused at reading.
  std::string top(CUBE_OBJ);
  top = top.substr(0, top.find("f 5 6 7"));
  WriteText(Tmp("open.obj"), top + "f 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  e = ErrorOf([&] {
    Mesh o;
    PetscCall(LSMeshRead(PETSC_COMM_SELF, Tmp("open.obj"), &o));
    return PetscErrorCode(0);
  });
  EXPECT_NE(e.find("open.obj (-shape_ls_file) is open"), std::string::npos) << e;
  std::string nan(CUBE_OBJ);
  nan.replace(nan.find("v 1 1 1"), 7, "v 1 nan 1");
  WriteText(Tmp("nan.obj"), nan);
  e = ErrorOf([&] { return MeshRead(Tmp("nan.obj"), "-shape_ls_file", &m); });
  EXPECT_NE(e.find("not three finite numbers"), std::string::npos) << e;
}

TEST(Geom, LevelSetInputsAreChecked)
{
  LSBuildSpec sp;
  std::shared_ptr<ShapeTemplate> t;
  // A header announcing 2000^3 nodes: refused against memory, not std::bad_alloc.
  WriteText(Tmp("huge.reefls"), "reefls 1\nn 2000 2000 2000\norigin 0 0 0\nspacing 1e-4\ndata\n");
  sp.from = "file", sp.file = Tmp("huge.reefls");
  std::string e = ErrorOf([&] { return LSTemplateCreate(PETSC_COMM_SELF, sp, &t); });
  EXPECT_NE(e.find("huge.reefls"), std::string::npos) << e;
  EXPECT_TRUE(e.find("memory") != std::string::npos || e.find("holds") != std::string::npos) << e;
  // A grid with a NaN value.
  {
    LSGrid<double> g;
    ASSERT_EQ(LSGridSample([](const Vec3 &p) { return 1e-3 - p.norm(); }, Vec3::Constant(-1e-3), Vec3::Constant(1e-3), 2e-4, 2, &g), 0);
    g.v[g.Index(5, 5, 5)] = NAN;
    ASSERT_EQ(LSGridWrite(Tmp("nan.reefls"), g), 0);
  }
  sp.file = Tmp("nan.reefls");
  e       = ErrorOf([&] { return LSTemplateCreate(PETSC_COMM_SELF, sp, &t); });
  EXPECT_NE(e.find("nan.reefls: grid value"), std::string::npos) << e;
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
  // Semi-axes with a NaN.
  sp      = LSBuildSpec();
  sp.from = "ellipsoid", sp.axes = Vec3(0.003, NAN, 0.001);
  e       = ErrorOf([&] { return LSTemplateCreate(PETSC_COMM_SELF, sp, &t); });
  EXPECT_NE(e.find("-shape_ls_axes"), std::string::npos) << e;
  // A one-triangle STL as a level-set source: named as open.
  WriteText(Tmp("tri.stl"), "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  sp      = LSBuildSpec();
  sp.from = "mesh", sp.file = Tmp("tri.stl");
  e       = ErrorOf([&] { return LSTemplateCreate(PETSC_COMM_SELF, sp, &t); });
  EXPECT_NE(e.find("tri.stl (-shape_ls_file) is open"), std::string::npos) << e;
}

TEST(Geom, SHSurfaceMeshIsClosedAndHasTheVolume)
{
  // Ellipsoid 3:2:1 fitted at degree 12; its mesh volume against 4/3 pi abc.
  SHSource src;
  src.what   = "ellipsoid";
  src.extent = 2e-3;
  src.ray    = [](const double o[3], const double u[3]) {
    const double ax[3] = {3e-3, 2e-3, 1e-3};
    double       qa = 0, qb = 0, qc = -1;
    for (int i = 0; i < 3; ++i) qa += u[i] * u[i] / (ax[i] * ax[i]), qb += 2 * o[i] * u[i] / (ax[i] * ax[i]), qc += o[i] * o[i] / (ax[i] * ax[i]);
    return SHRaySample{(-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa), 1};
  };
  SHTemplateOptions opt;
  opt.degree = 12, opt.nodes = 0;
  std::shared_ptr<ShapeTemplate> t;
  ASSERT_EQ(SHTemplateCreateFromSource(src, opt, &t, nullptr), 0);
  Mesh m;
  ASSERT_EQ(SHSurfaceMesh(*static_cast<const SHGeometry *>(t->geometry.get()), 5, &m), 0);
  EXPECT_EQ(MeshOpenEdges(m), 0u);
  const double V = 4 * M_PI / 3 * 6e-9;
  EXPECT_NEAR(MeshVolume(m), V, 0.005 * V);
  EXPECT_NEAR(t->volume, V, 0.002 * V);
}

TEST(RFSH, KolmogorovSmirnov)
{
  std::vector<double> a, b;
  for (int i = 0; i < 50; ++i) a.push_back(i), b.push_back(i + 100);
  double D, p;
  KolmogorovSmirnov(a, a, &D, &p);
  EXPECT_EQ(D, 0.0);
  EXPECT_EQ(p, 1.0);
  KolmogorovSmirnov(a, b, &D, &p);
  EXPECT_EQ(D, 1.0);
  EXPECT_LT(p, 1e-15);
  // The 5 % critical value of the Kolmogorov distribution, lambda = 1.358 (large samples).
  std::vector<double> x, y;
  const int           n = 20000, shift = (int)std::lround(1.358 / std::sqrt(n / 2.0) * n);
  for (int i = 0; i < n; ++i) x.push_back(i), y.push_back(i + shift);
  KolmogorovSmirnov(x, y, &D, &p);
  EXPECT_NEAR(p, 0.05, 0.003);
  // Same distribution, different draws: p is large on average (uniform under the null).
  std::mt19937_64 rng(4);
  std::normal_distribution<double> N;
  double psum = 0;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> u(80), v(300);
    for (auto &q : u) q = N(rng);
    for (auto &q : v) q = N(rng);
    KolmogorovSmirnov(u, v, &D, &p);
    psum += p;
  }
  EXPECT_NEAR(psum / 200, 0.5, 0.06);
}

// A population of SH ellipsoids with known axis statistics in a library; RF-SH must reproduce
// the mean and covariance of their coefficient vectors, with a singular covariance (n < K).
TEST(RFSH, MeanAndCovarianceAreReproduced)
{
  ASSERT_EQ(ReefInitializePackage(), 0);
  std::mt19937_64                        rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<ShapeLibraryEntry>         es;
  for (int i = 0; i < 20; ++i) {
    const double ax[3] = {3e-3 * (1 + 0.3 * U(rng)), 2e-3 * (1 + 0.3 * U(rng)), 1.2e-3 * (1 + 0.3 * U(rng))};
    SHSource     src;
    src.what = "ellipsoid", src.extent = 2e-3;
    src.ray  = [ax](const double o[3], const double u[3]) {
      double qa = 0, qb = 0, qc = -1;
      for (int k = 0; k < 3; ++k) qa += u[k] * u[k] / (ax[k] * ax[k]), qb += 2 * o[k] * u[k] / (ax[k] * ax[k]), qc += o[k] * o[k] / (ax[k] * ax[k]);
      return SHRaySample{(-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa), 1};
    };
    SHTemplateOptions opt;
    opt.degree = 4, opt.nodes = 0, opt.name = "e" + std::to_string(i);
    std::shared_ptr<ShapeTemplate> t;
    ASSERT_EQ(SHTemplateCreateFromSource(src, opt, &t, nullptr), 0);
    ShapeLibraryEntry e;
    ASSERT_EQ(SHLibraryEntry(*t, &e), 0);
    es.push_back(e);
  }
  ASSERT_EQ(ShapeLibraryWrite(Tmp("ell.h5"), es, {}), 0);
  RFSHOptions opt, used;
  opt.morph = false, opt.nodes = 0;
  std::vector<RFSHGrain> src, gen;
  ASSERT_EQ(RFSHReadSource(Tmp("ell.h5"), opt, &src, &used), 0);
  EXPECT_EQ(used.degree, 4);
  ASSERT_EQ(src.size(), 20u);
  // Unit equivalent radius: a_0^0 Y_0^0 is about 1 for every grain.
  for (auto &g : src) EXPECT_NEAR(g.v[0] * Y00, 1.0, 0.1);
  RFSHModel M;
  ASSERT_EQ(RFSHBuildModel(src, used, &M), 0);
  EXPECT_LE(M.rank, 19); // at most n - 1 significant components
  // Both draws keep the source's mean and covariance (the kde draw by its 1/sqrt(1+h^2) rescaling).
  for (const char *draw : {"gaussian", "kde"}) {
    SCOPED_TRACE(draw);
    RFSHOptions od = used;
    od.draw        = draw;
    PetscInt rej;
    ASSERT_EQ(RFSHSample(M, od, 600, 5, "g", &gen, &rej), 0);
    EXPECT_EQ(rej, 0);
    const int       K = (int)M.mean.size();
    Eigen::MatrixXd Xs(20, K), Xg(600, K);
    for (int i = 0; i < 20; ++i) Xs.row(i) = src[i].v.transpose();
    for (int i = 0; i < 600; ++i) Xg.row(i) = gen[i].v.transpose();
    const Eigen::VectorXd ms = Xs.colwise().mean(), mg = Xg.colwise().mean();
    Xs.rowwise() -= ms.transpose(), Xg.rowwise() -= mg.transpose();
    const Eigen::MatrixXd Ss = Xs.transpose() * Xs / 19.0, Sg = Xg.transpose() * Xg / 599.0;
    // Mean within 4 standard errors, covariance within the sampling error of 600 draws.
    for (int k = 0; k < K; ++k) EXPECT_LE(std::fabs(mg[k] - ms[k]), 4 * std::sqrt(Ss(k, k) / 600) + 1e-12) << k;
    EXPECT_LT((Sg - Ss).norm() / Ss.norm(), 0.15);
    // Generated sizes follow the source's (kernel density in log d): same median within 10 %.
    std::vector<double> ds, dg;
    for (auto &g : src) ds.push_back(g.d_eq);
    for (auto &g : gen) dg.push_back(g.d_eq);
    std::sort(ds.begin(), ds.end()), std::sort(dg.begin(), dg.end());
    EXPECT_NEAR(dg[300] / ds[10], 1.0, 0.1);
  }
  const int       K = (int)M.mean.size();
  Eigen::MatrixXd Xs(20, K);
  for (int i = 0; i < 20; ++i) Xs.row(i) = src[i].v.transpose();
  Xs.rowwise() -= Xs.colwise().mean();
  const Eigen::MatrixXd Ss = Xs.transpose() * Xs / 19.0;
  // Shrinkage: full rank, same diagonal as the sample covariance.
  RFSHOptions o2 = used;
  o2.covariance  = "shrinkage";
  RFSHModel M2;
  ASSERT_EQ(RFSHBuildModel(src, o2, &M2), 0);
  EXPECT_EQ(M2.rank, K);
  EXPECT_GT(M2.shrinkage, 0);
  const Eigen::MatrixXd C2 = M2.L * M2.L.transpose();
  for (int k = 0; k < K; ++k) EXPECT_NEAR(C2(k, k), Ss(k, k), 1e-9 * Ss.diagonal().maxCoeff() + 1e-12);
  // Cholesky of the singular covariance: refused with the remedy named.
  o2.covariance    = "cholesky";
  const std::string e = ErrorOf([&] { return RFSHBuildModel(src, o2, &M2); });
  EXPECT_NE(e.find("singular"), std::string::npos) << e;
  EXPECT_NE(e.find("-rfsh_covariance pca"), std::string::npos) << e;
}
