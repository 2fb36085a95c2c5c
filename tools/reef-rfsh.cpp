static char help[] = "RF-SH virtual grains: new SH grains with the statistics of a source population (paper section 4, docs/rfsh.md).\n\
  -source SRC          SH shape library (.h5: reef-ct -ct_sh_degree, reef-shfit, reef-rfsh) or folder of closed .stl/.ply meshes (m)\n\
  -n N                 grains to generate\n\
  -seed S              seed of the draws\n\
  -o GEN.h5            shape library of the generated grains (type sh, provenance rfsh)\n\
  -summary OUT.json    n_source, n_generated, n_rejected, ks, source, generated, nearest-neighbour distances\n\
  -mesh_dir DIR        one closed STL per generated grain, DIR/<name>.stl, metres, centred on its centroid\n\
  -source_mesh_dir DIR the source grains' SH surfaces the same way (for galleries)\n\
  -mesh_level L        icosphere subdivisions of those meshes (default 4: 5120 triangles)\n\
  -rfsh_shrink 1|auto|k, -rfsh_covariance pca|shrinkage|cholesky, -rfsh_pca_energy, -rfsh_draw gaussian|kde, -rfsh_kde_bandwidth, -rfsh_size_dist, -rfsh_min_radius,\n\
  -rfsh_morph_voxels, -rfsh_skip_invalid, -shape_sh_degree N (default: the source's, 10 for meshes), -shape_sh_nodes\n";

#include <reef/reef.hpp>
#include <reef/rfsh.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <sys/stat.h>
#include <unistd.h>

using namespace reef;

// An output path must lie in an existing, writable folder before any work starts.
static PetscErrorCode CheckOut(const char opt[], const std::string &path)
{
  PetscFunctionBeginUser;
  if (path.empty()) PetscFunctionReturn(0);
  const size_t      s   = path.find_last_of('/');
  const std::string dir = s == std::string::npos ? "." : (s == 0 ? "/" : path.substr(0, s));
  struct stat       st;
  PetscCheck(stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "%s %s: folder %s does not exist", opt, path.c_str(), dir.c_str());
  PetscCheck(access(dir.c_str(), W_OK) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "%s %s: folder %s is not writable", opt, path.c_str(), dir.c_str());
  PetscFunctionReturn(0);
}

static nlohmann::json Quantiles(std::vector<double> d)
{
  std::sort(d.begin(), d.end());
  auto q = [&](double f) { return d.empty() ? 0.0 : d[std::min(d.size() - 1, (size_t)(f * (d.size() - 1) + 0.5))]; };
  return {{"min", q(0)}, {"p05", q(0.05)}, {"median", q(0.5)}, {"p95", q(0.95)}, {"max", q(1)}};
}

