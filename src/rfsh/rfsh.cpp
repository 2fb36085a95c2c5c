// RF-SH virtual grains: sources, their normalised coefficient vectors, the mean
// and covariance factor, sampling with rejection, descriptors, KS statistics.
#include <reef/rfsh.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <numeric>
#include <sys/stat.h>

namespace reef {

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

const double Y00 = 0.28209479177387814; // 1 / sqrt(4 pi)

// Radius of the body-frame surface along unit v from the centroid (one crossing expected).
SHRaySample BodyRay(const ShapeTemplate &t, const double v[3])
{
  const double o[3] = {0, 0, 0};
  return SdfRay([&](const double p[3]) { return t.sdf(t, p, nullptr); }, o, v, 1.5 * t.bounding_radius, 1e-3 * t.equivalent_diameter);
}

// Fits the body-frame surface of t about its centroid, mirrored by the signs s and shrunk by k
// along x: y = diag(k, 1, 1) diag(s) x.
PetscErrorCode CanonicalFit(const ShapeTemplate &t, const std::string &name, int N, const double s[3], double k, SHCoeffs *c)
{
  PetscFunctionBegin;
  auto           fn = [&](const double w[3]) {
    double v[3] = {w[0] / k, w[1], w[2]};
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int a = 0; a < 3; ++a) v[a] /= l;                   // v': canonical body direction
    const double vb[3] = {s[0] * v[0], s[1] * v[1], s[2] * v[2]}; // body direction
    SHRaySample  r     = BodyRay(t, vb);
    if (r.r > 0) r.r *= std::sqrt(k * k * v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); // |y| = t |K v'|
    return r;
  };
  SHFitReport    rep;
  PetscErrorCode ierr;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = SHFitRadial(fn, N, 0, c, &rep);
  PetscCall(PetscPopErrorHandler());
  PetscCheck(!ierr, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "RF-SH source grain %s is not star-shaped about its centroid: %d of %d rays from the centroid cross its surface more than once (first along %.3f %.3f %.3f); "
             "RF-SH needs a radius function about the centroid",
             name.c_str(), rep.bad_rays, rep.rays, rep.worst_dir[0], rep.worst_dir[1], rep.worst_dir[2]);
  PetscFunctionReturn(0);
}

// Third moment of the solid along each body axis from the radial function (int x_a^3 dV = int u_a^3 r^6 / 6 dOmega).
void ThirdMoments(const SHCoeffs &c, double m3[3])
{
  SHGeometry        G;
  SHGeometryOptions go;
  go.bound_ntheta = 8;
  SHGeometryCreate(c, nullptr, nullptr, go, &G);
  std::vector<double> gx, gw;
  const int           nq = 32;
  GaussLegendre(nq, gx, gw);
  m3[0] = m3[1] = m3[2] = 0;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < 2 * nq; ++j) {
      const double st = std::sqrt(1 - gx[i] * gx[i]), ph = M_PI * j / nq, u[3] = {st * std::cos(ph), st * std::sin(ph), gx[i]};
      double       gR[3];
      const double r = SHRadialExact(G, u, gR), w = gw[i] * M_PI / nq * std::pow(r, 6) / 6;
      for (int a = 0; a < 3; ++a) m3[a] += w * u[a] * u[a] * u[a];
    }
}

// Semi-axes of the equivalent ellipsoid from principal moments per unit density.
void EllipsoidAxes(const ShapeTemplate &t, double ax[3])
{
  const double s = t.inertia.sum();
  for (int a = 0; a < 3; ++a) ax[a] = std::sqrt(std::max(0.0, 5 * (s - 2 * t.inertia[a]) / (2 * t.volume)));
}

bool IsMeshFile(const std::string &f)
{
  const size_t d = f.find_last_of('.');
  if (d == std::string::npos) return false;
  std::string e = f.substr(d + 1);
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == "stl" || e == "ply" || e == "obj" || e == "off";
}

SHTemplateOptions TemplateOptions(int degree, PetscInt nodes, const std::string &name)
{
  SHTemplateOptions o;
  o.degree = degree;
  o.nodes  = nodes;
  o.name   = name;
  return o;
}

} // namespace

