// Level-set narrow phase + feng law: time per contact against nodes per particle
// and against grid spacing, with the force error against a fine reference; and
// what -shape_ls_void_nodes all|open|none costs and changes on a porous grain.
//   bench_ls [-mode all|nodes|voids|pass] [-diam 0.0096] [-overlap 0.03] [-reps 200]
//            [-orientations 8] [-speed 1] [-spin 20] [-dt 2.5e-5] [-pass_nodes 1000,2000,6000]
//            [-summary out.json] [-csv out.csv]
// nodes: two ellipsoidal grains (semi-axes 1 : 0.8 : 0.7, equivalent size -diam)
// in contact at -overlap of the size, a fixed random orientation; the contact is
// evaluated -reps times per configuration (both directions, clusters culled).
// A negative -overlap is a gap of that fraction of the size: bounding spheres that
// overlap while the grains do not touch (the cost of a candidate pair that misses).
// pass: a candidate pair that does not touch while it moves -- B slides past A at
// -speed (m/s) and spins at -spin (rad/s), steps of -dt, its path offset so that
// the surfaces stay a gap of -overlap (< 0) of the size apart at the closest
// (bisection over the whole path); the time per step of both directions, lists
// on, over the steps where the bounding spheres overlap, for -orientations
// starting orientations and 1,000 / 2,000 / 6,000 nodes or -pass_nodes (not in `all`).
// voids: a voxel grain (a sphere with a closed internal void and six open pits
// on its surface) against a copy of itself, averaged over -orientations
// orientation pairs, for each void-node mode at the same node count.
#include <reef/ls.hpp>
#include <reef/private/lseval.hpp>
#include <reef/reef.hpp>

#include <ctime>
#include <cstdio>
#include <sstream>

using namespace reef;

// Two bodies of template t at the origin, unrotated and at rest (1 g each).
static std::vector<BodyState> PairAtRest(const ShapeTemplate &t)
{
  std::vector<BodyState> st(2);
  for (BodyState &b : st) {
    for (int a = 0; a < 9; ++a) b.R[a] = a % 4 == 0;
    for (int a = 0; a < 3; ++a) b.x[a] = b.v[a] = b.w[a] = 0;
    b.mass = 1e-3, b.shape = &t, b.size = t.equivalent_diameter, b.radius = 0.5 * b.size, b.E = b.nu = 0;
  }
  return st;
}

static PetscErrorCode Measure(const ContactLaw &law, const ShapeTemplate &t, double overlap, PetscInt reps, double *us, double *F, PetscInt *nrec, double *us_list,
                              const Eigen::Matrix3d &RA = Eigen::Matrix3d::Identity(),
                              const Eigen::Matrix3d &R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix())
{
  PetscFunctionBeginUser;
  std::vector<ContactPair> pairs(1);
  std::vector<BodyState>   st = PairAtRest(t);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) st[0].R[3 * a + b] = RA(a, b), st[1].R[3 * a + b] = R(a, b);
  // place B along x so that the overlap of the SDFs is `overlap` of the size (bisection on the gap)
  auto   sdfB = [&](double X) { // min over B's nodes of -Phi_A: > 0 when separated
    double m = 1e300;
    for (PetscInt i = 0; i < t.nodes.size(); ++i) {
      const Eigen::Vector3d q = RA.transpose() * (R * Eigen::Vector3d(t.nodes.x[i], t.nodes.y[i], t.nodes.z[i]) + Eigen::Vector3d(X, 0, 0));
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
  if (us_list) { // the same pair kept between steps (-narrow_coherence): the first call makes the node lists, the others are served
    NarrowCache cache;
    timespec    l0, l1;
    for (PetscInt r = 0; r <= reps; ++r) {
      if (r == 1) clock_gettime(CLOCK_THREAD_CPUTIME_ID, &l0);
      rec.clear();
      pairs[0] = ContactPair(), pairs[0].cache = &cache;
      LSIntrudeKernel(in, jobs, 2, rec);
      PetscCall(law.ComputeForces(wk));
    }
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &l1);
    *us_list = ((l1.tv_sec - l0.tv_sec) * 1e6 + (l1.tv_nsec - l0.tv_nsec) * 1e-3) / reps;
  }
  *F      = std::sqrt(pairs[0].f[0] * pairs[0].f[0] + pairs[0].f[1] * pairs[0].f[1] + pairs[0].f[2] * pairs[0].f[2]);
  *nrec   = rec.size();
  PetscFunctionReturn(0);
}

