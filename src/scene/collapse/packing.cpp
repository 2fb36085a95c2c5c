// The column collapse's files beside its checkpoints: the scene a packing was made
// for (and its check on reuse), and the fill state of a fill in progress.
#include "collapseimpl.hpp"

#include <petscviewerhdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

namespace reef {

namespace {

const char *PackingKeys[] = {"collapse_length", "collapse_depth", "collapse_height", "material_density", "dt", "mean_template_volume", "max_bounding_radius"};

// Rank 0's string on every rank.
PetscErrorCode BroadcastString(MPI_Comm comm, std::string *s)
{
  long long n = (long long)s->size();
  PetscFunctionBegin;
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm));
  s->resize((size_t)n);
  if (n > 0) PetscCallMPI(MPI_Bcast(&(*s)[0], (int)n, MPI_CHAR, 0, comm));
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode PackingSceneOf(Sim &sim, const CollapseOptions &c, PackingScene *s)
{
  PetscFunctionBegin;
  s->L = c.L, s->D = c.D, s->H = c.H, s->rho = sim.Mat().density, s->dt = sim.Dt(), s->nshapes = sim.Shapes().Size(), s->vol = 0, s->rmax = sim.Shapes().MaxBoundingRadius();
  s->law = sim.Law().Type();
  for (PetscInt i = 0; i < sim.Shapes().Size(); ++i) s->vol += sim.Shapes()[i].volume * sim.Shapes().Weight(i);
  PetscFunctionReturn(0);
}

PetscErrorCode PackingWriteScene(MPI_Comm comm, const std::string &path, const PackingScene &s)
{
  PetscViewer v;
  PetscFunctionBegin;
  const double vals[] = {s.L, s.D, s.H, s.rho, s.dt, s.vol, s.rmax};
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), FILE_MODE_APPEND, &v));
  for (int k = 0; k < 7; ++k) PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", PackingKeys[k], PETSC_REAL, &vals[k]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "shape_count", PETSC_INT, &s.nshapes));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/checkpoint", "contact_type", PETSC_STRING, s.law.c_str()));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(0);
}

// What a calibration case may change (docs/collapse.md "Calibration"): the contact law's
// parameters, and dt to a smaller value (a stiffer case); *dt_packing gets the packing's dt.
// Everything else is the packing's scene and must match.
PetscErrorCode PackingCheckScene(MPI_Comm comm, const std::string &path, const PackingScene &s, double *time, double *dt_packing)
{
  PetscViewer v;
  PetscBool   has;
  PetscFunctionBegin;
  const double here[] = {s.L, s.D, s.H, s.rho, s.dt, s.vol, s.rmax};
  PetscCall(PetscViewerHDF5Open(comm, path.c_str(), FILE_MODE_READ, &v));
  PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", PackingKeys[0], &has));
  if (!has) {
    PetscCall(PetscViewerDestroy(&v));
    SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "-collapse_packing %s is not a column-collapse packing (no scene attributes in /checkpoint): give another file name, or delete it to fill anew",
            path.c_str());
  }
  for (int k = 0; k < 7; ++k) {
    double there;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", PackingKeys[k], PETSC_REAL, NULL, &there));
    if (k == 4) { // dt: a smaller step is a deliberate change (a stiffer law needs it), a larger one is refused
      *dt_packing = there;
      if (here[k] <= there * (1 + 1e-12)) continue;
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED,
              "-collapse_packing %s was settled at dt %.10g s; this run asks for -dt %.10g s. A packing is reused at its own dt or a smaller one (a stiffer case, e.g. Table 2 case 6), "
              "never a larger one, which its stiffest contacts (faces are stiffer than -contact_kn) may not survive: give -dt <= %.10g, or another file name to fill anew",
              path.c_str(), there, here[k], there);
    }
    if (!(std::fabs(there - here[k]) <= 1e-12 * std::max(std::fabs(there), std::fabs(here[k])))) {
      PetscCall(PetscViewerDestroy(&v));
      SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED,
              "-collapse_packing %s was made for another scene: its %s is %.10g, this run's is %.10g. Use the options it was made with, another file name, or delete it to fill anew",
              path.c_str(), PackingKeys[k], there, here[k]);
    }
  }
  PetscInt n;
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "shape_count", PETSC_INT, NULL, &n));
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "time", PETSC_REAL, NULL, time));
  std::string law = "(not recorded)";
  PetscCall(PetscViewerHDF5HasAttribute(v, "/checkpoint", "contact_type", &has));
  if (has) {
    char *t = NULL;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/checkpoint", "contact_type", PETSC_STRING, NULL, &t));
    law = t;
    PetscCall(PetscFree(t));
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscCheck(n == s.nshapes, comm, PETSC_ERR_FILE_UNEXPECTED, "-collapse_packing %s was made with %" PetscInt_FMT " grain templates, this run has %" PetscInt_FMT ": use the same -shape_* / -shape_library, or delete it",
             path.c_str(), n, s.nshapes);
  // Another law's parameters are a calibration case; another law is another model, whose overlaps the packing does not hold.
  PetscCheck(law == s.law, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-collapse_packing %s was made for another scene: it was settled under -contact_type %s, this run uses %s. A calibration case may change the law's parameters, not the law: "
             "use -contact_type %s, another file name, or delete it to fill anew",
             path.c_str(), law.c_str(), s.law.c_str(), law.c_str());
  PetscFunctionReturn(0);
}

