// The column collapse's internals: its state between phases and the measures
// (measure.cpp) and packing and fill-state files (packing.cpp) it uses.
#pragma once

#include <reef/collapse.hpp>
#include <reef/generator.hpp>

namespace reef {

// Everything measured is computed from the gathered particles (sorted by gid), so
// it does not depend on the number of ranks.
struct CollapseGrains {
  double              dmean = 0, rmax = 0, bin = 0;
  std::vector<double> major; // per template: body axis of the smallest principal moment (-1: none)
};

// The scene attributes a packing file carries beside its checkpoint.
struct PackingScene {
  double      L, D, H, rho, dt, vol, rmax;
  PetscInt    nshapes;
  std::string law; // contact law type
};

struct ColumnCollapseImpl {
  explicit ColumnCollapseImpl(MPI_Comm c) : comm(c), sim(c) {}
  MPI_Comm        comm;
  PetscMPIInt     rank = 0, size = 1;
  CollapseOptions o;
  Sim             sim;
  CollapseGrains  sc;
  CollapseResults r;
  json            summary;
  bool            set_up = false, filled = false, relaxed = false, trimmed = false, gate_opened = false, measured = false;
  bool            ended = false; // a phase was stopped (signal, -collapse_wall_limit): Summary() says where
  // Packing and fill state.
  bool        reuse = false, resume = false, packing_ready = false; // packing_ready: a packing of this scene exists
  PackingScene ps;
  double       t_packing = 0, dt_packing = 0, t0_fill = 0;
  std::string  fill_json;  // FILE.fill.json of -collapse_packing FILE ("" without one)
  json         fill_state; // as read from it
  std::unique_ptr<Generator>  gen;
  double                      fill_lo[3], fill_hi[3], fill_v0[3]; // the generator's own region and initial velocity
  double                      drop = 0, drop_speed = 0;            // the last pack's closed-form fall (m, m/s)
  std::vector<ParticleRecord> parts;
  PetscInt                    step_gate = 0, removed0 = 0;
  std::vector<double>         h0;

  PetscErrorCode AddBoxAndGrains();
  PetscErrorCode CheckGrains() const;
  PetscErrorCode FindPacking();
  PetscErrorCode ReadFillState();
  PetscErrorCode CreateGenerator();
  PetscErrorCode ResumeFill();
  void           FillNote(bool saved);
  PetscErrorCode SaveFill();
  PetscErrorCode FillPack(bool *done);
  PetscErrorCode GeneratePack();
  PetscErrorCode WallLimitReached();
  PetscErrorCode WritePacking();
  PetscErrorCode Stop(const char *phase);
  PetscErrorCode CheckSignal(const char *phase, bool *stopped);
  PetscErrorCode Sample(Sim &s, int phase);
  PetscErrorCode GateHook(Sim &s, double t_gate, PetscInt *next_time, double *rest_since, double *t_run0);
  PetscErrorCode Snapshot(Sim &s, const std::vector<ParticleRecord> &p, double t, double t_run0);
  PetscErrorCode CompleteSummary(double t_end);
  // Phase costs: a mark at the phase's start, its cost added at its end.
  struct PhaseMark {
    double   wall = 0, cpu = 0;
    PetscInt step = 0;
  };
  PetscErrorCode Mark(PhaseMark *m);
  PhaseMark      fill_mark; // the start of this run's fill
  PetscErrorCode AddCost(const PhaseMark &m, CollapsePhaseCost *c);
  PetscErrorCode FillCostSoFar(CollapsePhaseCost *c);
  std::string    SpeedCsv() const;
};

// measure.cpp
double           MeanSpeed(const std::vector<ParticleRecord> &p);
double           Mass(const Sim &sim, const std::vector<ParticleRecord> &p);
std::vector<double> CollapseProfile(const Sim &sim, const CollapseGrains &sc, const std::vector<ParticleRecord> &parts, double xmax);
CollapseMeasures CollapseMeasure(const CollapseGrains &sc, const std::vector<double> &h);
bool             CollapseFabric(const Sim &sim, const CollapseGrains &sc, const std::vector<ParticleRecord> &parts, double F[9], std::vector<std::array<double, 3>> *dirs);
std::string      GrainsCsv(const Sim &sim, const std::vector<ParticleRecord> &parts);
PetscErrorCode   WriteContacts(Sim &sim, const std::vector<ParticleRecord> &parts, PetscInt *npairs, PetscInt *nwall);
PetscErrorCode   WriteFabric(Sim &sim, const CollapseResults &r);
PetscErrorCode   CpuSeconds(MPI_Comm comm, double *all);

// packing.cpp
PetscErrorCode PackingSceneOf(Sim &sim, const CollapseOptions &c, PackingScene *s);
PetscErrorCode PackingWriteScene(MPI_Comm comm, const std::string &path, const PackingScene &s);
PetscErrorCode PackingCheckScene(MPI_Comm comm, const std::string &path, const PackingScene &s, double *time, double *dt_packing);
PetscErrorCode ReadJsonFile(MPI_Comm comm, const std::string &path, json *j);
std::string    BesideFile(const std::string &file, const std::string &path);
std::string    FileName(const std::string &path);
json           FillOptions(const CollapseOptions &c, const Generator &gen);
PetscErrorCode CheckFillOptions(MPI_Comm comm, const std::string &fill_json, const json &stored, const json &now);

} // namespace reef