// A porous grain on a voxel grid of n^3: a sphere of radius R = 0.45 n voxels, a
// closed spherical void of radius 0.3 R off the centre, and six open pits of
// radius 0.25 R centred 0.9 R out along +-x, +-y, +-z (with a slight tilt so the
// principal frame is well defined).
static void PorousVoxels(int n, std::vector<uint8_t> *vox)
{
  vox->assign((size_t)n * n * n, 0);
  const double c = 0.5 * (n - 1), R = 0.45 * n;
  const Eigen::Vector3d vc(0.15 * R, -0.1 * R, 0.05 * R);
  std::vector<Eigen::Vector3d> pits;
  for (int a = 0; a < 3; ++a)
    for (int sg = -1; sg <= 1; sg += 2) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[a] = sg, u[(a + 1) % 3] = 0.15 * (a + 1);
      pits.push_back(0.9 * R * u.normalized());
    }
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p(i - c, j - c, k - c);
        bool solid = p.norm() < R && (p - vc).norm() > 0.3 * R;
        for (size_t q = 0; q < pits.size() && solid; ++q) solid = (p - pits[q]).norm() > 0.25 * R * (q % 2 ? 1.0 : 1.2);
        (*vox)[(size_t)i + (size_t)n * ((size_t)j + (size_t)n * k)] = solid;
      }
}

// The gap along B's path past A (min over the steps of the smallest -Phi_A over B's
// nodes and -Phi_B over A's), B at (X, y0 + v s dt, 0) turning by w s dt about axis.
struct PassPath {
  const ShapeTemplate &t;
  Eigen::Matrix3d      R0;
  Eigen::Vector3d      axis;
  double               v, w, dt, y0;
  PetscInt             nsteps;
  Eigen::Matrix3d R(PetscInt s) const { return Eigen::AngleAxisd(w * s * dt, axis).toRotationMatrix() * R0; }
  Eigen::Vector3d X(double x, PetscInt s) const { return Eigen::Vector3d(x, y0 + v * s * dt, 0); }
  double Gap(double x) const
  {
    double m = 1e300;
    const PetscInt stride = std::max<PetscInt>(1, nsteps / 400); // about 400 places along the path; the records of every step are counted below
    for (PetscInt s = 0; s < nsteps; s += stride) {
      const Eigen::Matrix3d Rb = R(s);
      const Eigen::Vector3d xb = X(x, s);
      if (xb.norm() > 2 * t.bounding_radius) continue;
      for (PetscInt i = 0; i < t.nodes.size(); ++i) {
        const Eigen::Vector3d xi(t.nodes.x[i], t.nodes.y[i], t.nodes.z[i]);
        const Eigen::Vector3d qa = Rb * xi + xb, qb = Rb.transpose() * (xi - xb);
        double                g[3];
        m = std::min(m, std::min(-t.sdf(t, qa.data(), g), -t.sdf(t, qb.data(), g)));
      }
    }
    return m;
  }
};

