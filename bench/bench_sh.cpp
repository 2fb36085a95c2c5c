// Spherical-harmonic shapes: the paper's Fig. 10 study (volume and area against
// degree for test particles) and the cost of an SDF evaluation and of a contact.
//
//   bench_sh -mode study -out sh_fig10.csv      degrees 1..20, lump and stick test particles
//   bench_sh -mode cost  -out sh_cost.csv       ns per SDF evaluation and per contact job
//            [-table_ntheta n]                  the table's resolution (-shape_sh_table_ntheta, 96)
#include <reef/private/narrowphase.hpp>
#include <reef/private/sheval.hpp>
#include <reef/sh.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

using namespace reef;

namespace {

// Test particles with known geometry (radial functions about the centroid region).
// lump: ellipsoid 1 : 0.8 : 0.6 carrying eight smooth bumps and dents (+-12 %);
// stick: superellipsoid |x|^4 + |y/0.35|^4 + |z/0.3|^4 = 1 (aspect 0.3).
struct TestParticle {
  std::string name;
  double      shrink; // 1: plain fit; 0: automatic stretch
  double r(const double u[3]) const
  {
    if (name == "stick") {
      const double ax[3] = {1.0, 0.35, 0.3};
      double       s = 0;
      for (int i = 0; i < 3; ++i) s += std::pow(std::fabs(u[i]) / ax[i], 4);
      return std::pow(s, -0.25);
    }
    const double ax[3] = {1.0, 0.8, 0.6};
    double       s = 0;
    for (int i = 0; i < 3; ++i) s += u[i] * u[i] / (ax[i] * ax[i]);
    double       f = 1;
    const double d[8][4] = {{0.3, 0.8, 0.5, 0.12}, {-0.7, 0.2, 0.6, -0.10}, {0.1, -0.9, 0.3, 0.09}, {-0.2, -0.3, -0.9, 0.11},
                            {0.9, -0.1, -0.4, -0.08}, {-0.6, -0.7, 0.1, 0.10}, {0.5, 0.4, -0.7, -0.09}, {0.0, 0.1, 1.0, 0.07}};
    for (auto &b : d) {
      const double l = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
      const double c = (u[0] * b[0] + u[1] * b[1] + u[2] * b[2]) / l;
      f += b[3] * std::exp(-(1 - c) / 0.08);
    }
    return f / std::sqrt(s);
  }
};

// Reference volume and area of a radial surface by fine quadrature, tangential
// gradient by central differences on the sphere.
void Reference(const TestParticle &p, double *V, double *A)
{
  const int           nq = 400, np = 800;
  std::vector<double> gx, gw;
  GaussLegendre(nq, gx, gw);
  *V = *A = 0;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < np; ++j) {
      const double st = std::sqrt(1 - gx[i] * gx[i]), ph = 2 * M_PI * j / np, ct = gx[i];
      const double u[3] = {st * std::cos(ph), st * std::sin(ph), ct}, et[3] = {ct * std::cos(ph), ct * std::sin(ph), -st}, ep[3] = {-std::sin(ph), std::cos(ph), 0};
      const double r = p.r(u), h = 1e-6, w = gw[i] * 2 * M_PI / np;
      double       g2 = 0;
      for (const double *e : {et, ep}) {
        double a[3], b[3];
        for (int k = 0; k < 3; ++k) a[k] = u[k] + h * e[k], b[k] = u[k] - h * e[k];
        const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        for (int k = 0; k < 3; ++k) a[k] /= la, b[k] /= lb;
        const double d = (p.r(a) - p.r(b)) / (2 * std::atan(h));
        g2 += d * d;
      }
      *V += w * r * r * r / 3, *A += w * r * std::sqrt(r * r + g2);
    }
}

int table_ntheta = SHGeometryOptions().table_ntheta; // -table_ntheta

PetscErrorCode Fit(const TestParticle &p, int N, double shrink, PetscInt nodes, bool table, std::shared_ptr<ShapeTemplate> *t, SHFitReport *rep = nullptr)
{
  SHSource src;
  src.what = p.name;
  src.extent = 0.5;
  src.ray = [&p](const double o[3], const double u[3]) {
    (void)o;
    return SHRaySample{p.r(u), 1};
  };
  SHTemplateOptions opt;
  opt.degree = N, opt.nodes = nodes, opt.shrink = shrink, opt.nq = 80, opt.geom.table = table, opt.geom.table_ntheta = table_ntheta;
  return SHTemplateCreateFromSource(src, opt, t, rep);
}

