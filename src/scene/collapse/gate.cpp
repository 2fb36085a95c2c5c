// The column collapse after the fill: relax, trim and keep the packing, open the
// gate and run to rest, measure.
#include "collapseimpl.hpp"

#include <reef/atomicfile.hpp>
#include <reef/runcontrol.hpp>

#include <cstdio>

namespace reef {

PetscErrorCode ColumnCollapse::Relax()
{
  ColumnCollapseImpl &s = *impl_;
  bool                stopped = false;
  PetscFunctionBegin;
  PetscCall(Fill());
  if (s.reuse || s.ended || s.relaxed) PetscFunctionReturn(0);
  if (s.o.relax_speed > 0) PetscCall(PetscPrintf(s.comm, "relax: until the mean speed is under %g m/s, at most %g s\n", s.o.relax_speed, s.o.relax));
  else PetscCall(PetscPrintf(s.comm, "relax: %g s\n", s.o.relax));
  const double t0 = s.sim.Time();
  {
    PetscInt woken;
    PetscCall(s.sim.WakeAll(&woken)); // the relax settles the whole column under the fill's load, sleepers of the fill included
    if (woken) PetscCall(PetscPrintf(s.comm, "relax: woke the %" PetscInt_FMT " grains asleep at the end of the fill\n", woken));
  }
  ColumnCollapseImpl::PhaseMark m;
  PetscCall(s.Mark(&m));
  // At rest: the mean speed of a sample under -collapse_relax_speed (the first samples
  // after a pack still carry its landing, hence the fill's shortest interval first).
  s.sim.SetStepHook([&s, t0](Sim &sim) -> PetscErrorCode {
    PetscFunctionBegin;
    if (sim.StepIndex() % s.o.sample == 0) {
      PetscCall(s.Sample(sim, 1));
      if (s.o.relax_speed > 0 && sim.Time() - t0 >= s.o.fill_min_interval && s.r.history.back()[2] < s.o.relax_speed) sim.RequestStop();
    }
    PetscFunctionReturn(0);
  });
  s.sim.SetFinalTime(t0 + s.o.relax);
  PetscCall(s.CheckSignal("relax", &stopped));
  if (stopped) PetscFunctionReturn(0);
  PetscCall(s.sim.Run());
  s.sim.SetStepHook(nullptr);
  s.r.wall_seconds += s.sim.WallSeconds();
  s.r.relax_time = s.o.relax_speed > 0 ? s.sim.Time() - t0 : s.o.relax; // a full relax is -collapse_relax to the digit, as fill_time has always counted it
  PetscCall(s.AddCost(m, &s.r.cost_relax));
  s.r.cost_relax.grains = (PetscInt)s.parts.size();
  if (s.sim.Interrupted()) PetscCall(s.Stop("relax"));
  s.relaxed = !s.ended;
  if (s.relaxed && s.o.relax_speed > 0)
    PetscCall(PetscPrintf(s.comm, "relax: %s after %.4f s, mean speed %.3g m/s\n", s.r.relax_time < s.o.relax - 1e-9 ? "at rest" : "not at rest", s.r.relax_time,
                          s.r.history.empty() ? 0.0 : s.r.history.back()[2]));
  PetscFunctionReturn(0);
}

// Checkpoint and scene into FILE.part, then renamed: a run killed meanwhile leaves no packing to reuse.
PetscErrorCode ColumnCollapseImpl::WritePacking()
{
  PetscFunctionBegin;
  PetscCall(WriteAtomic(comm, o.packing, ".part", [&](const std::string &part) -> PetscErrorCode {
    PetscFunctionBegin;
    PetscCall(sim.WriteCheckpoint(part));
    PetscCall(PackingSceneOf(sim, o, &ps));
    PetscCall(PackingWriteScene(comm, part, ps));
    PetscFunctionReturn(0);
  }));
  PetscCall(PetscPrintf(comm, "packing: written to %s\n", o.packing.c_str()));
  packing_ready = true;
  if (rank == 0) { // the fill is done: its state goes
    std::remove((o.packing + ".fill-" + std::to_string((long long)r.fill_packs - 1) + ".h5").c_str());
    std::remove(fill_json.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::Trim()
{
  ColumnCollapseImpl &s = *impl_;
  PetscFunctionBegin;
  PetscCall(Relax());
  if (s.ended || s.trimmed) PetscFunctionReturn(0);
  s.trimmed = true;
  if (s.reuse) {
    PetscCall(s.sim.Gather(s.parts));
    PetscCall(PetscPrintf(s.comm, "packing: reusing %s (%zu grains, t %.4f s)\n", s.o.packing.c_str(), s.parts.size(), s.sim.Time()));
    PetscFunctionReturn(0);
  }
  const double H = s.o.H;
  PetscCall(s.sim.RemoveParticles([H](const ParticleRecord &p) { return p.x[2] > H; }, &s.r.trimmed));
  PetscCall(s.sim.Gather(s.parts));
  PetscCall(PetscPrintf(s.comm, "trim: removed %" PetscInt_FMT " grains with centres above %g m; the column holds %zu\n", s.r.trimmed, s.o.H, s.parts.size()));
  if (!s.o.packing.empty()) PetscCall(s.WritePacking());
  PetscFunctionReturn(0);
}

// A profile (and the grains, for the pictures) at a profile time, with a progress line.
PetscErrorCode ColumnCollapseImpl::Snapshot(Sim &s, const std::vector<ParticleRecord> &p, double t, double t_run0)
{
  PetscFunctionBegin;
  const std::vector<double> h = CollapseProfile(s, sc, p, o.L + o.runout);
  std::ostringstream        prof;
  prof.precision(9);
  for (size_t b = 0; b < h.size(); ++b) prof << t << "," << (b + 0.5) * sc.bin << "," << h[b] << "\n";
  r.profile_csv += prof.str();
  if (!o.plot.empty()) r.views.emplace_back(t, GrainsCsv(s, p));
  if (t > 0) { // progress at each profile time
    const CollapseMeasures mt = CollapseMeasure(sc, h);
    PetscCall(PetscPrintf(comm, "collapse: t %.3f s after the gate, mean speed %.3g m/s, height %.4f m, toe %.4f m (%.1f s wall so far)\n", t, MeanSpeed(p), mt.H_f, mt.L_f,
                          r.wall_seconds + MPI_Wtime() - t_run0));
  }
  PetscFunctionReturn(0);
}

// After each step of the collapse: profiles at their times, speed samples, rest.
PetscErrorCode ColumnCollapseImpl::GateHook(Sim &s, double t_gate, PetscInt *next_time, double *rest_since, double *t_run0)
{
  PetscFunctionBegin;
  const double t       = s.Time() - t_gate;
  const bool   at_time = *next_time < (PetscInt)o.times.size() && t >= o.times[*next_time] - 0.5 * s.Dt();
  if (s.StepIndex() % o.sample == 0 || at_time) {
    std::vector<ParticleRecord> p;
    PetscCall(s.Gather(p));
    if (at_time) {
      PetscCall(Snapshot(s, p, o.times[*next_time], *t_run0));
      ++*next_time;
    }
    if (s.StepIndex() % o.sample == 0) {
      const double v = MeanSpeed(p);
      r.history.push_back({s.Time(), 2.0, v});
      if (v < o.rest_speed) {
        if (*rest_since < 0) *rest_since = t;
        if (t >= o.rest_min_time && t - *rest_since >= o.rest_window) r.rest_time = *rest_since, s.RequestStop();
      } else *rest_since = -1;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::OpenGate()
{
  ColumnCollapseImpl &s = *impl_;
  CollapseResults    &r = s.r;
  bool                stopped = false;
  PetscFunctionBegin;
  PetscCall(Trim());
  if (s.ended || s.gate_opened) PetscFunctionReturn(0);
  PetscCheck(!s.parts.empty(), s.comm, PETSC_ERR_ARG_WRONG, "The column holds no grains after the trim at -collapse_height %g m", s.o.H);
  s.gate_opened     = true;
  const double xmax = s.o.L + s.o.runout;
  r.gate_time       = s.sim.Time();
  s.step_gate       = s.sim.StepIndex();
  r.mass_initial    = Mass(s.sim, s.parts);
  r.n_initial       = (PetscInt)s.parts.size(), s.removed0 = s.sim.Removed();
  r.has_fabric      = CollapseFabric(s.sim, s.sc, s.parts, r.fabric_initial, &r.dirs_initial);
  s.h0              = CollapseProfile(s.sim, s.sc, s.parts, xmax);
  r.initial         = CollapseMeasure(s.sc, s.h0);
  {
    double v = 0;
    for (auto &p : s.parts) v += s.sim.Shapes()[p.shape].apparent_volume;
    r.solid_fraction = r.initial.H_f > 0 ? v / (s.o.L * s.o.D * r.initial.H_f) : 0;
  }
  PetscCall(s.sim.RemoveWallPlane("xmax"));
  PetscInt woken;
  PetscCall(s.sim.WakeAll(&woken)); // no grain sleeps on into the collapse with the support it had
  PetscCall(PetscPrintf(s.comm, "collapse: gate x = %g m opened at t = %.4f s; column %zu grains, surface %.4f m; floor to x = %g m, at most %g s\n", s.o.L, r.gate_time, s.parts.size(),
                        r.initial.H_f, xmax, s.o.t_collapse));
  if (woken) PetscCall(PetscPrintf(s.comm, "collapse: woke the %" PetscInt_FMT " grains asleep at the gate\n", woken));
  r.profile_csv     = "t,x,h\n";
  double   t_run0   = MPI_Wtime(); // start of the collapse Run(), for the progress lines
  PetscInt next     = 0;
  double   since    = -1;
  const double tg   = r.gate_time;
  for (; next < (PetscInt)s.o.times.size() && s.o.times[next] <= 0; ++next) PetscCall(s.Snapshot(s.sim, s.parts, 0.0, t_run0));
  s.sim.SetStepHook([&s, tg, &next, &since, &t_run0](Sim &sim) { return s.GateHook(sim, tg, &next, &since, &t_run0); });
  s.sim.SetFinalTime(tg + s.o.t_collapse);
  s.sim.SetResumeNote(s.packing_ready ? "the packing " + s.o.packing + " is complete: the next run with it runs the collapse again" : "no -collapse_packing given, nothing to continue from");
  PetscCall(s.CheckSignal("collapse", &stopped));
  if (stopped) PetscFunctionReturn(0);
  t_run0 = MPI_Wtime();
  ColumnCollapseImpl::PhaseMark m;
  PetscCall(s.Mark(&m));
  PetscCall(s.sim.Run());
  s.sim.SetStepHook(nullptr);
  PetscCall(s.AddCost(m, &r.cost_collapse));
  r.wall_seconds += s.sim.WallSeconds();
  if (s.sim.Interrupted()) { // measured as it stands, summary marked incomplete
    r.stopped_phase = "collapse";
    PetscCall(PetscPrintf(s.comm, "collapse: stopped by signal %d at t = %.4f s after the gate; measuring the state reached\n", InterruptSignal(), s.sim.Time() - tg));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::Measure()
{
  ColumnCollapseImpl &s = *impl_;
  CollapseResults    &r = s.r;
  PetscFunctionBegin;
  PetscCall(OpenGate());
  if (s.ended || s.measured) PetscFunctionReturn(0);
  s.measured = true;
  PetscCall(s.sim.Gather(s.parts));
  const double t_end = s.sim.Time() - r.gate_time;
  if (r.rest_time < 0) r.rest_time = t_end; // not at rest by -collapse_time (or stopped by a signal): the run's end
  const std::vector<double> hf = CollapseProfile(s.sim, s.sc, s.parts, s.o.L + s.o.runout);
  {
    std::ostringstream prof;
    prof.precision(9);
    for (size_t b = 0; b < hf.size(); ++b) prof << t_end << "," << (b + 0.5) * s.sc.bin << "," << hf[b] << "\n";
    r.profile_csv += prof.str();
  }
  if (!s.o.plot.empty()) r.views.emplace_back(t_end, GrainsCsv(s.sim, s.parts));
  r.final = CollapseMeasure(s.sc, hf);
  CollapseFabric(s.sim, s.sc, s.parts, r.fabric_final, &r.dirs_final);
  r.mass_final = Mass(s.sim, s.parts);
  r.lost       = s.sim.Removed() - s.removed0;
  if (s.o.contacts) {
    PetscCall(s.sim.WriteSnapshot());
    PetscCall(WriteContacts(s.sim, s.parts, &r.contact_pairs, &r.wall_contacts));
    if (r.has_fabric) PetscCall(WriteFabric(s.sim, r)); // grains with a major axis (spheres have none)
  }
  const CollapseMeasures &m = r.final;
  PetscCall(PetscPrintf(s.comm,
                        "collapse: %s at t = %.3f s after the gate; H_f %.4f m, L_f %.4f m (dL/L_i %.3f), repose angle %.2f deg (R^2 %.3f over %" PetscInt_FMT " bins), %" PetscInt_FMT
                        " grains lost\n",
                        r.rest_time < t_end ? "at rest" : "stopped", r.rest_time, m.H_f, m.L_f, (m.L_f - s.o.L) / s.o.L, m.theta, m.r2, m.fit_points, r.lost));
  PetscCall(s.CompleteSummary(t_end));
  PetscFunctionReturn(0);
}

} // namespace reef