static PetscErrorCode Pass(const ContactLaw &law, const ShapeTemplate &t, double gap, double v, double w, double dt, const Eigen::Matrix3d &R0, const Eigen::Vector3d &axis, double *us,
                           double *us_full, PetscInt *steps, PetscInt *nrec, double *evals, double *made)
{
  PetscFunctionBeginUser;
  const double R = t.bounding_radius;
  PassPath     path{t, R0, axis, v, w, dt, -2.2 * R, (PetscInt)std::ceil(4.4 * R / (v * dt))};
  double       lo = 0, hi = 2 * R;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (path.Gap(mid) > gap * t.equivalent_diameter ? hi : lo) = mid;
  }
  const double x = hi;
  std::vector<ContactPair> pairs(1);
  std::vector<BodyState>   st = PairAtRest(t);
  st[1].v[1] = v;
  for (int a = 0; a < 3; ++a) st[1].w[a] = w * axis[a];
  Intrusions     rec;
  NarrowStats    ns;
  NarrowInput    in{&pairs, &st, &ns, dt};
  PetscCall(NarrowReachFromOptions(PETSC_COMM_SELF, &in.reach)); // -narrow_reach_*, as Sim
  const PetscInt jobs[2] = {0, 1};
  ContactWork    wk;
  wk.pairs = &pairs, wk.rec = &rec, wk.state = &st;
  NarrowCache cache;
  double      tl = 0, tf = 0;
  *steps = 0, *nrec = 0, *made = 0;
  // The steps where the bounding spheres overlap are consecutive: one clock around
  // them per pass (a thread-CPU clock read is a system call, ~1 us), lists first.
  for (int mode = 0; mode < 2; ++mode) {
    timespec t0 = {0, 0}, t1 = {0, 0};
    bool     in_span = false;
    for (PetscInt s = 0; s < path.nsteps; ++s) {
      const Eigen::Matrix3d Rb = path.R(s);
      const Eigen::Vector3d xb = path.X(x, s);
      const bool            candidate = xb.norm() < 2 * R; // bounding spheres overlap
      if (candidate && !in_span) in_span = true, clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
      if (!candidate && in_span) break;
      if (!candidate) continue;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) st[1].R[3 * a + b] = Rb(a, b);
      for (int a = 0; a < 3; ++a) st[1].x[a] = xb[a];
      rec.clear();
      pairs[0] = ContactPair(), pairs[0].cache = mode == 0 ? &cache : nullptr;
      const double   e0 = ns.evals;
      const PetscInt b0 = ns.built;
      LSIntrudeKernel(in, jobs, 2, rec);
      PetscCall(law.ComputeForces(wk));
      if (mode == 0) *nrec += (PetscInt)rec.size(), ++*steps, *made += ns.built - b0;
      else ns.evals = e0;
    }
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
    (mode == 0 ? tl : tf) = (t1.tv_sec - t0.tv_sec) * 1e6 + (t1.tv_nsec - t0.tv_nsec) * 1e-3;
  }
  *us = tl / std::max<PetscInt>(1, *steps), *us_full = tf / std::max<PetscInt>(1, *steps), *evals = ns.evals / std::max<PetscInt>(1, *steps);
  PetscFunctionReturn(0);
}