PetscErrorCode RFSHMorphology(const ShapeTemplate &t, int voxels, Morphology *m)
{
  PetscFunctionBegin;
  PetscCheck(t.kind == ShapeKind::Harmonic, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "RF-SH descriptors need an SH template, %s is %s", t.name.c_str(), t.type.c_str());
  const SHGeometry &G = *static_cast<const SHGeometry *>(t.geometry.get());
  const double      h = t.equivalent_diameter / voxels;
  Mask              M;
  Index3            n;
  for (int a = 0; a < 3; ++a) n[a] = (std::int64_t)std::ceil((G.hi[a] - G.lo[a]) / h) + 4;
  PetscCall(ShapeCheckAllocation((double)n[0] * n[1] * n[2], "Voxelisation of " + t.name));
  PetscCallCXX(M.resize(n, 0));
  M.h = h;
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i) {
        const double p[3] = {G.lo[0] + (i - 1.5) * h, G.lo[1] + (j - 1.5) * h, G.lo[2] + (k - 1.5) * h};
        double       g[3];
        M.v[(size_t)M.idx(i, j, k)] = SHSdf(G, p, g) > 0;
      }
  MorphOptions o;
  o.pores = false;
  PetscCall(MorphCompute(M, nullptr, o, m, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode RFSHGrainFromVector(const RFSHModel &model, const RFSHOptions &opt, const Vec &v, double d, RFSHGrain *g, bool *ok)
{
  PetscFunctionBegin;
  SHCoeffs c;
  c.degree = model.degree;
  c.a.assign(v.data(), v.data() + v.size());
  const double A[9] = {model.shrink, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0};
  *ok = false;
  if (!(c.a[0] > 0)) PetscFunctionReturn(0);
  SHGeometry        G;
  SHGeometryOptions go;
  go.bound_ntheta = 16;
  PetscCall(SHGeometryCreate(c, A, o, go, &G));
  if (!(SHMinRadius(G) > opt.min_radius * c.a[0] * Y00)) PetscFunctionReturn(0); // not a star-shaped closed surface (or pinched)
  SHMassProperties mp;
  PetscCall(SHComputeMassProperties(G, 0, &mp));
  if (!(mp.volume > 0)) PetscFunctionReturn(0);
  const double s = 0.5 * d / std::cbrt(3 * mp.volume / (4 * M_PI));
  for (double &x : c.a) x *= s;
  PetscCall(SHTemplateCreate(c, A, o, TemplateOptions(model.degree, opt.nodes, g->name), false, &g->t));
  g->v    = v;
  g->d_eq = g->t->equivalent_diameter;
  if (opt.morph) PetscCall(RFSHMorphology(*g->t, opt.morph_voxels, &g->m));
  *ok = true;
  PetscFunctionReturn(0);
}

PetscErrorCode RFSHReadSource(const std::string &src, const RFSHOptions &opt0, std::vector<RFSHGrain> *grains, RFSHOptions *used)
{
  PetscFunctionBegin;
  RFSHOptions opt = opt0;
  struct stat st;
  PetscCheck(!src.empty() && stat(src.c_str(), &st) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN,
             "-source %s does not exist; give an SH shape library (.h5) or a folder of .stl/.ply meshes", src.c_str());
  std::vector<std::pair<std::string, std::shared_ptr<ShapeTemplate>>> t0; // name, grain in its principal frame
  if (S_ISDIR(st.st_mode)) {
    std::vector<std::string> files;
    DIR                     *d = opendir(src.c_str());
    PetscCheck(d, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-source %s: cannot read the folder", src.c_str());
    for (dirent *e; (e = readdir(d));)
      if (IsMeshFile(e->d_name)) files.push_back(e->d_name);
    closedir(d);
    std::sort(files.begin(), files.end());
    PetscCheck(!files.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-source %s holds no mesh (.stl, .ply, .obj, .off): an empty source has no statistics", src.c_str());
    for (auto &f : files) {
      const std::string path = src + "/" + f, name = f.substr(0, f.find_last_of('.'));
      Mesh              mesh;
      PetscCall(TriMeshRead(path, &mesh));
      for (double &x : mesh.x) x *= opt.mesh_scale;
      SHMassProperties mp;
      TriMeshMassProperties(mesh, &mp);
      PetscCheck(mp.volume > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "RF-SH source grain %s (%s) encloses no volume", name.c_str(), path.c_str());
      auto     m = std::make_shared<Mesh>(std::move(mesh));
      SHSource s;
      s.what = "RF-SH source grain " + name + " (" + path + ")";
      std::copy(mp.centroid, mp.centroid + 3, s.centre_guess);
      s.extent = std::cbrt(mp.volume);
      s.ray    = [m](const double o[3], const double u[3]) { return TriMeshRay(*m, o, u); };
      std::shared_ptr<ShapeTemplate> t;
      PetscCall(SHTemplateCreateFromSource(s, TemplateOptions(opt.degree, 0, name), &t, nullptr));
      t0.emplace_back(name, t);
    }
  } else {
    std::vector<ShapeLibraryEntry> es;
    PetscCall(ShapeLibraryRead(src, false, &es));
    int deg0 = -1;
    std::string first;
    std::vector<ShapeLibraryEntry> keep;
    for (auto &e : es) {
      if (!e.HasSH() && opt.skip_invalid) {
        opt.skipped.push_back(e.name);
        continue;
      }
      keep.push_back(e);
    }
    es.swap(keep);
    for (auto &e : es) {
      PetscCheck(e.HasSH(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                 "RF-SH source %s, group %s holds no SH coefficients (type %s): fit them with reef-ct -ct_sh_degree N or reef-shfit (reef-ct leaves them out of grains that are not star-shaped; -rfsh_skip_invalid skips such grains)",
                 src.c_str(), e.name.c_str(), e.type.c_str());
      if (deg0 < 0) deg0 = e.sh_degree, first = e.name;
      PetscCheck(e.sh_degree == deg0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                 "RF-SH source %s mixes SH degrees: group %s has degree %d, group %s degree %d; coefficient vectors of one population must share a degree", src.c_str(),
                 first.c_str(), deg0, e.name.c_str(), e.sh_degree);
    }
    if (opt.degree_set) {
      PetscCheck(opt.degree <= deg0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
                 "-shape_sh_degree %d is higher than the source supports: the grains of %s (e.g. group %s) have degree %d", opt.degree, src.c_str(), first.c_str(), deg0);
    } else opt.degree = deg0;
    for (auto &e : es) {
      SHCoeffs c;
      c.degree = e.sh_degree;
      c.a      = e.sh_coeffs;
      if (opt.degree < c.degree) c = c.truncated(opt.degree);
      std::shared_ptr<ShapeTemplate> t;
      PetscErrorCode                 ierr;
      PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
      ierr = SHTemplateCreate(c, e.sh_affine, e.sh_offset, TemplateOptions(opt.degree, 0, e.name), false, &t);
      PetscCall(PetscPopErrorHandler());
      PetscCheck(!ierr && t->volume > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "RF-SH source %s, group %s: its SH coefficients do not describe a closed surface with volume",
                 src.c_str(), e.name.c_str());
      t0.emplace_back(e.name, t);
    }
  }
  PetscCheck(t0.size() >= 3, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "RF-SH source %s holds %zu grains; a mean and a covariance need at least 3", src.c_str(), t0.size());
  // Shrink factor: auto = median minor/major semi-axis ratio of the equivalent ellipsoids.
  if (opt.shrink == 0) {
    std::vector<double> r;
    for (auto &p : t0) {
      double ax[3];
      EllipsoidAxes(*p.second, ax);
      r.push_back(ax[1] / ax[0]);
    }
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    opt.shrink = std::min(1.0, r[r.size() / 2]);
  }
  // Canonical vectors: centroid, principal frame, positive third moments, shrink, unit equivalent radius.
  RFSHModel fitmodel;
  fitmodel.degree = opt.degree, fitmodel.shrink = opt.shrink;
  grains->clear();
  for (auto &p : t0) {
    const double one[3] = {1, 1, 1};
    SHCoeffs     c1;
    PetscCall(CanonicalFit(*p.second, p.first, opt.degree, one, 1.0, &c1));
    double m3[3], s[3];
    ThirdMoments(c1, m3);
    for (int a = 0; a < 3; ++a) s[a] = m3[a] < 0 ? -1 : 1;
    SHCoeffs c;
    PetscCall(CanonicalFit(*p.second, p.first, opt.degree, s, opt.shrink, &c));
    const double R = 0.5 * p.second->equivalent_diameter;
    RFSHGrain    g;
    g.name = p.first;
    Vec v  = Eigen::Map<const Vec>(c.a.data(), (Eigen::Index)c.a.size()) / R;
    bool ok;
    PetscCall(RFSHGrainFromVector(fitmodel, opt, v, p.second->equivalent_diameter, &g, &ok));
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "RF-SH source grain %s: its canonical fit has a radius below -rfsh_min_radius %g of the mean", p.first.c_str(),
               opt.min_radius);
    grains->push_back(std::move(g));
  }
  if (used) *used = opt;
  PetscFunctionReturn(0);
}

PetscErrorCode RFSHBuildModel(const std::vector<RFSHGrain> &src, const RFSHOptions &opt, RFSHModel *M)
{
  PetscFunctionBegin;
  const Eigen::Index n = (Eigen::Index)src.size(), K = src[0].v.size();
  M->degree = opt.degree, M->shrink = opt.shrink, M->covariance = opt.covariance;
  Mat X(n, K);
  for (Eigen::Index i = 0; i < n; ++i) X.row(i) = src[(size_t)i].v.transpose();
  M->mean = X.colwise().mean().transpose();
  X.rowwise() -= M->mean.transpose();
  const Mat S = X.transpose() * X / double(n - 1);
  Eigen::SelfAdjointEigenSolver<Mat> es(S);
  const Vec lam = es.eigenvalues(); // ascending
  const double lmax = lam.maxCoeff();
  if (opt.covariance == "pca") {
    double total = 0;
    for (Eigen::Index j = 0; j < K; ++j) total += std::max(0.0, lam[j]);
    std::vector<Eigen::Index> keep;
    double acc = 0;
    for (Eigen::Index j = K - 1; j >= 0; --j) {
      if (!(lam[j] > 1e-12 * lmax)) break;
      if (opt.pca_energy < 1 && acc >= opt.pca_energy * total) break;
      keep.push_back(j), acc += lam[j];
    }
    M->L.resize(K, (Eigen::Index)keep.size());
    for (size_t q = 0; q < keep.size(); ++q) M->L.col((Eigen::Index)q) = es.eigenvectors().col(keep[q]) * std::sqrt(lam[keep[q]]);
    M->rank = (int)keep.size();
  } else if (opt.covariance == "shrinkage") {
    // Schaefer & Strimmer (2005) target D (diagonal): delta = sum_{i!=j} Var(s_ij) / sum_{i!=j} s_ij^2.
    double num = 0, den = 0;
    for (Eigen::Index a = 0; a < K; ++a)
      for (Eigen::Index b = 0; b < K; ++b) {
        if (a == b) continue;
        const Vec    w  = X.col(a).cwiseProduct(X.col(b));
        const double wm = w.mean();
        num += (double)n / std::pow(n - 1.0, 3) * (w.array() - wm).square().sum();
        den += S(a, b) * S(a, b);
      }
    const double delta = den > 0 ? std::clamp(num / den, 0.0, 1.0) : 1.0;
    Mat          T     = (1 - delta) * S;
    T.diagonal()       = S.diagonal();
    T.diagonal().array() += 1e-14 * S.trace() / K;
    Eigen::LLT<Mat> llt(T);
    PetscCheck(llt.info() == Eigen::Success, PETSC_COMM_SELF, PETSC_ERR_LIB, "RF-SH: the shrunk covariance is not positive definite (shrinkage %g)", delta);
    M->L         = llt.matrixL();
    M->rank      = (int)K;
    M->shrinkage = delta;
  } else if (opt.covariance == "cholesky") {
    Eigen::LLT<Mat> llt(S);
    PetscCheck(llt.info() == Eigen::Success && lam.minCoeff() > 1e-12 * lmax, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "RF-SH: the sample covariance of %d coefficients from %d grains is singular (rank at most %d; smallest eigenvalue %g of largest %g), so its Cholesky factor "
               "does not exist; use -rfsh_covariance pca (significant components) or shrinkage (toward the diagonal)",
               (int)K, (int)n, (int)n - 1, lam.minCoeff(), lmax);
    M->L    = llt.matrixL();
    M->rank = (int)K;
  } else SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-rfsh_covariance %s; valid values are pca, shrinkage, cholesky", opt.covariance.c_str());
  M->centred = X.transpose();
  M->sizes.clear();
  for (auto &g : src) M->sizes.push_back(g.d_eq);
  // Silverman's bandwidth of log d.
  std::vector<double> ld;
  for (double d : M->sizes) ld.push_back(std::log(d));
  const double mu = std::accumulate(ld.begin(), ld.end(), 0.0) / ld.size();
  double       sd = 0;
  for (double x : ld) sd += (x - mu) * (x - mu);
  sd = std::sqrt(sd / std::max<size_t>(1, ld.size() - 1));
  std::sort(ld.begin(), ld.end());
  const double iqr = ld[(3 * ld.size()) / 4] - ld[ld.size() / 4];
  M->log_bandwidth = 0.9 * std::min(sd, iqr > 0 ? iqr / 1.34 : sd) * std::pow((double)ld.size(), -0.2);
  PetscFunctionReturn(0);
}

PetscErrorCode RFSHSample(const RFSHModel &M, const RFSHOptions &opt, PetscInt n, std::uint64_t seed, const std::string &prefix, std::vector<RFSHGrain> *out, PetscInt *rejected)
{
  PetscFunctionBegin;
  std::mt19937_64                  rng(seed);
  std::normal_distribution<double> N01(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  // Size distribution.
  std::string kind = opt.size_dist;
  double      p1 = 0, p2 = 0;
  if (kind != "source") {
    const size_t c = kind.find(':');
    PetscCheck(c != std::string::npos && std::sscanf(kind.c_str() + c + 1, "%lf,%lf", &p1, &p2) == 2, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "-rfsh_size_dist %s; valid: source, lognormal:MEDIAN,SIGMA, uniform:DMIN,DMAX (m)", opt.size_dist.c_str());
    kind = kind.substr(0, c);
    PetscCheck((kind == "lognormal" && p1 > 0 && p2 >= 0) || (kind == "uniform" && p1 > 0 && p2 >= p1), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "-rfsh_size_dist %s; valid: lognormal:MEDIAN,SIGMA with MEDIAN > 0, SIGMA >= 0, or uniform:DMIN,DMAX with 0 < DMIN <= DMAX (m)", opt.size_dist.c_str());
  }
  // The source grain a kde draw starts from (< 0: none); its size goes with its shape.
  long parent = -1;
  auto size   = [&]() {
    if (kind == "lognormal") return p1 * std::exp(p2 * N01(rng));
    if (kind == "uniform") return p1 + (p2 - p1) * U(rng);
    const size_t j = parent >= 0 ? (size_t)parent : std::min(M.sizes.size() - 1, (size_t)(U(rng) * M.sizes.size()));
    return M.sizes[j] * std::exp(M.log_bandwidth * N01(rng));
  };
  PetscCheck(opt.draw == "gaussian" || opt.draw == "kde", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-rfsh_draw %s; valid values are gaussian, kde", opt.draw.c_str());
  const bool   kde = opt.draw == "kde";
  const double h = opt.kde_bandwidth, shrink_back = 1 / std::sqrt(1 + h * h);
  out->clear();
  *rejected = 0;
  const PetscInt limit = 50 * n + 200;
  Vec            z(M.rank);
  for (PetscInt i = 0; i < n; ++i) {
    RFSHGrain g;
    char      nm[64];
    std::snprintf(nm, sizeof nm, "%s%05d", prefix.c_str(), (int)i);
    g.name  = nm;
    bool ok = false;
    while (!ok) {
      for (int q = 0; q < M.rank; ++q) z[q] = N01(rng);
      Vec v;
      if (kde) { // Silverman's smoothed bootstrap: mean and covariance kept, the source's skew and outliers too
        parent = std::min<long>((long)M.centred.cols() - 1, (long)(U(rng) * M.centred.cols()));
        v      = M.mean + shrink_back * (M.centred.col(parent) + h * (M.L * z));
      } else v = M.mean + M.L * z;
      const double d = size();
      PetscCall(RFSHGrainFromVector(M, opt, v, d, &g, &ok));
      if (!ok) {
        ++*rejected;
        PetscCheck(*rejected < limit, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                   "RF-SH rejected %d draws for %d accepted grains: the source statistics give mostly surfaces with r(u) below -rfsh_min_radius %g of the mean",
                   (int)*rejected, (int)i, opt.min_radius);
      }
    }
    out->push_back(std::move(g));
  }
  PetscFunctionReturn(0);
}

void KolmogorovSmirnov(std::vector<double> a, std::vector<double> b, double *D, double *p)
{
  std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
  const double na = (double)a.size(), nb = (double)b.size();
  size_t       i = 0, j = 0;
  double       d = 0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::fabs(i / na - j / nb));
  }
  *D = d;
  const double en = std::sqrt(na * nb / (na + nb)), lam = (en + 0.12 + 0.11 / en) * d;
  // Q_KS(lambda) = 2 sum_{k>=1} (-1)^(k-1) exp(-2 k^2 lambda^2)
  double q = 0, sign = 1;
  for (int k = 1; k <= 200; ++k) {
    const double term = sign * 2 * std::exp(-2.0 * k * k * lam * lam);
    q += term, sign = -sign;
    if (std::fabs(term) < 1e-12 * std::fabs(q)) break;
  }
  *p = lam < 1e-3 ? 1.0 : std::clamp(q, 0.0, 1.0);
}

std::vector<double> RFSHNearest(const std::vector<RFSHGrain> &from, const std::vector<RFSHGrain> &to, bool self)
{
  std::vector<double> d;
  for (size_t i = 0; i < from.size(); ++i) {
    double best = 1e300;
    for (size_t j = 0; j < to.size(); ++j)
      if (!(self && i == j)) best = std::min(best, (from[i].v - to[j].v).norm());
    d.push_back(best);
  }
  return d;
}

PetscErrorCode RFSHEntry(const RFSHGrain &g, const std::string &source, long long seed, ShapeLibraryEntry *e)
{
  PetscFunctionBegin;
  PetscCall(SHLibraryEntry(*g.t, e));
  e->name       = g.name;
  e->provenance = "rfsh";
  e->source     = source;
  e->seed       = seed;
  e->weight     = 1;
  e->morph      = {{"a_yx", g.m.a_yx}, {"a_zx", g.m.a_zx}, {"sphericity", g.m.sphericity}, {"roundness", g.m.roundness}};
  PetscFunctionReturn(0);
}

PetscErrorCode RFSHOptionsFromOptions(MPI_Comm comm, const char prefix[], RFSHOptions *o)
{
  char      buf[256];
  PetscBool set;
  PetscInt  deg = o->degree, vox = o->morph_voxels;
  PetscFunctionBegin;
  PetscOptionsBegin(comm, prefix, "RF-SH virtual grains", "RFSH");
  PetscCall(PetscOptionsInt("-shape_sh_degree", "SH degree of the fit (mesh sources) or truncation (library sources; at most their degree)", "RFSH", deg, &deg, &set));
  if (set) o->degree = (int)deg, o->degree_set = true;
  PetscCheck(o->degree >= 1 && o->degree <= 30, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_degree %d; valid degrees are 1..30", prefix ? prefix : "", o->degree);
  PetscCall(PetscStrncpy(buf, "1", sizeof buf));
  PetscCall(PetscOptionsString("-rfsh_shrink", "Shrink of the major axis before the statistics: 1 (none), auto, or a factor in (0, 1)", "RFSH", buf, buf, sizeof buf, &set));
  if (set) {
    if (!std::strcmp(buf, "auto")) o->shrink = 0;
    else {
      char *end = nullptr;
      o->shrink = std::strtod(buf, &end);
      PetscCheck(end && *end == 0 && o->shrink > 0 && o->shrink <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_shrink %s; valid values are 1, auto or a number in (0, 1]",
                 prefix ? prefix : "", buf);
    }
  }
  PetscCall(PetscStrncpy(buf, o->covariance.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-rfsh_covariance", "Covariance factor: pca (significant components) | shrinkage (toward the diagonal) | cholesky (fails when singular)", "RFSH", buf,
                               buf, sizeof buf, NULL));
  o->covariance = buf;
  PetscCheck(o->covariance == "pca" || o->covariance == "shrinkage" || o->covariance == "cholesky", comm, PETSC_ERR_ARG_WRONG,
             "-%srfsh_covariance %s; valid values are pca, shrinkage, cholesky", prefix ? prefix : "", buf);
  PetscCall(PetscStrncpy(buf, o->draw.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-rfsh_draw", "How new vectors are drawn: gaussian (mean + L z, the paper) | kde (a source grain's vector plus h L z, rescaled to keep the covariance)", "RFSH",
                               o->draw.c_str(), buf, sizeof buf, NULL));
  o->draw = buf;
  PetscCheck(o->draw == "gaussian" || o->draw == "kde", comm, PETSC_ERR_ARG_WRONG, "-%srfsh_draw %s; valid values are gaussian, kde", prefix ? prefix : "", buf);
  PetscCall(PetscOptionsReal("-rfsh_kde_bandwidth", "kde: kernel width h as a fraction of the source spread (kernel covariance h^2 S)", "RFSH", o->kde_bandwidth, &o->kde_bandwidth, NULL));
  PetscCheck(o->kde_bandwidth > 0 && std::isfinite(o->kde_bandwidth), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_kde_bandwidth %g; valid values are > 0", prefix ? prefix : "", o->kde_bandwidth);
  PetscCall(PetscOptionsReal("-rfsh_pca_energy", "pca: share of the variance the kept components carry", "RFSH", o->pca_energy, &o->pca_energy, NULL));
  PetscCheck(o->pca_energy > 0 && o->pca_energy <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_pca_energy %g; valid values lie in (0, 1]", prefix ? prefix : "", o->pca_energy);
  PetscCall(PetscStrncpy(buf, o->size_dist.c_str(), sizeof buf));
  PetscCall(PetscOptionsString("-rfsh_size_dist", "Sizes: source | lognormal:MEDIAN,SIGMA | uniform:DMIN,DMAX (m)", "RFSH", buf, buf, sizeof buf, NULL));
  o->size_dist = buf;
  PetscCall(PetscOptionsReal("-rfsh_min_radius", "Smallest r(u) of an accepted grain, fraction of its mean radius", "RFSH", o->min_radius, &o->min_radius, NULL));
  PetscCheck(o->min_radius >= 0 && o->min_radius < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_min_radius %g; valid values lie in [0, 1)", prefix ? prefix : "", o->min_radius);
  PetscCall(PetscOptionsInt("-rfsh_morph_voxels", "Voxels across d_eq for the descriptors", "RFSH", vox, &vox, NULL));
  PetscCheck(vox >= 12 && vox <= 400, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_morph_voxels %d; valid values are 12..400", prefix ? prefix : "", (int)vox);
  o->morph_voxels = (int)vox;
  PetscCall(PetscOptionsReal("-rfsh_mesh_scale", "Length of one mesh unit (m) for mesh sources", "RFSH", o->mesh_scale, &o->mesh_scale, NULL));
  PetscCheck(o->mesh_scale > 0 && std::isfinite(o->mesh_scale), comm, PETSC_ERR_ARG_OUTOFRANGE, "-%srfsh_mesh_scale %g must be positive", prefix ? prefix : "", o->mesh_scale);
  PetscBool skip = o->skip_invalid ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-rfsh_skip_invalid", "Leave out source grains without SH coefficients (listed in the summary) instead of failing", "RFSH", skip, &skip, NULL));
  o->skip_invalid = skip;
  PetscCall(PetscOptionsInt("-shape_sh_nodes", "Surface nodes of each generated template", "RFSH", o->nodes, &o->nodes, NULL));
  PetscCheck(o->nodes >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sshape_sh_nodes %d; a grain needs contact nodes (>= 1)", prefix ? prefix : "", (int)o->nodes);
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

} // namespace reef
