// The column collapse's fill: packs inserted into the top layer of the box, each
// settling before the next, until the free surface is above H_i everywhere; its
// state at every pack boundary, and the stop of a phase by a signal.
#include "collapseimpl.hpp"

#include <reef/runcontrol.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace reef {

// The summary of a phase stopped by a signal, and the line that says so.
PetscErrorCode ColumnCollapseImpl::Stop(const char *phase)
{
  PetscFunctionBegin;
  PetscCall(sim.Gather(parts));
  PetscCall(PetscPrintf(comm, "%s: stopped by signal %d at t = %.4f s (step %" PetscInt_FMT "), %zu grains; %s, the summary is incomplete\n", phase, InterruptSignal(), sim.Time(),
                        sim.StepIndex(), parts.size(),
                        packing_ready ? "the packing is complete, the collapse did not run"
                        : !fill_json.empty() && r.fill_packs > 1 ? ("no packing written (the next run continues the fill from " + fill_json + ", its last pack boundary)").c_str()
                                                                 : "no packing written"));
  json j;
  j["interrupted_phase"] = phase;
  j["n_particles"]       = (PetscInt)parts.size();
  j["steps"]             = sim.StepIndex();
  j["time"]              = sim.Time();
  j["wall_seconds"]      = r.wall_seconds;
  j["fill_packs"]        = r.fill_packs;
  j["packing_reused"]    = reuse;
  double cpu;
  PetscCall(CpuSeconds(comm, &cpu));
  j["cpu_seconds"] = cpu;
  summary          = j;
  r.stopped_phase  = phase;
  ended            = true;
  PetscFunctionReturn(0);
}