static PetscErrorCode Run()
{
  double    diam = 0.0096, overlap = 0.03;
  PetscInt  reps = 200, norient = 8;
  char      summary[PETSC_MAX_PATH_LEN] = "", csv[PETSC_MAX_PATH_LEN] = "", mode[16] = "all";
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-diam", &diam, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-overlap", &overlap, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-reps", &reps, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-orientations", &norient, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-summary", summary, sizeof(summary), NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-csv", csv, sizeof(csv), NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-mode", mode, sizeof(mode), NULL));
  double speed = 1, spin = 20, pdt = 2.5e-5;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-speed", &speed, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-spin", &spin, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-dt", &pdt, NULL));
  const std::string md = mode;
  PetscCheck(md == "all" || md == "nodes" || md == "voids" || md == "pass", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-mode must be all, nodes, voids or pass, got \"%s\"", mode);
  PetscCheck(speed > 0 && spin >= 0 && pdt > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-speed (m/s) and -dt (s) must be positive and -spin (rad/s) >= 0; got %g, %g, %g", speed, pdt, spin);
  PetscCheck(md != "pass" || overlap < 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-mode pass needs a gap: -overlap < 0 (a fraction of the size), got %g", overlap);
  PetscCheck(diam > 0 && overlap > -0.4 && overlap < 0.4 && overlap != 0 && reps > 0 && norient > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-diam (m) and -reps, -orientations must be positive and -overlap in (-0.4, 0.4), not 0 (< 0: a gap, a candidate pair that does not touch); got %g, %d, %d, %g", diam,
             (int)reps, (int)norient, overlap);
  std::unique_ptr<ContactLaw> law; // frictionless feng unless -contact_type or -contact_mu say otherwise
  PetscCall(ContactLawCreateType(PETSC_COMM_SELF, NULL, CONTACT_FENG, &law));
  law->SetFriction(0);
  PetscCall(ContactLawSetFromOptions(*law));
  PetscCall(law->SetUp());
  std::ostringstream js, cs;
  cs << "series,void_nodes,cells,nodes,records,us_per_contact,force_N,force_error\n";
  js << "{";
  double   us;
  PetscInt nrec;
  if (md == "pass") {
    const double sz = diam / 2 / std::cbrt(1 * 0.8 * 0.7);
    uint64_t     z  = 88172645463325252ull;
    auto         U  = [&]() { z ^= z << 13, z ^= z >> 7, z ^= z << 17; return (double)(z >> 11) * (1.0 / 9007199254740992.0); };
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "Ellipsoid pair passing at a gap of %.3g of the size, %g m/s, spin %g rad/s, dt %g s; %d starting orientations; per step of the overlapping bounding spheres:\n"
                                           "| nodes | steps | records | node evaluations | list sides made per 100 steps | lists (us per step) | full scan (us per step) |\n|---|---|---|---|---|---|---|\n",
                          -overlap, speed, spin, pdt, (int)norient));
    js << "\"pass\":{\"gap\":" << -overlap << ",\"speed\":" << speed << ",\"spin\":" << spin << ",\"dt\":" << pdt << ",\"runs\":[";
    bool first = true;
    PetscInt  counts[8] = {1000, 2000, 6000}, ncount = 8;
    PetscBool set;
    PetscCall(PetscOptionsGetIntArray(NULL, NULL, "-pass_nodes", counts, &ncount, &set));
    if (!set) ncount = 3;
    for (PetscInt c = 0; c < ncount; ++c) PetscCheck(counts[c] >= 50, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pass_nodes: node counts must be at least 50, got %d", (int)counts[c]);
    for (PetscInt N : std::vector<PetscInt>(counts, counts + ncount)) {
      LSBuildSpec sp;
      sp.from = "ellipsoid", sp.axes = Vec3(sz, 0.8 * sz, 0.7 * sz), sp.cells = 24, sp.nodes.n = N;
      std::shared_ptr<ShapeTemplate> t;
      PetscCall(LSTemplateCreate(PETSC_COMM_SELF, sp, &t));
      double   tl = 0, tf = 0, ev = 0, made = 0;
      PetscInt steps = 0, recs = 0;
      for (PetscInt o = 0; o < norient; ++o) {
        Eigen::Quaterniond q(U() - 0.5, U() - 0.5, U() - 0.5, U() - 0.5);
        q.normalize();
        const Eigen::Vector3d axis = Eigen::Vector3d(U() - 0.5, U() - 0.5, U() - 0.5).normalized();
        double   a, b, e, mk;
        PetscInt n, r;
        PetscCall(Pass(*law, *t, -overlap, speed, spin, pdt, q.toRotationMatrix(), axis, &a, &b, &n, &r, &e, &mk));
        tl += a * n, tf += b * n, ev += e * n, steps += n, recs += r, made += mk;
      }
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "| %d | %d | %d | %.1f | %.2f | %.3f | %.2f |\n", (int)N, (int)steps, (int)recs, ev / steps, 100 * made / steps, tl / steps, tf / steps));
      js << (first ? "" : ",") << "{\"nodes\":" << N << ",\"steps\":" << steps << ",\"records\":" << recs << ",\"evals_per_step\":" << ev / steps << ",\"sides_made_per_step\":" << made / steps << ",\"us_per_step_lists\":" << tl / steps
         << ",\"us_per_step_full\":" << tf / steps << "}";
      cs << "pass,open,24," << N << "," << recs << "," << tl / steps << ",0,0\n";
      first = false;
    }
    js << "]}";
  }
  if (md == "all" || md == "nodes") {
    const double s = diam / 2 / std::cbrt(1 * 0.8 * 0.7);
    const Vec3   axes(s, 0.8 * s, 0.7 * s);
    auto make = [&](PetscInt cells, PetscInt nodes, std::shared_ptr<ShapeTemplate> *t) {
      LSBuildSpec sp;
      sp.from = "ellipsoid", sp.axes = axes, sp.cells = cells, sp.nodes.n = nodes;
      return LSTemplateCreate(PETSC_COMM_SELF, sp, t);
    };
    std::shared_ptr<ShapeTemplate> ref;
    double Fref;
    PetscCall(make(48, 40000, &ref));
    PetscCall(Measure(*law, *ref, overlap, 5, &us, &Fref, &nrec, nullptr));
    js << "\"reference\":{\"cells\":48,\"nodes\":40000,\"force\":" << Fref << "},\"runs\":[";
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "Ellipsoid pair:\n| cells across | nodes | grid KB | records | time per contact (us), full scan | served from the node lists (us) | force error vs 48 cells / 40,000 nodes |\n|---|---|---|---|---|---|---|\n"));
    bool first = true;
    const PetscInt cfg[][2] = {{24, 500}, {24, 1000}, {24, 2000}, {24, 6000}, {24, 20000}, {12, 6000}, {36, 6000}, {48, 6000}};
    for (auto &c : cfg) {
      std::shared_ptr<ShapeTemplate> t;
      double F;
      PetscCall(make(c[0], c[1], &t));
      double us_list;
      PetscCall(Measure(*law, *t, overlap, reps, &us, &F, &nrec, &us_list));
      char err[32] = "no force"; // a gap: nothing to compare
      if (Fref > 0) snprintf(err, sizeof(err), "%.2f %%", 100 * std::fabs(F - Fref) / Fref);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "| %d | %d | %.1f | %d | %.2f | %.3f | %s |\n", (int)c[0], (int)c[1], t->geometry_bytes / 1024.0, (int)nrec, us, us_list, err));
      js << (first ? "" : ",") << "{\"cells\":" << c[0] << ",\"nodes\":" << c[1] << ",\"bytes\":" << t->geometry_bytes << ",\"records\":" << nrec << ",\"us_per_contact\":" << us
         << ",\"us_served_from_lists\":" << us_list
         << ",\"force_error\":";
      if (Fref > 0) js << std::fabs(F - Fref) / Fref << "}";
      else js << "null}";
      cs << "ellipsoid,open," << c[0] << "," << c[1] << "," << nrec << "," << us << "," << F << "," << std::fabs(F - Fref) / Fref << "\n";
      first = false;
    }
    js << "]";
  }
  if (md == "all" || md == "voids") {
    // Porous grain: 96^3 voxels of diam/80 (the sphere spans 86 voxels), averaged to 24 cells across.
    const int            nv = 96;
    const double         voxel = diam / 80;
    std::vector<uint8_t> vox;
    PorousVoxels(nv, &vox);
    auto make = [&](LSVoidNodes vn, PetscInt nodes, double h, std::shared_ptr<ShapeTemplate> *t, LSMassProperties *mp) {
      LSBuildSpec sp;
      sp.from = "voxels", sp.vox = vox, sp.vox_n[0] = sp.vox_n[1] = sp.vox_n[2] = nv, sp.voxel = voxel, sp.spacing = h, sp.nodes.n = nodes, sp.nodes.voids = vn;
      return LSTemplateCreate(PETSC_COMM_SELF, sp, t, mp);
    };
    const char *names[3] = {"all", "open", "none"};
    const double h = 4 * voxel; // 20 cells across the sphere's diameter
    // Orientation pairs, fixed seed.
    std::vector<std::pair<Eigen::Matrix3d, Eigen::Matrix3d>> rot;
    uint64_t z = 88172645463325252ull;
    auto     U = [&]() { z ^= z << 13, z ^= z >> 7, z ^= z << 17; return (double)(z >> 11) * (1.0 / 9007199254740992.0); };
    auto     Rq = [&]() { Eigen::Quaterniond q(U() - 0.5, U() - 0.5, U() - 0.5, U() - 0.5); q.normalize(); return q.toRotationMatrix(); };
    for (PetscInt o = 0; o < norient; ++o) { const Eigen::Matrix3d a = Rq(); rot.push_back({a, Rq()}); }
    // Reference: open pores, fine grid and many nodes.
    std::shared_ptr<ShapeTemplate> ref;
    LSMassProperties               mpr;
    PetscCall(make(LSVoidNodes::Open, 40000, 2 * voxel, &ref, &mpr));
    std::vector<double> Fref(norient);
    for (PetscInt o = 0; o < norient; ++o) PetscCall(Measure(*law, *ref, overlap, 2, &us, &Fref[o], &nrec, nullptr, rot[o].first, rot[o].second));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "Porous grain (d = %.4g m, porosity %.3f, %d closed void(s), void area %.3g of the surface), %d orientation pairs at %.3g overlap:\n", ref->equivalent_diameter,
                          1 - ref->volume / ref->apparent_volume, mpr.voids, mpr.void_area / mpr.area, (int)norient, overlap));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "| -shape_ls_void_nodes | nodes | area carried / total | nodes per mm^2 | records | time per contact (us) | mean force (N) | force vs open reference |\n|---|---|---|---|---|---|---|---|\n"));
    js << (md == "all" ? "," : "") << "\"porous\":{\"equivalent_size\":" << ref->equivalent_diameter << ",\"closed_voids\":" << mpr.voids << ",\"runs\":[";
    double Frm = 0;
    for (double f : Fref) Frm += f / norient;
    bool first = true;
    for (PetscInt N : {2000, 6000})
      for (int m = 0; m < 3; ++m) {
        std::shared_ptr<ShapeTemplate> t;
        PetscCall(make((LSVoidNodes)m, N, h, &t, NULL));
        double   tus = 0, Fm = 0, dev = 0;
        PetscInt rec = 0;
        for (PetscInt o = 0; o < norient; ++o) {
          double F;
          PetscCall(Measure(*law, *t, overlap, reps, &us, &F, &nrec, nullptr, rot[o].first, rot[o].second));
          tus += us / norient, Fm += F / norient, rec += nrec, dev += std::fabs(F - Fref[o]) / Fref[o] / norient;
        }
        const double dens = N / (t->contact_area * 1e6);
        PetscCall(PetscPrintf(PETSC_COMM_SELF, "| %s | %d | %.3f | %.1f | %.0f | %.2f | %.4g | %+.2f %% (mean abs %.2f %%) |\n", names[m], (int)N, t->contact_area / t->surface_area, dens,
                              (double)rec / norient, tus, Fm, 100 * (Fm - Frm) / Frm, 100 * dev));
        js << (first ? "" : ",") << "{\"void_nodes\":\"" << names[m] << "\",\"nodes\":" << N << ",\"area_carried\":" << t->contact_area << ",\"area\":" << t->surface_area
           << ",\"records\":" << (double)rec / norient << ",\"us_per_contact\":" << tus << ",\"force\":" << Fm << ",\"force_reference\":" << Frm << ",\"force_dev\":" << dev << "}";
        cs << "porous," << names[m] << ",20," << N << "," << (double)rec / norient << "," << tus << "," << Fm << "," << dev << "\n";
        first = false;
      }
    js << "]}";
  }
  js << "}\n";
  if (summary[0]) PetscCall(WriteFileAtomic(PETSC_COMM_SELF, summary, js.str()));
  if (csv[0]) PetscCall(WriteFileAtomic(PETSC_COMM_SELF, csv, cs.str()));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(ReefInitialize(&argc, &argv, NULL, "LS contact cost benchmark"));
  PetscCall(Run());
  PetscCall(ReefFinalize());
  return 0;
}