// A JSON file read on rank 0, parsed on every rank.
PetscErrorCode ReadJsonFile(MPI_Comm comm, const std::string &path, json *j)
{
  PetscMPIInt rank;
  std::string text;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  PetscCall(BroadcastString(comm, &text));
  try {
    *j = json::parse(text);
  } catch (const std::exception &e) {
    SETERRQ(comm, PETSC_ERR_FILE_UNEXPECTED, "%s is not a fill state (%s): delete it to fill anew", path.c_str(), e.what());
  }
  PetscFunctionReturn(0);
}

// A path stored in FILE.fill.json is relative to that file's folder (the fill moves with its files).
std::string BesideFile(const std::string &file, const std::string &path)
{
  if (path.empty() || path[0] == '/') return path;
  const size_t s = file.find_last_of('/');
  return s == std::string::npos ? path : file.substr(0, s + 1) + path;
}

std::string FileName(const std::string &path)
{
  const size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

// The options a fill goes by: a fill continues with its own, or the packing mixes two fills.
json FillOptions(const CollapseOptions &c, const Generator &gen)
{
  json o;
  o["-collapse_pack"]              = gen.Count(); // grains per pack, as the fill inserts them
  o["-collapse_fill_speed"]        = c.fill_speed;
  o["-collapse_fill_interval"]     = c.fill_interval;
  o["-collapse_fill_min_interval"] = c.fill_min_interval;
  o["-collapse_sample_interval"]   = c.sample;
  o["-collapse_box_height"]        = c.box_height;
  o["-collapse_insert_thickness"]  = c.insert_thickness;
  o["-generator_seed"]             = gen.Seed();
  o["-collapse_fill_ballistic"]    = c.fill_ballistic ? 1.0 : 0.0;
  for (const auto &kv : gen.Settings()) o[kv.first] = kv.second; // e.g. -generator_overlap
  return o;
}

// Refuses to continue a fill under other fill options than those it was started with.
PetscErrorCode CheckFillOptions(MPI_Comm comm, const std::string &fill_json, const json &stored, const json &now)
{
  PetscFunctionBegin;
  // Options added to FillOptions after fill states were first written: a state that lacks one
  // was made with this value (its default then); other missing keys are not compared.
  static const json added_later = {{"-collapse_fill_ballistic", 0.0}, {"-generator_overlap", "sphere"}};
  for (auto it = now.begin(); it != now.end(); ++it) {
    const json *had = stored.contains(it.key()) ? &stored[it.key()] : added_later.contains(it.key()) ? &added_later[it.key()] : nullptr;
    if (!had) continue;
    // Numbers agree to rounding, names exactly; both are printed as the option would be given.
    auto text = [](const json &v) {
      if (v.is_string()) return v.get<std::string>();
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
      return std::string(buf);
    };
    bool same = *had == it.value();
    if (had->is_number() && it.value().is_number()) {
      const double x = had->get<double>(), y = it.value().get<double>();
      same = std::fabs(x - y) <= 1e-12 * std::max(std::fabs(x), std::fabs(y));
    }
    const std::string a = text(*had), b = text(it.value());
    PetscCheck(same, comm, PETSC_ERR_ARG_INCOMP,
               "The fill in progress (%s) was started with %s %s; this run gives %s. A fill continues with its own options, else the packing mixes two fills: give %s %s, "
               "or delete %s to fill anew",
               fill_json.c_str(), it.key().c_str(), a.c_str(), b.c_str(), it.key().c_str(), a.c_str(), fill_json.c_str());
  }
  PetscFunctionReturn(0);
}

} // namespace reef
