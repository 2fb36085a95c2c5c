// The geometry layer (include/reef/geom.hpp) under CT, LS, SH and the generators:
// mesh readers and writers and the closed-surface check, the level-set inputs
// checked at reading, and the SH surface mesh. Built in every configuration;
// the parts of a shape kind that is not built are left out.
#include <reef/geom.hpp>
#if REEF_TEST_HAVE_LS
  #include <reef/ls.hpp>
#endif
#if REEF_TEST_HAVE_SH
  #include <reef/sh.hpp>
#endif

#include <gtest/gtest.h>
#include "testfiles.hpp"

#include <cmath>

using namespace reef;
using test::ErrorOf;
using test::WriteText;

namespace {

std::string Tmp(const std::string &name) { return test::TmpPath("reef_geom", name); }

const char *CUBE_OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                       "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

} // namespace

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
#if REEF_TEST_HAVE_LS
  e = ErrorOf([&] {
    Mesh o;
    PetscCall(LSMeshRead(PETSC_COMM_SELF, Tmp("open.obj"), &o));
    return PetscErrorCode(0);
  });
  EXPECT_NE(e.find("open.obj (-shape_ls_file) is open"), std::string::npos) << e;
#else
  e = ErrorOf([&] {
    Mesh o;
    PetscCall(MeshRead(Tmp("open.obj"), "-shape_ls_file", &o));
    return MeshCheckClosed(o, Tmp("open.obj"), "-shape_ls_file");
  });
  EXPECT_NE(e.find("is open"), std::string::npos) << e;
#endif
  std::string nan(CUBE_OBJ);
  nan.replace(nan.find("v 1 1 1"), 7, "v 1 nan 1");
  WriteText(Tmp("nan.obj"), nan);
  e = ErrorOf([&] { return MeshRead(Tmp("nan.obj"), "-shape_ls_file", &m); });
  EXPECT_NE(e.find("not three finite numbers"), std::string::npos) << e;
}

#if REEF_TEST_HAVE_LS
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
#endif

#if REEF_TEST_HAVE_SH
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
#endif