static PetscErrorCode Run()
{
  char      src[PETSC_MAX_PATH_LEN] = "", out[PETSC_MAX_PATH_LEN] = "", sum[PETSC_MAX_PATH_LEN] = "", mdir[PETSC_MAX_PATH_LEN] = "", sdir[PETSC_MAX_PATH_LEN] = "";
  PetscInt  n = 100, seed = 1, level = 4;
  PetscBool set;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "reef-rfsh options", "reef-rfsh");
  PetscCall(PetscOptionsString("-source", "SH shape library or folder of meshes", "reef-rfsh", src, src, sizeof src, &set));
  PetscCall(PetscOptionsInt("-n", "Grains to generate", "reef-rfsh", n, &n, NULL));
  PetscCall(PetscOptionsInt("-seed", "Seed", "reef-rfsh", seed, &seed, NULL));
  PetscCall(PetscOptionsString("-o", "Shape library to write", "reef-rfsh", out, out, sizeof out, NULL));
  PetscCall(PetscOptionsString("-summary", "JSON summary", "reef-rfsh", sum, sum, sizeof sum, NULL));
  PetscCall(PetscOptionsString("-mesh_dir", "Folder for one STL per generated grain", "reef-rfsh", mdir, mdir, sizeof mdir, NULL));
  PetscCall(PetscOptionsString("-source_mesh_dir", "Folder for one STL per source grain", "reef-rfsh", sdir, sdir, sizeof sdir, NULL));
  PetscCall(PetscOptionsInt("-mesh_level", "Icosphere subdivisions of the meshes", "reef-rfsh", level, &level, NULL));
  PetscOptionsEnd();
  PetscCheck(src[0], PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "reef-rfsh needs -source LIB.h5 or a folder of meshes (see -help)");
  PetscCheck(n >= 1 && n <= 10000000, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-n %" PetscInt_FMT "; valid counts are 1 .. 10^7", n);
  PetscCheck(seed >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-seed %" PetscInt_FMT " must be >= 0", seed);
  PetscCheck(level >= 0 && level <= 6, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-mesh_level %" PetscInt_FMT "; valid levels are 0..6", level);
  PetscCall(CheckOut("-o", out));
  PetscCall(CheckOut("-summary", sum));
  for (auto [opt, dir] : {std::make_pair("-mesh_dir", mdir), std::make_pair("-source_mesh_dir", sdir)}) {
    struct stat st;
    if (!dir[0]) continue;
    if (stat(dir, &st) != 0) PetscCheck(mkdir(dir, 0777) == 0, PETSC_COMM_WORLD, PETSC_ERR_FILE_OPEN, "%s %s: cannot create the folder", opt, dir);
    else PetscCheck(S_ISDIR(st.st_mode) && access(dir, W_OK) == 0, PETSC_COMM_WORLD, PETSC_ERR_FILE_OPEN, "%s %s is not a writable folder", opt, dir);
  }
  RFSHOptions opt, used;
  PetscCall(RFSHOptionsFromOptions(PETSC_COMM_WORLD, NULL, &opt));

  std::vector<RFSHGrain> source, gen;
  RFSHModel              model;
  PetscInt               rejected = 0;
  PetscCall(RFSHReadSource(src, opt, &source, &used));
  PetscCall(RFSHBuildModel(source, used, &model));
  PetscCall(RFSHSample(model, used, n, (std::uint64_t)seed, "rfsh", &gen, &rejected));

  if (out[0]) {
    ShapeLibraryWriter w;
    PetscCall(w.Open(out, {{"source", src}, {"generator", "reef-rfsh"}}));
    for (auto &g : gen) {
      ShapeLibraryEntry e;
      PetscCall(RFSHEntry(g, src, seed, &e));
      PetscCall(w.Add(e));
    }
    PetscCall(w.Close());
  }
  for (auto [dir, set] : {std::make_pair(mdir, &gen), std::make_pair(sdir, &source)}) {
    if (!dir[0]) continue;
    for (auto &g : *set) {
      Mesh m;
      PetscCall(SHSurfaceMesh(*static_cast<const SHGeometry *>(g.t->geometry.get()), (int)level, &m));
      PetscCall(MeshWriteSTL(std::string(dir) + "/" + g.name + ".stl", m));
    }
  }

  nlohmann::json j, ks;
  auto           rows = [](const std::vector<RFSHGrain> &gs) {
    nlohmann::json a = nlohmann::json::array();
    for (auto &g : gs)
      a.push_back({{"name", g.name}, {"volume", g.m.apparent_volume}, {"equivalent_diameter", g.m.equivalent_diameter}, {"a_yx", g.m.a_yx}, {"a_zx", g.m.a_zx},
                   {"sphericity", g.m.sphericity}, {"roundness", g.m.roundness}, {"sh_equivalent_diameter", g.d_eq}});
    return a;
  };
  const char *keys[] = {"equivalent_diameter", "a_yx", "a_zx", "sphericity", "roundness"};
  for (int k = 0; k < 5; ++k) {
    std::vector<double> a, b;
    auto                pick = [&](const Morphology &m) { return k == 0 ? m.equivalent_diameter : k == 1 ? m.a_yx : k == 2 ? m.a_zx : k == 3 ? m.sphericity : m.roundness; };
    for (auto &g : source) a.push_back(pick(g.m));
    for (auto &g : gen) b.push_back(pick(g.m));
    double D, p;
    KolmogorovSmirnov(a, b, &D, &p);
    ks[keys[k]] = {{"D", D}, {"p", p}};
  }
  const std::vector<double> dg = RFSHNearest(gen, source, false), ds = RFSHNearest(source, source, true);
  j["n_source"]    = source.size();
  j["n_generated"] = gen.size();
  j["n_rejected"]  = rejected;
  j["skipped_source"] = used.skipped;
  j["ks"]          = ks;
  j["source"]      = rows(source);
  j["generated"]   = rows(gen);
  j["degree"]      = model.degree;
  j["coefficients"] = (int)model.mean.size();
  j["shrink"]      = model.shrink;
  j["covariance"]  = {{"method", model.covariance}, {"rank", model.rank}, {"shrinkage", model.shrinkage}};
  j["draw"]        = {{"method", opt.draw}, {"bandwidth", opt.draw == "kde" ? opt.kde_bandwidth : 0.0}};
  j["nearest"]     = {{"generated_to_source", dg}, {"source_to_source", ds}, {"generated_to_source_quantiles", Quantiles(dg)}, {"source_to_source_quantiles", Quantiles(ds)}};
  // Low-degree coefficients (n <= 3) of every grain, for the correlation figure.
  const int      K3  = std::min<int>(16, (int)model.mean.size());
  nlohmann::json low = {{"source", nlohmann::json::array()}, {"generated", nlohmann::json::array()}};
  for (auto &g : source) low["source"].push_back(std::vector<double>(g.v.data(), g.v.data() + K3));
  for (auto &g : gen) low["generated"].push_back(std::vector<double>(g.v.data(), g.v.data() + K3));
  j["low_degree_vectors"] = low;
  if (sum[0]) PetscCall(WriteFileAtomic(PETSC_COMM_WORLD, sum, j.dump(1) + "\n"));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "reef-rfsh: %zu source grains (degree %d, shrink %g, %s rank %d), %zu generated, %d rejected\n", source.size(), model.degree,
                        model.shrink, model.covariance.c_str(), model.rank, gen.size(), (int)rejected));
  for (int k = 0; k < 5; ++k)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  KS %-20s D %.3f p %.3g\n", keys[k], ks[keys[k]]["D"].get<double>(), ks[keys[k]]["p"].get<double>()));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "  nearest source in coefficient space: generated min %.3g median %.3g; source's own median %.3g\n", Quantiles(dg)["min"].get<double>(),
                        Quantiles(dg)["median"].get<double>(), Quantiles(ds)["median"].get<double>()));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(FileOptionRegister("-o", FileRole::Out)); // checked with the run's other files
  PetscCall(FileOptionRegister("-source", FileRole::In));
  PetscCall(ReefInitialize(&argc, &argv, NULL, help));
  PetscCall(Run());
  PetscCall(ReefFinalize());
  return 0;
}