// RMS radial surface error of a fit against the test particle, along rays of the
// input frame (the fit's own map from the input frame, centre 0).
double SurfaceError(const TestParticle &p, const ShapeTemplate &t, const SHFitReport &rep)
{
  const SHGeometry &Gb = *static_cast<const SHGeometry *>(t.geometry.get());
  SHGeometry        G;
  SHGeometryOptions go;
  go.bound_ntheta = 8;
  SHGeometryCreate(Gb.coeffs, rep.A, rep.centre, go, &G);
  std::vector<double> x, y, z;
  SphereDirections(6000, x, y, z);
  double s2 = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double v[3] = {x[i], y[i], z[i]}, q0[3] = {rep.centre[0] + x[i], rep.centre[1] + y[i], rep.centre[2] + z[i]};
    double       q[3];
    SHProjectToSurface(G, q0, q);
    const double e = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) - p.r(v);
    s2 += e * e;
  }
  return std::sqrt(s2 / x.size());
}

PetscErrorCode Study(const std::string &out)
{
  PetscFunctionBegin;
  std::ostringstream s;
  s << "particle,stretch,degree,volume,area,volume_ref,area_ref,volume_err,area_err,surface_rms\n";
  for (const TestParticle &p : {TestParticle{"lump", 1}, TestParticle{"stick", 1}, TestParticle{"stick", 0}}) {
    double V, A;
    Reference(p, &V, &A);
    for (int N = 1; N <= 20; ++N) {
      std::shared_ptr<ShapeTemplate> t;
      SHFitReport                    rep;
      PetscCall(Fit(p, N, p.shrink, 0, false, &t, &rep));
      const double e = SurfaceError(p, *t, rep);
      char         line[512];
      std::snprintf(line, sizeof line, "%s,%s,%d,%.8g,%.8g,%.8g,%.8g,%.3e,%.3e,%.3e\n", p.name.c_str(), p.shrink == 1 ? "no" : "yes", N, t->volume, t->surface_area, V, A,
                    t->volume / V - 1, t->surface_area / A - 1, e);
      s << line;
      std::fputs(line, stdout);
    }
  }
  std::ofstream f(out);
  f << s.str();
  PetscFunctionReturn(0);
}

template <class F>
double NsPer(F &&f, long n)
{
  double best = 1e300; // best of 5: the machine is shared
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n);
  }
  return best;
}

// One contact job: two copies of a template, B shifted along x so that they overlap by `ov`.
template <class Eval>
double ContactCost(const std::shared_ptr<ShapeTemplate> &t, double ov, long reps, PetscInt *nrec)
{
  std::vector<BodyState>   st(2);
  std::vector<ContactPair> pairs(1);
  for (auto &b : st) {
    std::fill(b.R, b.R + 9, 0.0);
    b.R[0] = b.R[4] = b.R[8] = 1;
    std::fill(b.x, b.x + 3, 0.0), std::fill(b.v, b.v + 3, 0.0), std::fill(b.w, b.w + 3, 0.0);
    b.shape = t.get();
  }
  // Tip of A along +x and tip of B along -x: SDF zero crossings.
  double xa = 0, xb = 0;
  {
    Eval   e(*t);
    double g[3];
    for (double s = 0; s < 4; s += 1e-4) {
      const double p[3] = {s, 0, 0};
      if (e.Sdf(p, g) <= 0) { xa = s; break; }
    }
    for (double s = 0; s < 4; s += 1e-4) {
      const double p[3] = {-s, 0, 0};
      if (e.Sdf(p, g) <= 0) { xb = s; break; }
    }
  }
  st[1].x[0] = xa + xb - ov;
  NarrowInput in{&pairs, &st};
  Intrusions  rec;
  const PetscInt jobs[2] = {0, 1};
  const double ns = NsPer(
    [&] {
      for (long r = 0; r < reps; ++r) {
        rec.clear();
        IntrudeKernel<Eval>(in, jobs, 2, rec);
      }
    },
    reps);
  *nrec = rec.size();
  return ns;
}

