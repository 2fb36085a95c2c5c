// Sim: options, set-up and the time step; pairs are evaluated by Interactions (src/interaction).
#include <reef/private/narrowphase.hpp>
#include <reef/private/rigid.hpp>
#include <reef/runcontrol.hpp>
#include <reef/private/simimpl.hpp>
#include <reef/shapelib.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace reef {

SimImpl::SimImpl(MPI_Comm comm)
{
  comm_ = comm;
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

SimImpl::~SimImpl()
{
  if (held_) (void)RestoreFields();
  if (ghost_sf_) (void)PetscSFDestroy(&ghost_sf_);
  if (sw_) (void)DMDestroy(&sw_);
  if (real3_ != MPI_DATATYPE_NULL) MPI_Type_free(&real3_);
  if (real4_ != MPI_DATATYPE_NULL) MPI_Type_free(&real4_);
}

PetscErrorCode SimImpl::SetFromOptions()
{
  PetscInt  n;
  PetscBool set;
  char     *wnames[16]; // -walls
  PetscInt  nw = 0;
  PetscFunctionBegin;
  PetscCall(ReefCoreInitialize());
  PetscOptionsBegin(comm_, NULL, "Simulation options", "Sim");
  PetscCall(PetscOptionsReal("-dt", "Time step (s)", "Sim", dt_, &dt_, &set));
  PetscCheck(!set || (dt_ > 0 && std::isfinite(dt_)), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-dt must be a positive time step in seconds, got %g", dt_);
  PetscCall(PetscOptionsBoundedInt("-steps", "Number of steps to run (after -restart: steps beyond the checkpoint); with -t_final too, the run ends at whichever comes first", "Sim", steps_, &steps_, &set, 0));
  PetscCall(PetscOptionsReal("-t_final", "Absolute end time (s), also after -restart; with -steps too, the run ends at whichever comes first", "Sim", t_final_, &t_final_, &set));
  PetscCheck(!set || (t_final_ >= 0 && std::isfinite(t_final_)), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-t_final must be a finite time >= 0 s, got %g", t_final_);
  PetscCall(PetscOptionsReal("-dt_safety", "Largest allowed dt as a fraction of the critical time step", "Sim", dt_safety_, &dt_safety_, NULL));
  PetscCheck(dt_safety_ > 0 && dt_safety_ <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-dt_safety must be a fraction of the critical time step in (0, 1], got %g (beyond 1 the run is unstable: -dt_force runs a larger dt on purpose)", dt_safety_);
  PetscCall(PetscOptionsBool("-dt_force", "Run even with dt above the safe fraction of the critical step", "Sim", dt_force_, &dt_force_, NULL));
  n = 3;
  PetscCall(PetscOptionsRealArray("-gravity", "Gravity x,y,z (m/s^2)", "Sim", gravity_, &n, &set));
  PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-gravity needs 3 values gx,gy,gz, got %" PetscInt_FMT, n);
  n = 3;
  PetscCall(PetscOptionsRealArray("-domain_lo", "Lower corner of the domain x,y,z (m)", "Sim", lo_.data(), &n, &set));
  PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-domain_lo needs 3 values, got %" PetscInt_FMT, n);
  {
    const PetscBool set_lo = set;
    n                      = 3;
    PetscCall(PetscOptionsRealArray("-domain_hi", "Upper corner of the domain x,y,z (m)", "Sim", hi_.data(), &n, &set));
    PetscCheck(!set || n == 3, comm_, PETSC_ERR_ARG_SIZ, "-domain_hi needs 3 values, got %" PetscInt_FMT, n);
    PetscCheck(set == set_lo || domain_set_, comm_, PETSC_ERR_ARG_WRONG, "Give both -domain_lo and -domain_hi, or neither");
    domain_set_ = domain_set_ || set; // a domain given in code (SetDomain) stays set
  }
  PetscCall(PetscOptionsBool("-domain_remove_outside", "Remove (and count) particles that leave the domain instead of stopping", "Sim", remove_outside_, &remove_outside_, NULL));
  PetscCall(PetscOptionsReal("-skin", "Verlet skin (m); 0: -skin_factor times the largest bounding radius", "Sim", skin_, &skin_, NULL));
  PetscCheck(skin_ >= 0 && std::isfinite(skin_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-skin must be a finite distance >= 0 m (0: from -skin_factor), got %g", skin_);
  PetscCall(PetscOptionsReal("-skin_factor", "Skin as a fraction of the largest bounding radius", "Sim", skin_factor_, &skin_factor_, NULL));
  PetscCheck(skin_factor_ > 0 && skin_factor_ <= 10, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-skin_factor must be in (0, 10] (a fraction of the largest bounding radius), got %g", skin_factor_);
  PetscCall(PetscOptionsReal("-material_density", "Particle density (kg/m^3)", "Sim", mat_.density, &mat_.density, NULL));
  PetscCheck(mat_.density > 0 && std::isfinite(mat_.density), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-material_density must be positive (kg/m^3), got %g", mat_.density);
  PetscCall(PetscOptionsReal("-material_E", "Particle Young's modulus (Pa; 0: the contact law's)", "Sim", mat_.E, &mat_.E, NULL));
  PetscCall(PetscOptionsReal("-material_nu", "Particle Poisson's ratio", "Sim", mat_.nu, &mat_.nu, NULL));
  {
    char    *names[16];
    PetscInt nm = 16;
    PetscCall(PetscOptionsStringArray("-materials", "Further materials a,b,...: each reads -a_material_density, -a_material_E, -a_material_nu; a shape takes one by -shape_material a", "Sim",
                                      names, &nm, &set));
    mats_.assign(1, mat_);
    for (PetscInt i = 0; set && i < nm; ++i) {
      Material m = mat_; // unset values follow the default material
      m.name     = names[i];
      PetscCall(PetscFree(names[i]));
      PetscCheck(!m.name.empty(), comm_, PETSC_ERR_ARG_WRONG, "-materials: empty material name");
      for (const Material &o : mats_) PetscCheck(o.name != m.name, comm_, PETSC_ERR_ARG_WRONG, "-materials names \"%s\" twice", m.name.c_str());
      const std::string pre = "-" + m.name + "_material_";
      PetscCall(PetscOptionsReal((pre + "density").c_str(), "Density of this material (kg/m^3)", "Sim", m.density, &m.density, NULL));
      PetscCheck(m.density > 0 && std::isfinite(m.density), comm_, PETSC_ERR_ARG_OUTOFRANGE, "%sdensity must be positive (kg/m^3), got %g", pre.c_str(), m.density);
      PetscCall(PetscOptionsReal((pre + "E").c_str(), "Young's modulus of this material (Pa)", "Sim", m.E, &m.E, NULL));
      PetscCall(PetscOptionsReal((pre + "nu").c_str(), "Poisson's ratio of this material", "Sim", m.nu, &m.nu, NULL));
      mats_.push_back(m);
    }
  }
  PetscCall(PetscOptionsReal("-max_velocity", "A particle faster than this stops the run as unstable (m/s)", "Sim", max_velocity_, &max_velocity_, NULL));
  PetscCheck(max_velocity_ > 0 && !std::isnan(max_velocity_), comm_, PETSC_ERR_ARG_OUTOFRANGE, "-max_velocity must be a positive speed (m/s), got %g", max_velocity_);
  PetscCall(inter_.SetFromOptions(PetscOptionsObject)); // the pair pipeline's own options
  nw = 16;
  PetscCall(PetscOptionsStringArray("-walls", "Further walls a,b,...: each made from -a_wall_type and its options under the prefix a_", "Sim", wnames, &nw, &set));
  if (!set) nw = 0;
  PetscOptionsEnd();
  PetscCall(inter_.SetFromOptionsReach(comm_));
  PetscCall(decomp_.SetFromOptions(comm_));
  PetscCall(sleep_.SetFromOptions(comm_));
  PetscCall(out_.SetFromOptions(comm_));
  if (steps_ < 0 && t_final_ < 0 && default_t_final_ >= 0) t_final_ = default_t_final_;

  // Objects a driver gave in code (SetContactLaw, SetIntegrator, AddWall) are kept.
  if (!law_) PetscCall(ContactLawCreate(comm_, NULL, &law_));
  PetscCall(law_->SetUp());
  if (!integ_) PetscCall(IntegratorCreate(comm_, NULL, &integ_));
  if (!det_) PetscCall(DetectorCreate(comm_, NULL, &det_));
  std::unique_ptr<Wall> w;
  if (!options_wall_made_) PetscCall(WallCreate(comm_, NULL, &w)); // the driver's SetWall stands for it
  if (w) walls_.push_back(std::move(w));
  for (PetscInt i = 0; i < nw; ++i) {
    const std::string pre = std::string(wnames[i]) + "_";
    PetscCall(PetscFree(wnames[i]));
    PetscCall(WallCreate(comm_, pre.c_str(), &w));
    PetscCheck(w, comm_, PETSC_ERR_ARG_WRONG, "-walls names \"%s\", but -%swall_type is not given (valid types: plane, box)", pre.substr(0, pre.size() - 1).c_str(), pre.c_str());
    walls_.push_back(std::move(w));
  }
  planes_.clear(), plane_E_.clear(), plane_nu_.clear();
  for (auto &wall : walls_)
    for (const WallPlane &p : wall->Planes()) planes_.push_back(p), plane_E_.push_back(wall->E()), plane_nu_.push_back(wall->Nu());
  PetscFunctionReturn(0);
}

// -shape_material NAME under prefix (empty: the default material).
static PetscErrorCode ShapeMaterialOption(const char prefix[], std::string *name)
{
  char      buf[256] = "";
  PetscBool set;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(NULL, prefix, "-shape_material", buf, sizeof buf, &set));
  *name = set ? buf : "";
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::AddShapeFromOptions(const char prefix[], PetscInt *index)
{
  std::unique_ptr<Shape> s;
  PetscFunctionBegin;
  PetscCall(ShapeCreateType(comm_, prefix, SHAPE_SPHERE, &s));
  PetscCall(AddDriverShape(prefix, std::move(s), index));
  PetscFunctionReturn(0);
}

// Reads the options of a shape made by ShapeCreateType, sets it up and adds it.
PetscErrorCode SimImpl::AddDriverShape(const char prefix[], std::unique_ptr<Shape> s, PetscInt *index)
{
  PetscBool   view = PETSC_FALSE;
  PetscInt    i;
  std::string mat;
  PetscFunctionBegin;
  PetscCall(ShapeSetFromOptions(*s));
  PetscCall(s->SetUp());
  PetscCall(PetscOptionsGetBool(NULL, prefix, "-shape_view", &view, NULL));
  if (view) PetscCall(s->View(PETSC_VIEWER_STDOUT_(comm_)));
  PetscCall(AddShape(s->Template(), &i));
  PetscCall(ShapeMaterialOption(prefix, &mat));
  SetShapeMaterial(i, mat);
  if (index) *index = i;
  PetscFunctionReturn(0);
}

void SimImpl::SetShapeMaterial(PetscInt s, const std::string &name)
{
  if ((size_t)s >= tmat_name_.size()) tmat_name_.resize(s + 1);
  tmat_name_[s] = name;
}

PetscErrorCode SimImpl::AddShapesFromOptions(const char prefix[], std::unique_ptr<Shape> fallback)
{
  char      file[PETSC_MAX_PATH_LEN] = "", as[32] = "native";
  PetscBool set;
  PetscFunctionBegin;
  PetscOptionsBegin(comm_, prefix, "Shapes of the run", "Sim");
  PetscCall(PetscOptionsString("-shape_library", "Shape library (HDF5, docs/shape-library.md) whose every template the run uses", "Sim", file, file, sizeof file, &set));
  PetscCall(PetscOptionsString("-shape_library_as", "Representation of the library's templates in the DEM: sh | ls | sphere | native", "Sim", as, as, sizeof as, NULL));
  PetscOptionsEnd();
  if (!set || !file[0]) {
    if (fallback) PetscCall(AddDriverShape(prefix, std::move(fallback), NULL));
    else PetscCall(AddShapeFromOptions(prefix, NULL));
    PetscFunctionReturn(0);
  }
  {
    // An option file written for one grain (-shape_type ...) used with a library: say what the
    // type does now rather than leave PETSc's "set but never used" warning to explain it.
    char      type[64] = "";
    PetscBool tset;
    PetscCall(PetscOptionsGetString(NULL, prefix, "-shape_type", type, sizeof type, &tset));
    if (tset && std::string(type) != as)
      PetscCall(PetscPrintf(comm_, "Note: -shape_type %s is not used: the grains are the templates of -shape_library %s, built as -shape_library_as %s\n", type, file, as));
  }
  ShapeLibraryLoadInfo info;
  const PetscInt       first = lib_.Size();
  std::string          mat;
  PetscCall(ShapeLibraryLoad(comm_, prefix, file, as, &lib_, &info));
  PetscCall(ShapeMaterialOption(prefix, &mat));
  for (PetscInt s = first; s < lib_.Size(); ++s) SetShapeMaterial(s, mat);
  lib_file_ = file, lib_as_ = as;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::AddShape(std::shared_ptr<const ShapeTemplate> t, PetscInt *index)
{
  PetscFunctionBegin;
  PetscCheck(t, comm_, PETSC_ERR_ARG_NULL, "No shape template given");
  PetscCheck(t->volume > 0 && t->inertia.minCoeff() > 0 && t->bounding_radius > 0, comm_, PETSC_ERR_ARG_WRONG,
             "Shape \"%s\" has no valid mass properties (volume %g, inertia %g %g %g, bounding radius %g)", t->name.c_str(), t->volume, t->inertia[0], t->inertia[1], t->inertia[2],
             t->bounding_radius);
  PetscCheck(NarrowPhaseGetKernel(t->kind), comm_, PETSC_ERR_ARG_WRONG, "Shape type %s has no narrow-phase kernel registered", t->type.c_str());
  // Non-spherical grains touch through their surface nodes only: none means grains pass through everything.
  PetscCheck(NarrowPhaseKindOps(t->kind).exact_pair || t->nodes.size() > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "Shape \"%s\" (type %s) has no surface nodes, so its grains could never touch anything: give -shape_%s_nodes N with N > 0", t->name.c_str(), t->type.c_str(), t->type.c_str());
  const PetscInt i = lib_.Add(std::move(t));
  if (index) *index = i;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::AddParticles(const std::vector<ParticleRecord> &parts)
{
  PetscInt n = (PetscInt)parts.size(), off = 0, tot = 0;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Exscan(&n, &off, 1, MPIU_INT, MPI_SUM, comm_));
  if (rank_ == 0) off = 0;
  PetscCallMPI(MPI_Allreduce(&n, &tot, 1, MPIU_INT, MPI_SUM, comm_));
  for (PetscInt i = 0; i < n; ++i) {
    ParticleRecord p = parts[i];
    PetscCheck(p.shape >= 0 && p.shape < lib_.Size(), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Particle %" PetscInt_FMT " refers to shape %" PetscInt_FMT ", but the library holds %" PetscInt_FMT " shapes", i, p.shape, lib_.Size());
    const double nq = std::sqrt(p.q[0] * p.q[0] + p.q[1] * p.q[1] + p.q[2] * p.q[2] + p.q[3] * p.q[3]);
    PetscCheck(nq > 0 && std::isfinite(nq), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Particle %" PetscInt_FMT " has an invalid orientation quaternion", i);
    for (int k = 0; k < 4; ++k) p.q[k] /= nq;
    p.gid = next_gid_ + off + i;
    pending_.push_back(p);
  }
  next_gid_ += tot;
  PetscFunctionReturn(0);
}

double SimImpl::LocalDamping() const { return integ_ ? integ_->LocalDamping() : 0.0; }

// -steps counts steps from now (after a restart: beyond the checkpoint);
// -t_final is an absolute time; with both, the run ends at whichever comes first.
PetscInt SimImpl::StepsToRun() const
{
  PetscInt n = -1;
  if (t_final_ >= 0 && dt_ > 0) n = (PetscInt)std::max(0.0, std::min((double)PETSC_MAX_INT, std::ceil((t_final_ - time_) / dt_ - 1e-9)));
  if (steps_ >= 0) n = n < 0 ? steps_ : std::min(n, steps_);
  return n;
}

// Fills the derived per-particle arrays (owned and ghost) from the shape index.
void SimImpl::UpdateDerived()
{
  const PetscInt n = n_owned_ + n_ghost_;
  mass_.resize(n), imass_.resize(n), inertia_.resize(3 * n), bradius_.resize(n), round_.resize(n);
  for (PetscInt i = 0; i < n; ++i) {
    const PetscInt s = fl_.shape[i];
    mass_[i]         = tmass_[s];
    imass_[i]        = (fl_.flags[i] & PARTICLE_FIXED) ? 0.0 : tmass_[s];
    for (int k = 0; k < 3; ++k) inertia_[3 * i + k] = tinertia_[3 * s + k];
    bradius_[i] = lib_[s].bounding_radius;
    round_[i]   = NarrowPhaseKindOps(lib_[s].kind).isotropic;
  }
}

ParticleArrays SimImpl::Arrays()
{
  ParticleArrays a;
  a.n = n_owned_, a.x = fl_.x, a.v = fl_.v, a.w = fl_.w, a.q = fl_.q, a.f = fl_.f, a.t = fl_.t;
  a.mass = imass_.data(), a.inertia = inertia_.data(), a.round = round_.data();
  if (sleep_.On()) {
    a.frozen = sleep_.Frozen(n_owned_, fl_.calm);
  }
  return a;
}

PetscErrorCode SimImpl::CheckTimeStep()
{
  PetscFunctionBegin;
  dt_crit_ = PETSC_MAX_REAL;
  for (PetscInt s = 0; s < lib_.Size(); ++s) {
    const ShapeTemplate &t = lib_[s];
    const double         R = 0.5 * t.equivalent_diameter; // a sphere's radius
    dt_crit_               = std::min(dt_crit_, law_->CriticalTimeStep(tmass_[s], R, mats_[tmat_[s]].E, mats_[tmat_[s]].nu, 0));
  }
  // Flat faces: under a law whose force follows the intruding area (feng) a face is
  // far stiffer than a curved contact. Its normal mode on a wall (mass m) and face
  // to face (m/2) must be resolved whatever the damping (docs/contact.md).
  dt_face_wall_ = dt_face_pair_ = PETSC_MAX_REAL;
  PetscInt face_tpl = -1;
  double   face_area = 0, face_k = 0;
  const bool area_law = law_->FaceStiffness(1.0, 1.0) > 0; // point laws: no face search
  for (PetscInt s = 0; area_law && s < lib_.Size(); ++s) {
    const ShapeTemplate &t = lib_[s];
    if (inter_.Exact(s)) continue; // one exact point: no face
    double       u[3], r2 = 0;
    const double A = SurfaceNodesFlattestPatch(t.nodes, 1e-3 * t.equivalent_diameter, u, &r2), Kn = law_->FaceStiffness(A, t.equivalent_diameter);
    if (!(Kn > 0)) continue;
    // The face also rocks (stiffness Kn r2, r2 its in-plane second moment) and, under a law whose
    // tangential stiffness follows the face's (feng's ratio form, Kt), slides with the rocking it
    // drives about the face's plane h below the centroid: the larger eigenvalue of the sliding-
    // rocking pair [[Kt/m, Kt h/m], [Kt h/I, (Kt h^2 + Kn r2)/I]], I the smallest principal moment.
    double h = 0;
    for (PetscInt i = 0; i < t.nodes.size(); ++i) h = std::max(h, u[0] * t.nodes.x[i] + u[1] * t.nodes.y[i] + u[2] * t.nodes.z[i]);
    const double m = tmass_[s], I = mats_[tmat_[s]].density * t.inertia.minCoeff(), Kt = law_->FaceTangentialRatio() * Kn;
    double       K = Kn;
    if (I > 0) {
      const double a11 = Kt / m, a12 = Kt * h / m, a21 = Kt * h / I, a22 = (Kt * h * h + Kn * r2) / I, tr = a11 + a22, det = a11 * a22 - a12 * a21;
      K = std::max(K, m * 0.5 * (tr + std::sqrt(std::max(0.0, tr * tr - 4 * det))));
    }
    const double dw = 2 * std::sqrt(tmass_[s] / K);
    if (dw < dt_face_wall_) dt_face_wall_ = dw, dt_face_pair_ = dw / std::sqrt(2.0), face_tpl = s, face_area = A, face_k = K;
  }
  const char *face_name = face_tpl < 0 ? "" : (lib_[face_tpl].name.empty() ? lib_[face_tpl].type.c_str() : lib_[face_tpl].name.c_str());
  if (dt_ <= 0 && default_dt_fraction_ > 0) dt_ = std::min(default_dt_fraction_ * dt_crit_, 0.5 * dt_face_pair_);
  PetscCheck(dt_ > 0, comm_, PETSC_ERR_ARG_WRONG, "No time step: give -dt (s); the critical time step of this scene is %g s", dt_crit_);
  {
    PetscBool quiet = PETSC_FALSE;
    PetscCall(PetscOptionsGetBool(NULL, NULL, "-dt_quiet", &quiet, NULL));
    if (!quiet) PetscCall(PetscPrintf(comm_, "Critical time step %.4g s (contact law %s); dt %.4g s = %.3g of it\n", dt_crit_, law_->Type().c_str(), dt_, dt_ / dt_crit_));
    if (!quiet && face_tpl >= 0)
      PetscCall(PetscPrintf(comm_, "Flattest face: %.3g mm^2 on %s, %.3g N/m stiff: critical step %.4g s on a wall, %.4g s face to face\n", face_area * 1e6, face_name,
                            face_k, dt_face_wall_, dt_face_pair_));
    if (face_tpl >= 0 && dt_ > dt_face_pair_ && dt_ <= dt_face_wall_ && !dt_force_)
      PetscCall(PetscPrintf(comm_,
                            "Warning: dt %g s is above the critical step %g s of two grains of %s meeting face to face (a face of %.3g mm^2 is %.3g N/m stiff under %s): such contacts "
                            "will chatter. Lower -dt, or -contact_cs, or pass -dt_force to silence this\n",
                            dt_, dt_face_pair_, face_name, face_area * 1e6, face_k, law_->Type().c_str()));
  }
  PetscCheck(dt_ <= dt_safety_ * dt_crit_ || dt_force_, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-dt %g s is above %g (-dt_safety) of the critical time step %g s of contact law %s: the run would be unstable. Lower -dt, or pass -dt_force to run anyway", dt_,
             dt_safety_, dt_crit_, law_->Type().c_str());
  PetscCheck(face_tpl < 0 || dt_ <= dt_face_wall_ || dt_force_, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-dt %g s is above the critical step %g s of a flat face of shape %s on a wall (the face carries %.3g mm^2 of nodes and is %.3g N/m stiff under %s, which grows with "
             "-contact_cs and the face area): it would chatter. Lower -dt below %g s (or %g s for faces meeting face to face), or -contact_cs, or pass -dt_force to run anyway",
             dt_, dt_face_wall_, face_name, face_area * 1e6, face_k, law_->Type().c_str(), dt_face_wall_, dt_face_pair_);
  PetscFunctionReturn(0);
}

// Grains that go through the node path (every template but an exact sphere) touch walls
// and grains only through their surface nodes. Nodes that cannot carry a contact are
// refused here: none at all, or so few that a wall coming from some direction gets more
// than halfway from the surface to the centre before it meets one (one node: the grain
// turns and sinks through the floor).
PetscErrorCode SimImpl::CheckContactNodes()
{
  std::vector<double> dx, dy, dz;
  PetscFunctionBegin;
  SphereDirections(200, dx, dy, dz);
  for (PetscInt s = 0; s < lib_.Size(); ++s) {
    if (inter_.Exact(s)) continue;
    const ShapeTemplate &t    = lib_[s];
    const char          *name = t.name.empty() ? t.type.c_str() : t.name.c_str();
    const bool           ball = NarrowPhaseKindOps(t.kind).exact_pair; // a kind of exact contacts, sent to the node path
    PetscCheck(t.nodes.size() > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "Shape %" PetscInt_FMT " (%s, type %s) has no surface nodes, so its grains could never touch anything%s: give -shape_%s_nodes N with N > 0%s", s, name, t.type.c_str(),
               ball ? " on the node path (-contact_sphere_analytic 0)" : "", t.type.c_str(), ball ? ", or leave -contact_sphere_analytic on" : "");
    double worst = PETSC_MAX_REAL, hn_w = 0, rho_w = 0;
    size_t kw    = 0;
    for (size_t k = 0; k < dx.size(); ++k) {
      double hn = -PETSC_MAX_REAL; // how far the nodes reach along this direction
      for (PetscInt i = 0; i < t.nodes.size(); ++i) hn = std::max(hn, dx[k] * t.nodes.x[i] + dy[k] * t.nodes.y[i] + dz[k] * t.nodes.z[i]);
      if (hn >= 0.5 * t.bounding_radius) continue; // no surface point is farther than the bounding radius
      // How far the surface reaches: its outermost point along the ray, from the SDF (> 0 inside).
      double rho = t.bounding_radius;
      if (t.sdf) {
        const int n = 64;
        double    lo = -1, hi = t.bounding_radius;
        for (int j = n; j >= 0 && lo < 0; --j) {
          const double r = t.bounding_radius * j / n, p[3] = {r * dx[k], r * dy[k], r * dz[k]};
          if (t.sdf(t, p, nullptr) > 0) lo = r;
          else hi = r;
        }
        if (lo < 0) continue; // the ray misses the solid (a hollow or a bend): nothing to carry there
        for (int it = 0; it < 30; ++it) {
          const double r = 0.5 * (lo + hi), p[3] = {r * dx[k], r * dy[k], r * dz[k]};
          (t.sdf(t, p, nullptr) > 0 ? lo : hi) = r;
        }
        rho = lo;
      }
      if (rho > 0 && hn / rho < worst) worst = hn / rho, kw = k, hn_w = hn, rho_w = rho;
    }
    PetscCheck(worst >= 0.5, comm_, PETSC_ERR_ARG_OUTOFRANGE,
               "Shape %" PetscInt_FMT " (%s, type %s): its %" PetscInt_FMT " surface nodes cannot carry a contact. Along the direction (%.3f, %.3f, %.3f) the surface lies %g m from the centre, "
               "but the nodes reach only %g m, so a wall or grain coming from there gets %.0f%% of the way to the centre before it touches a node (grains would sink through floors). "
               "Give more nodes (-shape_%s_nodes; at least 50 for a convex grain)",
               s, name, t.type.c_str(), t.nodes.size(), dx[kw], dy[kw], dz[kw], rho_w, hn_w, 100 * (1 - hn_w / rho_w), t.type.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::SetUp()
{
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(REEF_Setup, 0, 0, 0, 0));
  PetscCheck(law_, comm_, PETSC_ERR_ORDER, "Call SimImpl::SetFromOptions() before SimImpl::SetUp()");
  PetscCheck(lib_.Size() > 0, comm_, PETSC_ERR_ORDER, "The simulation has no shapes: add one before SetUp()");
  tmass_.resize(lib_.Size()), tinertia_.resize(3 * lib_.Size());
  tmat_.assign(lib_.Size(), 0);
  tmat_name_.resize(lib_.Size());
  bool one_elastic = true; // every material has the same E and nu (the fused sphere kernel takes one pair)
  for (PetscInt s = 0; s < lib_.Size(); ++s) {
    const std::string &nm = tmat_name_[s];
    if (nm.empty()) continue;
    std::string valid;
    for (size_t m = 1; m < mats_.size(); ++m) {
      if (mats_[m].name == nm) tmat_[s] = (PetscInt)m;
      valid += (m > 1 ? ", " : "") + mats_[m].name;
    }
    PetscCheck(tmat_[s] > 0, comm_, PETSC_ERR_ARG_WRONG, "Shape %" PetscInt_FMT " (%s) asks for material \"%s\" (-shape_material), which -materials does not name (it names: %s)", s,
               lib_[s].name.c_str(), nm.c_str(), valid.empty() ? "none" : valid.c_str());
    one_elastic = one_elastic && mats_[tmat_[s]].E == mat_.E && mats_[tmat_[s]].nu == mat_.nu;
  }
  for (PetscInt s = 0; s < lib_.Size(); ++s) {
    const double rho = mats_[tmat_[s]].density;
    tmass_[s]        = rho * lib_[s].volume;
    for (int k = 0; k < 3; ++k) tinertia_[3 * s + k] = rho * lib_[s].inertia[k];
  }
  PetscCall(inter_.SetKinds(lib_)); // the pipeline's kind policy: which templates take exact contacts
  const bool all_exact = inter_.AllExact(), all_isotropic = inter_.AllIsotropic();
  PetscCall(CheckContactNodes());
  // Spheres without friction feel no torque: no rotation is integrated.
  rotate_      = !(all_isotropic && law_->Friction() <= 0);
  // History: tangential springs, and the damping state of pairs that go through the node path.
  use_history_ = law_->NeedsHistory() || (law_->Damped() && !all_exact);
  batch_       = inter_.Fused(*law_, one_elastic);
  PetscCall(inter_.BuildPatches(lib_));
  if (skin_ <= 0) skin_ = skin_factor_ * lib_.MaxBoundingRadius();
  PetscCall(CheckTimeStep());
  {
    InteractionSetup is;
    is.law = law_.get(), is.history = use_history_ ? &history_ : nullptr, is.lib = &lib_, is.mats = &mats_, is.tmat = &tmat_;
    is.planes = &planes_, is.plane_E = &plane_E_, is.plane_nu = &plane_nu_, is.E = mat_.E, is.nu = mat_.nu;
    is.batch = batch_, is.record = record_contacts_;
    is.sleep = sleep_.On(), is.sleep_cache = sleep_.Cache(), is.sleep_steps = sleep_.Steps();
    inter_.SetUp(is);
  }
  if (!out_.restart_file.empty()) PetscCall(ReadCheckpoint(out_.restart_file));
  if (!out_.restart_file.empty() && out_.output_interval > 0) PetscCall(ReadSnapshotList()); // the restart appends to the series
  PetscCall(CheckRunLength());
  PetscCall(CreateSwarm());
  PetscCall(Rebuild());
  if (!restarted_) PetscCall(ComputeForces()); // a checkpoint carries the forces of its state
  setup_ = true;
  PetscCall(PetscLogEventEnd(REEF_Setup, 0, 0, 0, 0));
  if (out_.output_interval > 0 && out_.restart_file.empty()) PetscCall(WriteSnapshot());
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Step()
{
  PetscFunctionBegin;
  PetscCheck(setup_, comm_, PETSC_ERR_ORDER, "Call SimImpl::SetUp() before stepping");
  if (!held_) PetscCall(GetFields());
  ParticleArrays a = Arrays();
  PetscCall(PetscLogEventBegin(REEF_Integrate, 0, 0, 0, 0));
  PetscCall(integ_->Predict(a, dt_, rotate_));
  PetscCall(PetscLogEventEnd(REEF_Integrate, 0, 0, 0, 0));
  time_ += dt_;
  ++step_;
  // Rebuild ghosts and neighbours only when some particle moved half the skin;
  // one reduction carries that, the particles still to insert and a bad-state flag.
  double dmax = 0, bad = 0;
  for (PetscInt i = 0; i < n_owned_; ++i) {
    const double d0 = fl_.x[3 * i] - fl_.xref[3 * i], d1 = fl_.x[3 * i + 1] - fl_.xref[3 * i + 1], d2 = fl_.x[3 * i + 2] - fl_.xref[3 * i + 2];
    const double *v = fl_.v + 3 * i, *w = fl_.w + 3 * i;
    const double  d = d0 * d0 + d1 * d1 + d2 * d2, s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    dmax = d > dmax ? d : dmax;
    if (!(d <= PETSC_MAX_REAL && s2 <= max_velocity_ * max_velocity_ && std::isfinite(w[0] + w[1] + w[2]))) bad = 1; // NaN fails too
  }
  double loc[4] = {dmax, bad, (double)pending_.size(), (double)InterruptSignal()}, glob[4];
  PetscCallMPI(MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_MAX, comm_));
  stop_signal_ = (int)glob[3]; // a signal on one rank stops them all, after the same step
  if (glob[1] > 0) PetscCall(CheckState()); // collective: names the step, the particle and the cause
  const double gmax = glob[0], gpend = glob[2];
  double       wmove = 0; // how far a moving wall went since the wall candidates were found
  for (const WallPlane &pl : planes_) {
    const double t0 = std::max(t_rebuild_, pl.t_move), sp = std::sqrt(pl.v[0] * pl.v[0] + pl.v[1] * pl.v[1] + pl.v[2] * pl.v[2]);
    if (time_ > t0) wmove = std::max(wmove, sp * (time_ - t0));
  }
  if (std::sqrt(gmax) > 0.5 * skin_ || wmove > 0.5 * skin_ || gpend) PetscCall(Rebuild());
  else PetscCall(UpdateGhosts());
  PetscCall(ComputeForces());
  if (sleep_.On()) PetscCall(UpdateSleep());
  a = Arrays();
  PetscCall(PetscLogEventBegin(REEF_Integrate, 0, 0, 0, 0));
  integ_->DampForces(a);
  PetscCall(integ_->Correct(a, dt_, rotate_));
  PetscCall(PetscLogEventEnd(REEF_Integrate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// Stops the run, on every rank, at the first particle whose state is not finite or too fast.
PetscErrorCode SimImpl::CheckState()
{
  double bad[6] = {-1, 0, 0, 0, 0, 0}; // gid, cause, value, x, y, z
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n_owned_ && bad[0] < 0; ++i) {
    const double *x = fl_.x + 3 * i, *v = fl_.v + 3 * i, *w = fl_.w + 3 * i;
    const double  s = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    int           cause = 0;
    if (!std::isfinite(x[0] + x[1] + x[2])) cause = 1;
    else if (!std::isfinite(s + w[0] + w[1] + w[2])) cause = 2;
    else if (s > max_velocity_) cause = 3;
    if (cause) bad[0] = (double)fl_.gid[i], bad[1] = cause, bad[2] = s, bad[3] = x[0], bad[4] = x[1], bad[5] = x[2];
  }
  std::vector<double> all(6 * size_);
  PetscCallMPI(MPI_Allgather(bad, 6, MPI_DOUBLE, all.data(), 6, MPI_DOUBLE, comm_));
  for (PetscMPIInt r = 0; r < size_; ++r) {
    const double *b = &all[6 * r];
    if (b[0] < 0) continue;
    const char *why = b[1] == 1 ? "its position is not finite" : b[1] == 2 ? "its velocity is not finite" : "its speed exceeds -max_velocity";
    SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED,
            "Simulation unstable at step %" PetscInt_FMT " (t = %g s): particle %.0f %s (speed %g m/s, position %g %g %g). Likely causes: dt too large for the contact stiffness "
            "(critical %g s, dt %g s) or particles released too deeply overlapping",
            step_, time_, b[0], why, b[2], b[3], b[4], b[5], dt_crit_, dt_);
  }
  PetscFunctionReturn(0);
}

InteractionInput SimImpl::PairInput()
{
  InteractionInput in;
  in.n_owned = n_owned_, in.n_ghost = n_ghost_;
  in.x = fl_.x, in.v = fl_.v, in.w = fl_.w, in.shape = fl_.shape, in.calm = fl_.calm, in.gid = fl_.gid;
  in.mass = mass_.data(), in.radius = bradius_.data(), in.round = round_.data(), in.rot = rot_.data();
  in.time = time_, in.dt = dt_, in.step = step_;
  in.f = fl_.f, in.t = fl_.t;
  return in;
}

PetscErrorCode SimImpl::ComputeForces()
{
  InteractionResult res;
  PetscFunctionBegin;
  // Gravity first; then every pair's force and torque (Interactions::Compute).
  for (PetscInt i = 0; i < n_owned_ + n_ghost_; ++i)
    for (int k = 0; k < 3; ++k) fl_.f[3 * i + k] = mass_[i] * gravity_[k], fl_.t[3 * i + k] = 0;
  // Rotation matrices once per particle, not once per pair side.
  rot_.resize(9 * (size_t)(n_owned_ + n_ghost_));
  for (PetscInt i = 0; i < n_owned_ + n_ghost_; ++i)
    if (!(round_[i] && inter_.Exact(fl_.shape[i]))) QuatToMatrix(fl_.q + 4 * i, &rot_[9 * i]);
  PetscCall(inter_.Compute(PairInput(), &res));
  potential_contact_ = res.potential, n_contacts_local_ = res.contacts;
  PetscFunctionReturn(0);
}

// A snapshot or checkpoint that could not be written (reported, and kept by OutputFailure)
// ends the run, not the program: any other error goes on up.
PetscErrorCode SimImpl::KeepOutputFailure(PetscErrorCode ierr)
{
  PetscFunctionBegin;
  if (ierr == PETSC_ERR_FILE_WRITE && !OutputFailure().empty()) PetscFunctionReturn(0);
  PetscFunctionReturn(ierr);
}

PetscErrorCode SimImpl::Run()
{
  PetscLogStage stage;
  PetscFunctionBegin;
  PetscCheck(setup_, comm_, PETSC_ERR_ORDER, "Call SimImpl::SetUp() before Run()");
  if (!options_checked_) PetscCall(CheckUnusedOptions(comm_)); // every option is read by now: a misspelt one stops the run before its work
  options_checked_ = true;
  PetscCall(PetscLogStageGetId("ReefTimeLoop", &stage)); // Run() may be called once per phase
  if (stage < 0) PetscCall(PetscLogStageRegister("ReefTimeLoop", &stage));
  PetscCall(PetscLogStagePush(stage));
  const PetscInt n  = StepsToRun();
  const double   t0 = MPI_Wtime();
  run_total_        = n;
  monitor_t0_ = t0, monitor_step0_ = step_;
  if (out_.monitor_interval > 0) PetscCall(Monitor());
  stop_ = false;
  // SIGTERM/SIGINT (a batch system's time limit, Ctrl-C): the step in progress
  // finishes on every rank, the checkpoint is written and Run returns; the
  // summary says "complete": false and ReefFinalize exits with 128 + signal.
  PetscCall(CatchSignals(true));
  const PetscInt step0 = step_;
  bool           interrupted = false;
  for (PetscInt s = 0; s < n && !stop_; ++s) {
    PetscCall(Step());
    if (hook_) PetscCall(hook_(*self_));
    if (out_.monitor_interval > 0 && step_ % out_.monitor_interval == 0) PetscCall(Monitor());
    // A write that fails (a full disk) stops the run here, as a signal would: its error
    // is reported, the previous checkpoint stays, and the driver still writes its summary.
    if (out_.output_interval > 0 && step_ % out_.output_interval == 0) PetscCall(KeepOutputFailure(WriteSnapshot()));
    if (!out_.checkpoint_file.empty() && out_.checkpoint_interval > 0 && step_ % out_.checkpoint_interval == 0 && OutputFailure().empty()) PetscCall(KeepOutputFailure(WriteCheckpoint(out_.checkpoint_file)));
    if (!OutputFailure().empty()) break;
    if (stop_signal_) {
      interrupted = true;
      break;
    }
  }
  {
    bool any;
    PetscCall(InterruptSignalled(comm_, &any)); // every rank knows the signal
  }
  steps_taken_  = step_ - step0;
  wall_seconds_ = MPI_Wtime() - t0;
  if (!out_.checkpoint_file.empty() && OutputFailure().empty()) PetscCall(KeepOutputFailure(WriteCheckpoint(out_.checkpoint_file)));
  PetscCall(CatchSignals(false));
  if (interrupted)
    PetscCall(PetscPrintf(comm_, "Signal %d: stopped after step %" PetscInt_FMT " (t = %.6e s)%s%s\n", InterruptSignal(), step_, time_,
                          !out_.resume_note.empty()           ? "; " : out_.checkpoint_file.empty() ? "; no -checkpoint given, nothing to restart from" : "; checkpoint written to ",
                          !out_.resume_note.empty() ? out_.resume_note.c_str() : out_.checkpoint_file.c_str()));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Monitor()
{
  SimStats s;
  PetscFunctionBegin;
  PetscCall(Stats(&s));
  const double el = MPI_Wtime() - monitor_t0_, rate = el > 0 ? (step_ - monitor_step0_) / el : 0;
  char asleep[64] = "";
  if (sleep_.On()) PetscCall(PetscSNPrintf(asleep, sizeof(asleep), "  asleep %" PetscInt_FMT, s.n_asleep));
  PetscCall(PetscPrintf(comm_, "step %8" PetscInt_FMT " / %" PetscInt_FMT "  t %.6e s  KE %.6e J  contacts %" PetscInt_FMT "  particles %" PetscInt_FMT "%s  %.1f steps/s\n", step_,
                        monitor_step0_ + run_total_, time_, s.kinetic, s.n_contacts, s.n_particles, asleep, rate));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Stats(SimStats *s)
{
  double   loc[5] = {0, 0, 0, 0, 0}, glob[5];
  PetscInt nl[2] = {n_owned_, n_contacts_local_}, ng[2];
  PetscFunctionBegin;
  if (!held_) PetscCall(GetFields());
  for (PetscInt i = 0; i < n_owned_; ++i) {
    const double *v = fl_.v + 3 * i, *w = fl_.w + 3 * i, *I = inertia_.data() + 3 * i;
    double        R[9], wb[3];
    QuatToMatrix(fl_.q + 4 * i, R);
    MatTVec(R, w, wb);
    loc[0] += 0.5 * mass_[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * (I[0] * wb[0] * wb[0] + I[1] * wb[1] * wb[1] + I[2] * wb[2] * wb[2]);
    loc[1] -= mass_[i] * (gravity_[0] * fl_.x[3 * i] + gravity_[1] * fl_.x[3 * i + 1] + gravity_[2] * fl_.x[3 * i + 2]);
    loc[3] = std::max(loc[3], std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  }
  loc[2] = potential_contact_;
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_SUM, comm_));
  const NarrowStats &ns = inter_.Narrow();
  const double       nloc[3] = {ns.evals, (double)ns.built, (double)ns.served};
  double       nglob[3];
  PetscCallMPI(MPI_Allreduce(nloc, nglob, 3, MPI_DOUBLE, MPI_SUM, comm_));
  s->narrow_evals = nglob[0], s->narrow_lists_built = nglob[1], s->narrow_lists_served = nglob[2];
  s->rank_particles.resize(size_);
  PetscCallMPI(MPI_Allgather(&n_owned_, 1, MPIU_INT, s->rank_particles.data(), 1, MPIU_INT, comm_));
  PetscCallMPI(MPI_Allreduce(&loc[3], &glob[3], 1, MPI_DOUBLE, MPI_MAX, comm_));
  PetscCallMPI(MPI_Allreduce(nl, ng, 2, MPIU_INT, MPI_SUM, comm_));
  s->kinetic = glob[0], s->potential_gravity = glob[1], s->potential_contact = glob[2], s->max_speed = glob[3];
  s->n_particles = ng[0], s->n_contacts = ng[1] / 2;
  {
    double sl[2] = {0, inter_.SleepSkipped()}, sg[2];
    for (PetscInt i = 0; i < n_owned_; ++i) sl[0] += Asleep(i) ? 1 : 0;
    PetscCallMPI(MPI_Allreduce(sl, sg, 2, MPI_DOUBLE, MPI_SUM, comm_));
    s->n_asleep = (PetscInt)sg[0], s->sleep_pairs_skipped = sg[1];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Gather(std::vector<ParticleRecord> &parts)
{
  PetscFunctionBegin;
  if (!sw_) { // before SetUp (a generator looking at the particles added so far): those still to insert
    std::vector<ParticleRecord> mine = pending_;
    PetscCall(AllGatherSorted(mine, parts));
    PetscFunctionReturn(0);
  }
  if (!held_) PetscCall(GetFields());
  std::vector<ParticleRecord> mine(n_owned_);
  for (PetscInt i = 0; i < n_owned_; ++i) {
    ParticleRecord &p = mine[i];
    p.gid = fl_.gid[i], p.shape = fl_.shape[i], p.flags = fl_.flags[i], p.calm = fl_.calm[i];
    for (int k = 0; k < 3; ++k) {
      p.x[k] = fl_.x[3 * i + k], p.v[k] = fl_.v[3 * i + k], p.w[k] = fl_.w[3 * i + k], p.t[k] = fl_.t[3 * i + k];
      p.f[k] = fl_.f[3 * i + k] - mass_[i] * gravity_[k];
    }
    for (int k = 0; k < 4; ++k) p.q[k] = fl_.q[4 * i + k];
  }
  PetscCall(AllGatherSorted(mine, parts));
  PetscFunctionReturn(0);
}

// Every rank's records on every rank, sorted by global id.
PetscErrorCode SimImpl::AllGatherSorted(const std::vector<ParticleRecord> &mine, std::vector<ParticleRecord> &parts) const
{
  PetscFunctionBegin;
  int              nb = (int)(mine.size() * sizeof(ParticleRecord));
  std::vector<int> counts(size_), displs(size_ + 1, 0);
  PetscCallMPI(MPI_Allgather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_));
  for (int r = 0; r < size_; ++r) displs[r + 1] = displs[r] + counts[r];
  PetscCallCXX(parts.resize(displs[size_] / sizeof(ParticleRecord)));
  PetscCallMPI(MPI_Allgatherv(mine.data(), nb, MPI_BYTE, parts.data(), counts.data(), displs.data(), MPI_BYTE, comm_));
  std::sort(parts.begin(), parts.end(), [](const ParticleRecord &a, const ParticleRecord &b) { return a.gid < b.gid; });
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::Contacts(std::vector<PairReport> &out)
{
  std::vector<PairReport> mine;
  PetscFunctionBegin;
  PetscCheck(!batch_ || record_contacts_, comm_, PETSC_ERR_ORDER, "Call SimImpl::SetRecordContacts(true) before SetUp() to report sphere contacts");
  PetscCall(inter_.Reports(PairInput(), &mine));
  int              nb = (int)(mine.size() * sizeof(PairReport));
  std::vector<int> counts(size_), displs(size_ + 1, 0);
  PetscCallMPI(MPI_Allgather(&nb, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_));
  for (int r = 0; r < size_; ++r) displs[r + 1] = displs[r] + counts[r];
  out.resize(displs[size_] / sizeof(PairReport));
  PetscCallMPI(MPI_Allgatherv(mine.data(), nb, MPI_BYTE, out.data(), counts.data(), displs.data(), MPI_BYTE, comm_));
  std::sort(out.begin(), out.end(), [](const PairReport &a, const PairReport &b) { return a.gid_a != b.gid_a ? a.gid_a < b.gid_a : a.gid_b < b.gid_b; });
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::SetParticleVelocity(int64_t gid, const double v[3], const double w[3])
{
  PetscFunctionBegin;
  if (!held_) PetscCall(GetFields());
  for (PetscInt i = 0; i < n_owned_ + n_ghost_; ++i)
    if (fl_.gid[i] == gid) {
      for (int k = 0; k < 3; ++k) fl_.v[3 * i + k] = v[k], fl_.w[3 * i + k] = w[k];
      fl_.calm[i] = 0; // a grain set moving is awake
    }
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::WakeAll(PetscInt *n)
{
  PetscInt asleep = 0;
  PetscFunctionBegin;
  if (n) *n = 0;
  if (!sleep_.On() || !setup_) PetscFunctionReturn(0);
  if (!held_) PetscCall(GetFields());
  for (PetscInt i = 0; i < n_owned_ + n_ghost_; ++i) {
    if (i < n_owned_ && sleep_.Asleep(fl_.calm[i])) ++asleep;
    fl_.calm[i] = 0;
  }
  if (n) PetscCallMPI(MPI_Allreduce(&asleep, n, 1, MPIU_INT, MPI_SUM, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::View(PetscViewer v) const
{
  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(v, "ReefDEM simulation: %" PetscInt_FMT " shapes, dt %g s (critical %g s), domain [%g, %g] x [%g, %g] x [%g, %g], skin %g m\n", lib_.Size(), dt_,
                                   dt_crit_, lo_[0], hi_[0], lo_[1], hi_[1], lo_[2], hi_[2], skin_));
  PetscCall(PetscViewerASCIIPushTab(v));
  {
    size_t   bytes = 0, nodes = 0;
    PetscInt np = n_owned_, ntot = 0;
    PetscCallMPI(MPI_Allreduce(&np, &ntot, 1, MPIU_INT, MPI_SUM, comm_));
    for (PetscInt s = 0; s < lib_.Size(); ++s) bytes += lib_[s].geometry_bytes, nodes += (size_t)lib_[s].nodes.size();
    PetscCall(PetscViewerASCIIPrintf(v, "shape library%s%s%s%s: %" PetscInt_FMT " templates shared by %" PetscInt_FMT " particles, geometry memory %zu bytes (%.3g MB), %zu surface nodes\n",
                                     lib_file_.empty() ? "" : " ", lib_file_.c_str(), lib_as_.empty() ? "" : " as ", lib_as_.c_str(), lib_.Size(), ntot, bytes,
                                     bytes / 1e6, nodes));
  }
  if (law_) PetscCall(law_->View(v));
  if (integ_) PetscCall(integ_->View(v));
  if (det_) PetscCall(det_->View(v));
  for (auto &w : walls_) PetscCall(w->View(v));
  PetscCall(PetscViewerASCIIPrintf(v, "neighbour-list rebuilds so far %" PetscInt_FMT "\n", rebuilds_));
  PetscCall(decomp_.View(v));
  PetscCall(sleep_.View(v, inter_.SleepSkipped()));
  PetscCall(PetscViewerASCIIPrintf(v, "tangential history %s, rotations %s\n", use_history_ ? "kept" : "not allocated (frictionless)", rotate_ ? "integrated" : "skipped (no torque can arise)"));
  PetscCall(PetscViewerASCIIPopTab(v));
  PetscFunctionReturn(0);
}

} // namespace reef
