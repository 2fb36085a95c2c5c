// Shape-library files and the RF-SH statistics (the geometry layer: tests/unit/geom).
#include <reef/ls.hpp>
#include <reef/rfsh.hpp>
#include <reef/sim.hpp>
#include <reef/templatecache.hpp>

#include <gtest/gtest.h>
#include "options_guard.hpp"
#include "testfiles.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <unistd.h>

using namespace reef;
using test::ErrorOf;
using test::WriteText;

namespace {

std::string Tmp(const std::string &name) { return test::TmpPath("reef_rfsh", name); }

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

} // namespace

TEST(ShapeLibrary, RoundTripAndLoadWithWeights)
{
  test::OptionsGuard opts;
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

// The cache of LS templates (include/reef/templatecache.hpp): its key follows every build
// option and the entries' data, and a stored template reads back bit for bit.
TEST(TemplateCache, KeyFollowsBuildOptionsAndData)
{
  std::vector<ShapeLibraryEntry> es = {SphereSH("a", 2e-3, 4, 1.0), SphereSH("b", 1.5e-3, 4, 2.0)};
  auto ptrs = [&]() { return std::vector<const ShapeLibraryEntry *>{&es[0], &es[1]}; };
  LSBuildSpec sp;
  const std::string k0 = TemplateCacheKeyLS(sp, ptrs());
  EXPECT_EQ(k0.size(), 32u);
  EXPECT_EQ(TemplateCacheKeyLS(sp, ptrs()), k0);
  LSBuildSpec o = sp;
  o.nodes.n = 5000;
  EXPECT_NE(TemplateCacheKeyLS(o, ptrs()), k0);
  o = sp, o.cells = 30;
  EXPECT_NE(TemplateCacheKeyLS(o, ptrs()), k0);
  o = sp, o.spacing = 1e-4;
  EXPECT_NE(TemplateCacheKeyLS(o, ptrs()), k0);
  o = sp, o.nodes.voids = LSVoidNodes::All;
  EXPECT_NE(TemplateCacheKeyLS(o, ptrs()), k0);
  o = sp, o.build_spacing = 5e-5;
  EXPECT_NE(TemplateCacheKeyLS(o, ptrs()), k0);
  // Storage precision is applied on loading, and weights are not part of a template.
  o = sp, o.precision = LSPrecision::Float;
  EXPECT_EQ(TemplateCacheKeyLS(o, ptrs()), k0);
  es[1].weight = 7;
  EXPECT_EQ(TemplateCacheKeyLS(sp, ptrs()), k0);
  es[1].sh_coeffs[3] = 1e-9;
  EXPECT_NE(TemplateCacheKeyLS(sp, ptrs()), k0);
  es[1].sh_coeffs[3] = 0, es[1].name = "c";
  EXPECT_NE(TemplateCacheKeyLS(sp, ptrs()), k0);
  // Places.
  EXPECT_EQ(TemplateCachePath("d/lib.h5", "", k0), "d/lib.templates-" + k0.substr(0, 16) + ".h5");
  EXPECT_EQ(TemplateCachePath("d/lib.h5", "none", k0), "");
  EXPECT_EQ(TemplateCachePath("d/lib.h5", "/x/", k0), "/x/lib.templates-" + k0.substr(0, 16) + ".h5");
  EXPECT_EQ(TemplateCachePath("d/lib.h5", "/x/c.h5", k0), "/x/c.h5");
}

TEST(TemplateCache, RoundTripBitForBitAndRefusals)
{
  LSBuildSpec sp;
  sp.from = "sphere", sp.radius = 1e-3, sp.hollow = 4e-4, sp.cells = 10, sp.nodes.n = 200, sp.nodes.voids = LSVoidNodes::All;
  std::vector<LSTemplateParts> parts(2);
  ASSERT_EQ(LSTemplateBuildParts(PETSC_COMM_SELF, sp, &parts[0]), 0);
  sp.radius = 1.2e-3, sp.hollow = 0;
  ASSERT_EQ(LSTemplateBuildParts(PETSC_COMM_SELF, sp, &parts[1]), 0);
  const std::string f = Tmp("cache.h5"), key(32, 'a');
  ASSERT_EQ(TemplateCacheWrite(f, key, parts), 0);
  std::vector<LSTemplateParts> back;
  ASSERT_EQ(TemplateCacheRead(f, key, 2, &back), 0);
  ASSERT_EQ(back.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const LSTemplateParts &a = parts[i], &b = back[i];
    EXPECT_EQ(std::memcmp(a.grid.n, b.grid.n, sizeof a.grid.n), 0);
    EXPECT_EQ(std::memcmp(a.grid.origin, b.grid.origin, sizeof a.grid.origin), 0);
    EXPECT_EQ(a.grid.h, b.grid.h);
    EXPECT_EQ(a.grid.inv_h, b.grid.inv_h);
    EXPECT_EQ(a.grid.lip, b.grid.lip);
    EXPECT_TRUE(a.grid.v == b.grid.v);
    EXPECT_TRUE(a.mp.inertia == b.mp.inertia && a.mp.axes == b.mp.axes && a.mp.principal == b.mp.principal);
    EXPECT_EQ(a.mp.volume, b.mp.volume);
    EXPECT_EQ(a.mp.voids, b.mp.voids);
    EXPECT_EQ(a.bounding_radius, b.bounding_radius);
    EXPECT_EQ(a.carried, b.carried);
    EXPECT_EQ(a.nodes.rho, b.nodes.rho);
    EXPECT_TRUE(a.nodes.x == b.nodes.x && a.nodes.y == b.nodes.y && a.nodes.z == b.nodes.z && a.nodes.w == b.nodes.w && a.nodes.xyzw == b.nodes.xyzw);
    ASSERT_EQ(a.nodes.clusters.size(), b.nodes.clusters.size());
    for (size_t c = 0; c < a.nodes.clusters.size(); ++c)
      EXPECT_TRUE(a.nodes.clusters[c].begin == b.nodes.clusters[c].begin && a.nodes.clusters[c].end == b.nodes.clusters[c].end &&
                  a.nodes.clusters[c].r == b.nodes.clusters[c].r && std::memcmp(a.nodes.clusters[c].c, b.nodes.clusters[c].c, sizeof(double) * 3) == 0);
  }
  EXPECT_EQ(parts[0].mp.voids, 1);
  // Another key, another count, a file that is not a cache: refused with the path named.
  std::string e = ErrorOf([&] { return TemplateCacheRead(f, std::string(32, 'b'), 2, &back); });
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("key"), std::string::npos) << e;
  e = ErrorOf([&] { return TemplateCacheRead(f, key, 3, &back); });
  EXPECT_NE(e.find("holds 2 templates"), std::string::npos) << e;
  WriteText(Tmp("junk.h5"), "not hdf5");
  e = ErrorOf([&] { return TemplateCacheRead(Tmp("junk.h5"), key, 2, &back); });
  EXPECT_NE(e.find(Tmp("junk.h5")), std::string::npos) << e;
  // No temporary is left beside the file.
  EXPECT_NE(access((f + ".tmp." + std::to_string((long long)getpid())).c_str(), F_OK), 0);
}