PetscErrorCode Cost(const std::string &out)
{
  PetscFunctionBegin;
  const TestParticle p{"lump", 1};
  std::ostringstream s;
  s << "what,degree,eval,ns_per_call,max_abs_err_vs_exact,surface_rms,records\n";
  std::mt19937 rng(5);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U(0.8, 1.2);
  const int           M = 200000;
  std::vector<double> pts(3 * M);
  for (int k = 0; k < M; ++k) {
    double u[3] = {N01(rng), N01(rng), N01(rng)};
    const double l = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double &x : u) x /= l; // p.r takes a unit direction
    const double r = p.r(u) * U(rng);
    for (int a = 0; a < 3; ++a) pts[3 * k + a] = u[a] * r;
  }
  // Baseline in the same run: the analytic sphere.
  {
    std::shared_ptr<ShapeTemplate> sp;
    PetscCall(SphereTemplateCreate(1.0, 1000, &sp));
    SphereEval e(*sp);
    double     acc = 0;
    const double ns = NsPer([&] { for (int k = 0; k < M; ++k) { double g[3]; acc += e.Sdf(&pts[3 * k], g); } }, M);
    PetscInt nrec;
    const double nc = ContactCost<SphereEval>(sp, 0.01, 2000, &nrec);
    char line[256];
    std::snprintf(line, sizeof line, "sdf,0,sphere,%.1f,0,0,0\ncontact,0,sphere,%.0f,0,0,%d\n", ns, nc, (int)nrec);
    s << line, std::fputs(line, stdout);
    if (acc == 12345) std::puts("");
  }
  for (int N : {5, 10, 15, 20}) {
    std::shared_ptr<ShapeTemplate> te, tt;
    SHFitReport                    rep;
    PetscCall(Fit(p, N, 1, 1000, false, &te, &rep));
    PetscCall(Fit(p, N, 1, 1000, true, &tt));
    const double surf = SurfaceError(p, *te, rep);
    SHEval       ee(*te), et(*tt);
    double       acc = 0, err = 0;
    const double nse = NsPer([&] { for (int k = 0; k < M; ++k) { double g[3]; acc += ee.Sdf(&pts[3 * k], g); } }, M);
    const double nst = NsPer([&] { for (int k = 0; k < M; ++k) { double g[3]; acc += et.Sdf(&pts[3 * k], g); } }, M);
    for (int k = 0; k < M; ++k) {
      double g[3];
      err = std::max(err, std::fabs(ee.Sdf(&pts[3 * k], g) - et.Sdf(&pts[3 * k], g)));
    }
    PetscInt     nr1, nr2;
    const double nce = ContactCost<SHEval>(te, 0.01, 300, &nr1), nct = ContactCost<SHEval>(tt, 0.01, 300, &nr2);
    char         line[512];
    std::snprintf(line, sizeof line, "sdf,%d,exact,%.1f,0,%.3e,0\nsdf,%d,table,%.1f,%.3e,%.3e,0\ncontact,%d,exact,%.0f,0,%.3e,%d\ncontact,%d,table,%.0f,%.3e,%.3e,%d\n", N, nse,
                  surf, N, nst, err, surf, N, nce, surf, (int)nr1, N, nct, err, surf, (int)nr2);
    s << line, std::fputs(line, stdout);
    if (acc == 12345) std::puts("");
  }
  std::ofstream f(out);
  f << s.str();
  PetscFunctionReturn(0);
}

} // namespace

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, nullptr, "bench_sh: SH study and cost"));
  char      mode[64] = "cost", out[PETSC_MAX_PATH_LEN] = "";
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-mode", mode, sizeof mode, nullptr));
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-out", out, sizeof out, nullptr));
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-table_ntheta", &table_ntheta, nullptr));
  const std::string m = mode;
  if (m == "study") PetscCall(Study(out[0] ? out : "sh_fig10.csv"));
  else if (m == "cost") PetscCall(Cost(out[0] ? out : "sh_cost.csv"));
  else SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-mode must be study or cost, got %s", mode);
  PetscCall(PetscFinalize());
  return 0;
}