// Before a phase, and after its Run(): a signal stops the scene there.
PetscErrorCode ColumnCollapseImpl::CheckSignal(const char *phase, bool *stopped)
{
  PetscFunctionBegin;
  PetscCall(InterruptSignalled(comm, stopped));
  if (*stopped) PetscCall(Stop(phase));
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapseImpl::Sample(Sim &s, int phase)
{
  std::vector<ParticleRecord> p;
  PetscFunctionBegin;
  PetscCall(s.Gather(p));
  r.history.push_back({s.Time(), (double)phase, MeanSpeed(p)});
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapseImpl::CreateGenerator()
{
  const CollapseOptions *c   = &o;
  const ShapeLibrary    &lib = sim.Shapes();
  PetscFunctionBegin;
  PetscCall(GeneratorCreateType(comm, NULL, GENERATOR_INSERT, &gen));
  const double glo[3] = {0, 0, c->box_height - c->insert_thickness}, ghi[3] = {c->L, c->D, c->box_height};
  gen->SetRegion(glo, ghi);
  double vmean = 0;
  for (PetscInt i = 0; i < lib.Size(); ++i) vmean += lib.Weight(i) * 4.0 / 3.0 * M_PI * std::pow(lib[i].bounding_radius, 3);
  {
    double wsum = 0;
    for (PetscInt i = 0; i < lib.Size(); ++i) wsum += lib.Weight(i);
    vmean /= wsum;
  }
  // Default pack: bounding spheres filling a quarter of the insertion layer.
  gen->SetCount(c->pack > 0 ? c->pack : std::max<PetscInt>(1, (PetscInt)(0.25 * c->L * c->D * c->insert_thickness / vmean)));
  PetscCall(GeneratorSetFromOptions(*gen));
  gen->Region(fill_lo, fill_hi), gen->Velocity(fill_v0);
  if (c->fill_ballistic) {
    double g[3];
    sim.Gravity(g);
    PetscCheck(g[0] == 0 && g[1] == 0 && g[2] < 0, comm, PETSC_ERR_ARG_INCOMP, "-collapse_fill_ballistic needs gravity along -z (-gravity 0,0,-g), got -gravity %g,%g,%g", g[0], g[1], g[2]);
    PetscCheck(fill_v0[0] == 0 && fill_v0[1] == 0 && fill_v0[2] <= 0, comm, PETSC_ERR_ARG_INCOMP,
               "-collapse_fill_ballistic needs the packs' initial velocity along -z or zero (-generator_velocity 0,0,-v), got %g,%g,%g", fill_v0[0], fill_v0[1], fill_v0[2]);
  }
  if (resume) PetscCall(CheckFillOptions(comm, fill_json, fill_state.value("options", json::object()), FillOptions(*c, *gen))); // before any pack
  PetscCall(PetscPrintf(comm, "fill: packs of up to %" PetscInt_FMT " grains into [%g, %g] x [%g, %g] x [%g, %g] m until the surface passes H_i = %g m%s\n", gen->Count(), fill_lo[0], fill_hi[0],
                        fill_lo[1], fill_hi[1], fill_lo[2], fill_hi[2], c->H,
                        c->fill_ballistic ? "; each pack's fall through the empty box is taken in closed form (-collapse_fill_ballistic)" : ""));
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapseImpl::ResumeFill()
{
  PetscFunctionBegin;
  PetscCall(gen->SetState(fill_state["generator"].get<std::string>()));
  r.fill_packs   = fill_state["packs"].get<PetscInt>();
  r.wall_seconds = fill_state.value("wall_seconds", 0.0);
  t0_fill        = fill_state.value("t0_fill", 0.0);
  if (fill_state.contains("fill_cost")) { // what the fill cost in the runs before
    const json &c = fill_state["fill_cost"];
    r.cost_fill.wall = c.value("wall", 0.0), r.cost_fill.cpu = c.value("cpu", 0.0), r.cost_fill.steps = c.value("steps", (PetscInt)0);
  }
  for (auto &h : fill_state.value("history", json::array())) r.history.push_back({h[0].get<double>(), h[1].get<double>(), h[2].get<double>()});
  PetscCall(sim.Gather(parts));
  PetscCall(PetscPrintf(comm, "fill: continuing from %s after pack %" PetscInt_FMT " (%zu grains, t %.4f s)\n", BesideFile(fill_json, fill_state["checkpoint"].get<std::string>()).c_str(),
                        r.fill_packs, parts.size(), sim.Time()));
  PetscFunctionReturn(0);
}

// What a signal in the fill or the relax leaves for the next run (Sim::Run says it).
void ColumnCollapseImpl::FillNote(bool saved)
{
  sim.SetResumeNote(fill_json.empty() ? "no -collapse_packing given, nothing to continue from"
                    : saved           ? "the next run with -collapse_packing " + o.packing + " continues the fill from " + fill_json + " (its last pack boundary)"
                                      : "no pack boundary saved yet: the next run with -collapse_packing " + o.packing + " fills anew");
}

// What the fill has cost so far: the runs a fill state continued, and this one.
PetscErrorCode ColumnCollapseImpl::FillCostSoFar(CollapsePhaseCost *c)
{
  PetscFunctionBegin;
  *c = r.cost_fill;
  PetscCall(AddCost(fill_mark, c));
  PetscFunctionReturn(0);
}

// The fill state at a pack boundary (rank 0 writes the JSON; every rank the checkpoint).
PetscErrorCode ColumnCollapseImpl::SaveFill()
{
  const PetscInt packs = r.fill_packs;
  PetscFunctionBegin;
  const std::string ck = o.packing + ".fill-" + std::to_string((long long)packs) + ".h5";
  PetscCall(sim.WriteCheckpoint(ck));
  PetscCall(PackingSceneOf(sim, o, &ps));
  PetscCall(PackingWriteScene(comm, ck, ps));
  json j, h = json::array();
  for (auto &x : r.history) h.push_back({x[0], x[1], x[2]});
  j["checkpoint"] = FileName(ck), j["packs"] = packs, j["generator"] = gen->State(), j["wall_seconds"] = r.wall_seconds, j["t0_fill"] = t0_fill, j["history"] = h; // beside the JSON
  j["options"]     = FillOptions(o, *gen);
  {
    CollapsePhaseCost c;
    PetscCall(FillCostSoFar(&c));
    j["fill_cost"] = {{"wall", c.wall}, {"cpu", c.cpu}, {"steps", c.steps}};
  }
  j["n_particles"] = (PetscInt)parts.size(), j["time"] = sim.Time(), j["step"] = sim.StepIndex();
  PetscCall(WriteFileAtomic(comm, fill_json, j.dump(1) + "\n"));
  FillNote(true);
  if (rank == 0 && packs > 1) std::remove((o.packing + ".fill-" + std::to_string((long long)(packs - 1)) + ".h5").c_str()); // the one before
  PetscFunctionReturn(0);
}

// The next pack. With -collapse_fill_ballistic it is drawn as in the insertion layer, then
// moved down rigidly to one bounding radius above the highest grain with the speed of that
// fall: the grains of a pack fall together and touch nothing on the way (bounding spheres
// apart, the lateral walls vertical), so their free fall is exact in closed form
// (x = x0 + v0 t + a t^2 / 2 with a = (1 - local damping) g, which Cundall's damping leaves
// of gravity on a grain falling freely); only the steps through empty space are skipped.
PetscErrorCode ColumnCollapseImpl::GeneratePack()
{
  PetscFunctionBegin;
  drop = 0, drop_speed = -fill_v0[2];
  double top = 0; // the floor
  if (o.fill_ballistic)
    for (auto &p : parts) top = std::max(top, p.x[2] + sim.Shapes()[p.shape].bounding_radius);
  const double dz = fill_lo[2] - (top + sim.Shapes().MaxBoundingRadius());
  if (!o.fill_ballistic || dz <= 0) {
    PetscCall(gen->Generate(sim));
    PetscFunctionReturn(0);
  }
  double g[3], lo[3], hi[3], v[3] = {0, 0, 0};
  sim.Gravity(g);
  const double a = (1 - sim.LocalDamping()) * -g[2];
  for (int k = 0; k < 3; ++k) lo[k] = fill_lo[k], hi[k] = fill_hi[k];
  lo[2] -= dz, hi[2] -= dz;
  v[2] = -std::sqrt(fill_v0[2] * fill_v0[2] + 2 * a * dz);
  gen->SetRegion(lo, hi), gen->SetVelocity(v);
  PetscCall(gen->Generate(sim));
  gen->SetRegion(fill_lo, fill_hi), gen->SetVelocity(fill_v0); // the generator's own, for the next pack
  drop = dz, drop_speed = -v[2];
  PetscFunctionReturn(0);
}

// One pack, inserted and settled; *done once the lowest surface passes H_i.
PetscErrorCode ColumnCollapseImpl::FillPack(bool *done)
{
  const CollapseOptions *c = &o;
  PetscFunctionBegin;
  *done = false;
  PetscCheck(r.fill_packs < c->fill_max_packs, comm, PETSC_ERR_NOT_CONVERGED, "The fill did not reach -collapse_height %g m in %" PetscInt_FMT " packs (-collapse_fill_max_packs)", c->H,
             c->fill_max_packs);
  const int64_t gid0 = parts.empty() ? 0 : parts.back().gid + 1; // the pack's grains come after every grain there
  PetscCall(GeneratePack());
  ++r.fill_packs;
  const double t_pack = sim.Time();
  double       v_pack = 0;
  // A pack has settled when its own grains and all grains are slower than -collapse_fill_speed on average.
  sim.SetStepHook([&](Sim &s) -> PetscErrorCode {
    PetscFunctionBegin;
    if (s.StepIndex() % c->sample == 0) {
      std::vector<ParticleRecord> p;
      PetscCall(s.Gather(p));
      r.history.push_back({s.Time(), 0.0, MeanSpeed(p)});
      std::vector<ParticleRecord> mine(std::lower_bound(p.begin(), p.end(), gid0, [](const ParticleRecord &a, int64_t g) { return a.gid < g; }), p.end());
      v_pack = MeanSpeed(mine);
      if (s.Time() - t_pack >= c->fill_min_interval && r.history.back()[2] < c->fill_speed && v_pack < c->fill_speed) s.RequestStop();
    }
    PetscFunctionReturn(0);
  });
  sim.SetFinalTime(t_pack + c->fill_interval);
  PetscCall(sim.Run());
  sim.SetStepHook(nullptr); // it holds this pack's locals
  r.wall_seconds += sim.WallSeconds();
  if (sim.Interrupted()) PetscCall(Stop("fill"));
  if (ended) PetscFunctionReturn(0);
  PetscCall(sim.Gather(parts));
  // Free surface: the lowest of the highest grain tops over bins of x and y.
  const ShapeLibrary &lib = sim.Shapes();
  const PetscInt      nbx = std::max<PetscInt>(1, (PetscInt)std::floor(c->L / (3 * sc.rmax))), nby = std::max<PetscInt>(1, (PetscInt)std::floor(c->D / (3 * sc.rmax)));
  std::vector<double> top(nbx * nby, 0.0);
  for (auto &p : parts) {
    const PetscInt ix = std::min(nbx - 1, std::max<PetscInt>(0, (PetscInt)(p.x[0] / c->L * nbx))), iy = std::min(nby - 1, std::max<PetscInt>(0, (PetscInt)(p.x[1] / c->D * nby)));
    top[ix + nbx * iy] = std::max(top[ix + nbx * iy], p.x[2] + lib[p.shape].bounding_radius);
  }
  const double surface = *std::min_element(top.begin(), top.end());
  char fell[96] = "", slept[64] = "";
  if (drop > 0) PetscCall(PetscSNPrintf(fell, sizeof(fell), ", fell %.3f m in closed form to %.2f m/s", drop, drop_speed));
  {
    SimStats st;
    PetscCall(sim.Stats(&st)); // collective
    if (st.n_asleep) PetscCall(PetscSNPrintf(slept, sizeof(slept), ", %" PetscInt_FMT " asleep", st.n_asleep));
  }
  PetscCall(PetscPrintf(comm, "fill: pack %" PetscInt_FMT " +%" PetscInt_FMT " grains (%zu in all), t %.3f s, mean speed %.3g m/s (pack %.3g m/s), lowest surface %.4f m%s%s\n", r.fill_packs,
                        gen->Placed(), parts.size(), sim.Time(), r.history.empty() ? 0.0 : r.history.back()[2], v_pack, surface, fell, slept));
  *done = surface >= c->H + sc.rmax;
  PetscFunctionReturn(0);
}

// -collapse_wall_limit: the fill stops cleanly at this pack boundary, to be continued.
PetscErrorCode ColumnCollapseImpl::WallLimitReached()
{
  PetscFunctionBegin;
  PetscCheck(!fill_json.empty(), comm, PETSC_ERR_ARG_WRONG, "-collapse_wall_limit needs -collapse_packing FILE to keep the fill in");
  PetscCall(PetscPrintf(comm, "fill: -collapse_wall_limit %g s reached after pack %" PetscInt_FMT "; the next run continues from %s\n", o.wall_limit, r.fill_packs, fill_json.c_str()));
  json j;
  j["complete"] = false, j["interrupted_phase"] = "fill", j["fill_state"] = fill_json, j["n_particles"] = (PetscInt)parts.size(), j["steps"] = sim.StepIndex(), j["time"] = sim.Time();
  j["wall_seconds"] = r.wall_seconds, j["fill_packs"] = r.fill_packs, j["packing_reused"] = false;
  {
    SimStats st;
    PetscCall(sim.Stats(&st));
    j["asleep"] = st.n_asleep, j["sleep_pairs_skipped"] = st.sleep_pairs_skipped;
    CollapsePhaseCost c;
    PetscCall(FillCostSoFar(&c));
    j["fill_cost"] = {{"wall_seconds", c.wall}, {"cpu_seconds", c.cpu}, {"steps", c.steps}}; // the summary's phase keys
  }
  summary         = j;
  r.stopped_phase = "fill";
  ended           = true;
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::Fill()
{
  ColumnCollapseImpl &s = *impl_;
  bool                done = false, stopped = false;
  PetscFunctionBegin;
  PetscCall(SetUp());
  if (s.reuse || s.ended || s.filled) PetscFunctionReturn(0);
  PetscCall(s.Mark(&s.fill_mark));
  PetscCall(s.CreateGenerator());
  s.t0_fill = s.sim.Time();
  if (s.resume) PetscCall(s.ResumeFill());
  s.FillNote(s.resume);
  const double wall0 = MPI_Wtime();
  for (;;) {
    PetscCall(s.CheckSignal("fill", &stopped));
    if (stopped) PetscFunctionReturn(0);
    PetscCall(s.FillPack(&done));
    if (s.ended) PetscFunctionReturn(0);
    if (done) break;
    if (!s.fill_json.empty()) PetscCall(s.SaveFill());
    if (s.o.wall_limit >= 0 && MPI_Wtime() - wall0 >= s.o.wall_limit) PetscCall(s.WallLimitReached());
    if (s.ended) PetscFunctionReturn(0);
  }
  s.r.fill_grains = (PetscInt)s.parts.size();
  s.filled        = true;
  PetscCall(s.AddCost(s.fill_mark, &s.r.cost_fill));
  s.r.cost_fill.grains = s.r.fill_grains;
  PetscFunctionReturn(0);
}

} // namespace reef
