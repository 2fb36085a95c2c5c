// Level-set narrow phase + feng law: time per contact against nodes per particle
// and against grid spacing, with the force error against a fine reference.
//   bench_ls [-diam 0.0096] [-overlap 0.03] [-reps 200] [-summary out.json]
// Two ellipsoidal grains (semi-axes 1 : 0.8 : 0.7, equivalent size -diam) in
// contact at -overlap of the size, a fixed random orientation; the contact is
// evaluated -reps times per configuration (both directions, clusters culled).
#include <reef/ls.hpp>
#include <reef/reef.hpp>

#include <ctime>
#include <cstdio>
#include <sstream>

using namespace reef;

static PetscErrorCode Measure(const ContactLaw &law, const ShapeTemplate &t, double overlap, PetscInt reps, double *us, double *F, PetscInt *nrec)
{
  PetscFunctionBeginUser;
  std::vector<ContactPair> pairs(1);
  std::vector<BodyState>   st(2);
  for (int s = 0; s < 2; ++s) {
    BodyState &b = st[s];
    for (int a = 0; a < 9; ++a) b.R[a] = a % 4 == 0;
    for (int a = 0; a < 3; ++a) b.x[a] = b.v[a] = b.w[a] = 0;
    b.mass = 1e-3, b.shape = &t, b.size = t.equivalent_diameter, b.radius = 0.5 * b.size, b.E = b.nu = 0;
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) st[1].R[3 * a + b] = R(a, b);
  // place B along x so that the overlap of the SDFs is `overlap` of the size (bisection on the gap)
  auto   sdfB = [&](double X) { // min over B's nodes of -Phi_A: > 0 when separated
    double m = 1e300;
    for (PetscInt i = 0; i < t.nodes.size(); ++i) {
      const Eigen::Vector3d q = R * Eigen::Vector3d(t.nodes.x[i], t.nodes.y[i], t.nodes.z[i]) + Eigen::Vector3d(X, 0, 0);
      double g[3];
      m = std::min(m, -t.sdf(t, q.data(), g));
    }
    return m;
  };
  double lo = 0, hi = 4 * t.bounding_radius;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sdfB(mid) > -overlap * t.equivalent_diameter ? hi : lo) = mid;
  }
  st[1].x[0] = 0.5 * (lo + hi);
  Intrusions     rec;
  NarrowInput    in{&pairs, &st};
  const PetscInt jobs[2] = {0, 1};
  ContactWork    wk;
  wk.pairs = &pairs, wk.rec = &rec, wk.state = &st;
  // thread CPU time: the figure does not depend on other jobs sharing the cores
  timespec t0, t1;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  for (PetscInt r = 0; r < reps; ++r) {
    rec.clear();
    pairs[0] = ContactPair();
    LSIntrudeKernel(in, jobs, 2, rec);
    PetscCall(law.ComputeForces(wk));
  }
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  *us = ((t1.tv_sec - t0.tv_sec) * 1e6 + (t1.tv_nsec - t0.tv_nsec) * 1e-3) / reps;
  *F      = std::sqrt(pairs[0].f[0] * pairs[0].f[0] + pairs[0].f[1] * pairs[0].f[1] + pairs[0].f[2] * pairs[0].f[2]);
  *nrec   = rec.size();
  PetscFunctionReturn(0);
}

static PetscErrorCode Run()
{
  double    diam = 0.0096, overlap = 0.03;
  PetscInt  reps = 200;
  char      summary[PETSC_MAX_PATH_LEN] = "";
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-diam", &diam, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-overlap", &overlap, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-reps", &reps, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-summary", summary, sizeof(summary), NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-contact_type", "feng"));
  PetscCall(PetscOptionsSetValue(NULL, "-contact_mu", "0"));
  std::unique_ptr<ContactLaw> law;
  PetscCall(ContactLawCreate(PETSC_COMM_SELF, NULL, &law));
  PetscCall(law->SetUp());
  const double    s = diam / 2 / std::cbrt(1 * 0.8 * 0.7);
  const Vec3      axes(s, 0.8 * s, 0.7 * s);
  auto make = [&](PetscInt cells, PetscInt nodes, std::shared_ptr<ShapeTemplate> *t) {
    LSBuildSpec sp;
    sp.from = "ellipsoid", sp.axes = axes, sp.cells = cells, sp.nodes.n = nodes;
    return LSTemplateCreate(PETSC_COMM_SELF, sp, t);
  };
  std::shared_ptr<ShapeTemplate> ref;
  double us, Fref;
  PetscInt nrec;
  PetscCall(make(48, 40000, &ref));
  PetscCall(Measure(*law, *ref, overlap, 5, &us, &Fref, &nrec));
  std::ostringstream js;
  js << "{\"reference\":{\"cells\":48,\"nodes\":40000,\"force\":" << Fref << "},\"runs\":[";
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "| cells across | nodes | grid KB | records | time per contact (us) | force error vs 48 cells / 40,000 nodes |\n|---|---|---|---|---|---|\n"));
  bool first = true;
  const PetscInt cfg[][2] = {{24, 1000}, {24, 6000}, {24, 20000}, {12, 6000}, {36, 6000}, {48, 6000}};
  for (auto &c : cfg) {
    std::shared_ptr<ShapeTemplate> t;
    double F;
    PetscCall(make(c[0], c[1], &t));
    PetscCall(Measure(*law, *t, overlap, reps, &us, &F, &nrec));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "| %d | %d | %.1f | %d | %.2f | %.2f %% |\n", (int)c[0], (int)c[1], t->geometry_bytes / 1024.0, (int)nrec, us, 100 * std::fabs(F - Fref) / Fref));
    js << (first ? "" : ",") << "{\"cells\":" << c[0] << ",\"nodes\":" << c[1] << ",\"bytes\":" << t->geometry_bytes << ",\"records\":" << nrec << ",\"us_per_contact\":" << us
       << ",\"force_error\":" << std::fabs(F - Fref) / Fref << "}";
    first = false;
  }
  js << "]}\n";
  if (summary[0]) PetscCall(WriteFileAtomic(PETSC_COMM_SELF, summary, js.str()));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(ReefInitialize(&argc, &argv, NULL, "LS contact cost benchmark"));
  PetscCall(Run());
  PetscCall(ReefFinalize());
  return 0;
}
