// Run control: the run length, SIGTERM/SIGINT, the scene a checkpoint belongs
// to (with the documented -restart_allow overrides), and the final-state CSV.
#include <reef/runcontrol.hpp>
#include <reef/private/simimpl.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <time.h>

namespace reef {

namespace {

// FNV-1a, 64 bit: a content hash (not a cryptographic one).
struct Hash64 {
  uint64_t h = 1469598103934665603ull;
  void     Bytes(const void *p, size_t n)
  {
    const unsigned char *c = (const unsigned char *)p;
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  void Real(double x) { Bytes(&x, sizeof(x)); }
  void Str(const std::string &s) { Bytes(s.data(), s.size()); }
};

std::string Hex(uint64_t h)
{
  char b[17];
  std::snprintf(b, sizeof(b), "%016llx", (unsigned long long)h);
  return b;
}

std::string G17(double x)
{
  char b[32];
  std::snprintf(b, sizeof(b), "%.17g", x);
  return b;
}

// What an object's View prints, as a string (on every rank).
template <class T>
PetscErrorCode ViewText(const T &obj, std::string *text)
{
  char       *buf = nullptr;
  size_t      len = 0;
  PetscViewer v;
  PetscFunctionBegin;
  FILE *fp = open_memstream(&buf, &len);
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed");
  PetscCall(PetscViewerASCIIOpenWithFILE(PETSC_COMM_SELF, fp, &v));
  PetscCall(obj.View(v));
  PetscCall(PetscViewerDestroy(&v));
  std::fclose(fp);
  *text = std::string(buf, len);
  std::free(buf);
  while (!text->empty() && (text->back() == '\n' || text->back() == ' ')) text->pop_back();
  for (char &c : *text)
    if (c == '\n') c = ';';
  PetscFunctionReturn(0);
}

struct sigaction old_term, old_int;

// The one SIGTERM/SIGINT handler (SimImpl::Run, and drivers between runs): the first
// signal is remembered, a second kills; the same signal again within a second is one
// request delivered twice (timeout(1) signals the child and then its process group).
volatile sig_atomic_t first_signal = 0;
struct timespec       first_signal_time;

void OnSignal(int sig)
{
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now); // async-signal-safe
  if (InterruptSignal()) {
    if (first_signal == sig && now.tv_sec - first_signal_time.tv_sec < 1) return;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  first_signal = sig, first_signal_time = now;
  SetInterruptSignal(sig);
}

PetscErrorCode InstallHandler(struct sigaction *was_term, struct sigaction *was_int)
{
  struct sigaction sa;
  PetscFunctionBegin;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  PetscCheck(sigaction(SIGTERM, &sa, was_term) == 0 && sigaction(SIGINT, &sa, was_int) == 0, PETSC_COMM_SELF, PETSC_ERR_SYS, "Cannot install the SIGTERM/SIGINT handler");
  PetscFunctionReturn(0);
}

} // namespace

PetscInt OutputFieldWidth(const std::string &f)
{
  if (f == "velocity" || f == "omega" || f == "force" || f == "torque") return 3;
  if (f == "quaternion") return 4;
  if (f == "shape" || f == "gid") return 1;
  return 0;
}

std::string ShapeTemplateHash(const ShapeTemplate &t)
{
  Hash64 h;
  h.Str(t.type);
  h.Real((double)t.kind);
  for (double x : {t.volume, t.apparent_volume, t.bounding_radius, t.equivalent_diameter, t.inertia[0], t.inertia[1], t.inertia[2]}) h.Real(x);
  for (const auto *a : {&t.nodes.x, &t.nodes.y, &t.nodes.z, &t.nodes.w}) h.Bytes(a->data(), a->size() * sizeof(double));
  if (t.sdf) { // the geometry itself, sampled on 3 shells of 64 directions
    std::vector<double> x, y, z;
    SphereDirections(64, x, y, z);
    for (double s : {0.3, 0.7, 1.0})
      for (size_t i = 0; i < x.size(); ++i) {
        const double p[3] = {s * t.bounding_radius * x[i], s * t.bounding_radius * y[i], s * t.bounding_radius * z[i]};
        h.Real(t.sdf(t, p, nullptr));
      }
  }
  return Hex(h.h);
}

PetscErrorCode SimImpl::SceneDescription(std::vector<std::pair<std::string, std::string>> *parts) const
{
  std::string text;
  PetscFunctionBegin;
  parts->clear();
  {
    std::ostringstream o;
    for (PetscInt s = 0; s < lib_.Size(); ++s)
      o << (s ? "; " : "") << "shape " << s << ": " << lib_[s].type << ", bounding radius " << G17(lib_[s].bounding_radius) << " m, volume " << G17(lib_[s].volume) << " m^3, "
        << lib_[s].nodes.size() << " nodes, hash " << ShapeTemplateHash(lib_[s]);
    parts->push_back({"shapes", o.str()});
  }
  parts->push_back({"particles", ""}); // filled by the checkpoint writer (the count is global)
  PetscCall(ViewText(*law_, &text));
  // How pairs reach the law changes the forces as much as its parameters do.
  text += std::string("; spheres ") + (inter_.Options().analytic ? "analytic" : "by their nodes (-contact_sphere_analytic 0)") + ", node depth " + (law_->SmoothDepth() ? "smooth" : "deepest") +
          " (-contact_point_depth), node patches " + (inter_.Options().node_patches ? "on" : "off");
  parts->push_back({"law", text});
  {
    // One material reads as it always has; named ones (-materials) follow with their shapes.
    std::string m = "density " + G17(mat_.density) + " kg/m^3, E " + G17(mat_.E) + " Pa, nu " + G17(mat_.nu);
    for (size_t k = 1; k < mats_.size(); ++k) {
      m += "; " + mats_[k].name + ": density " + G17(mats_[k].density) + " kg/m^3, E " + G17(mats_[k].E) + " Pa, nu " + G17(mats_[k].nu) + ", shapes";
      for (size_t s = 0; s < tmat_.size(); ++s)
        if (tmat_[s] == (PetscInt)k) m += " " + std::to_string(s);
    }
    parts->push_back({"material", m});
  }
  {
    std::ostringstream o;
    for (size_t w = 0; w < planes_.size(); ++w) {
      const WallPlane &p = planes_[w];
      o << (w ? "; " : "") << p.name << ": point " << G17(p.p0[0]) << "," << G17(p.p0[1]) << "," << G17(p.p0[2]) << " normal " << G17(p.n[0]) << "," << G17(p.n[1]) << "," << G17(p.n[2])
        << " velocity " << G17(p.v[0]) << "," << G17(p.v[1]) << "," << G17(p.v[2]) << " moves at " << G17(p.t_move) << " s removed at " << G17(p.t_remove) << " s E " << G17(plane_E_[w])
        << " nu " << G17(plane_nu_[w]);
    }
    parts->push_back({"walls", planes_.empty() ? "none" : o.str()});
  }
  parts->push_back({"gravity", G17(gravity_[0]) + "," + G17(gravity_[1]) + "," + G17(gravity_[2]) + " m/s^2"});
  // A domain not given (-domain_lo/hi) follows the particles and walls: not part of the scene.
  parts->push_back({"domain", (domain_set_ ? "[" + G17(lo_[0]) + "," + G17(lo_[1]) + "," + G17(lo_[2]) + "] to [" + G17(hi_[0]) + "," + G17(hi_[1]) + "," + G17(hi_[2]) + "]"
                                           : std::string("from the particles and walls")) +
                                (remove_outside_ ? ", removing leavers" : "")});
  parts->push_back({"dt", G17(dt_) + " s"});
  PetscCall(ViewText(*integ_, &text));
  parts->push_back({"integrator", text});
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::AllowRestartChanges(const std::string &list) { return out_.AllowRestartChanges(comm_, list); }

// Compares the scene stored in a checkpoint with this run's; parts listed by
// -restart_allow (or AllowRestartChanges) may differ.
PetscErrorCode SimImpl::CheckScene(const std::string &path, const std::vector<std::pair<std::string, std::string>> &stored, PetscInt n_stored)
{
  std::vector<std::pair<std::string, std::string>> now;
  PetscFunctionBegin;
  PetscCall(SceneDescription(&now));
  const bool all = out_.restart_allow.count("all") > 0;
  PetscCheck(!stored.empty() || all, comm_, PETSC_ERR_FILE_UNEXPECTED,
             "Checkpoint %s does not record its scene (written by an older ReefDEM): pass -restart_allow all to restart from it anyway", path.c_str());
  for (auto &[name, text] : now) {
    if (all || out_.restart_allow.count(name)) continue;
    if (name == "particles") {
      // Particles come from the checkpoint; a driver that generated a different number asks for another scene.
      PetscInt mine = (PetscInt)pending_.size(), gen;
      PetscCallMPI(MPI_Allreduce(&mine, &gen, 1, MPIU_INT, MPI_SUM, comm_));
      PetscCheck(gen == 0 || gen == n_stored, comm_, PETSC_ERR_ARG_INCOMP,
                 "Checkpoint %s holds %" PetscInt_FMT " particles, but this run set up %" PetscInt_FMT " (-n_particles, -generator_n?). Restore the count, or pass -restart_allow particles "
                 "to continue with the checkpoint's particles",
                 path.c_str(), n_stored, gen);
      continue;
    }
    const std::string *was = nullptr;
    for (auto &s : stored)
      if (s.first == name) was = &s.second;
    PetscCheck(was, comm_, PETSC_ERR_FILE_UNEXPECTED, "Checkpoint %s does not record the scene part \"%s\": pass -restart_allow %s to restart without checking it", path.c_str(), name.c_str(),
               name.c_str());
    PetscCheck(*was == text, comm_, PETSC_ERR_ARG_INCOMP,
               "Checkpoint %s was written for another scene: the %s differ.\n  checkpoint: %s\n  this run:   %s\nRestore the options of the run that wrote it, or pass -restart_allow %s to "
               "change the %s on purpose (e.g. a new -contact_mu: -restart_allow law)",
               path.c_str(), name.c_str(), was->c_str(), text.c_str(), name.c_str(), name.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::CheckRunLength()
{
  PetscFunctionBegin;
  if (t_final_ >= 0 && time_ > t_final_ + 1e-9 * dt_) {
    PetscCheck(steps_ >= 0, comm_, PETSC_ERR_ARG_WRONG,
               "The run is already at t = %g s (checkpoint %s), past -t_final %g s: give a later -t_final (an absolute time) or -steps N (steps beyond the checkpoint)", time_,
               out_.restart_file.c_str(), t_final_);
  }
  PetscCheck(steps_ >= 0 || t_final_ >= 0, comm_, PETSC_ERR_ARG_WRONG, "Give the length of the run: -steps N or -t_final T (s)");
  if (t_final_ >= 0)
    PetscCheck((t_final_ - time_) / dt_ < (double)PETSC_MAX_INT, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-t_final %g s with -dt %g s is %g steps, more than the %" PetscInt_FMT " a run can take",
               t_final_, dt_, (t_final_ - time_) / dt_, (PetscInt)PETSC_MAX_INT);
  if (steps_ >= 0 && t_final_ >= 0) {
    const PetscInt n = StepsToRun();
    PetscCall(PetscPrintf(comm_, "Run length: %" PetscInt_FMT " steps, to %s (-steps %" PetscInt_FMT " and -t_final %g s both given: the first reached ends the run)\n", n,
                          n < steps_ ? "-t_final" : "-steps", steps_, t_final_));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::CatchSignals(bool on)
{
  PetscFunctionBegin;
  if (on) PetscCall(InstallHandler(&old_term, &old_int));
  else {
    sigaction(SIGTERM, &old_term, nullptr);
    sigaction(SIGINT, &old_int, nullptr);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CatchInterruptSignals()
{
  PetscFunctionBegin;
  PetscCall(InstallHandler(nullptr, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode InterruptSignalled(MPI_Comm comm, bool *any)
{
  int sig = InterruptSignal(), gsig;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Allreduce(&sig, &gsig, 1, MPI_INT, MPI_MAX, comm));
  if (gsig) SetInterruptSignal(gsig);
  *any = gsig != 0;
  PetscFunctionReturn(0);
}

PetscErrorCode SimImpl::WriteStateCSV(const std::string &path)
{
  std::vector<ParticleRecord> parts;
  PetscFunctionBegin;
  PetscCall(Gather(parts));
  std::ostringstream o;
  o.precision(17);
  o << "gid,x,y,z,vx,vy,vz,wx,wy,wz,qx,qy,qz,qw,shape\n";
  for (auto &p : parts)
    o << p.gid << "," << p.x[0] << "," << p.x[1] << "," << p.x[2] << "," << p.v[0] << "," << p.v[1] << "," << p.v[2] << "," << p.w[0] << "," << p.w[1] << "," << p.w[2] << "," << p.q[0]
      << "," << p.q[1] << "," << p.q[2] << "," << p.q[3] << "," << p.shape << "\n";
  PetscCall(WriteFileAtomic(comm_, path, o.str()));
  PetscFunctionReturn(0);
}

} // namespace reef
