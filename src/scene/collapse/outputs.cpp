// The column collapse's results as files: the -summary JSON, the profile and
// speed CSVs, and the data of the pictures (-collapse_plot PREFIX).
#include "collapseimpl.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace reef {

std::string ColumnCollapseImpl::SpeedCsv() const
{
  std::ostringstream sp;
  sp.precision(9);
  sp << "t,phase,mean_speed\n";
  for (auto &h : r.history) sp << h[0] - r.gate_time << "," << (h[1] == 0 ? "fill" : h[1] == 1 ? "relax" : "collapse") << "," << h[2] << "\n";
  return sp.str();
}

// The summary of a collapse that ran (to rest, to -collapse_time, or to a signal).
PetscErrorCode ColumnCollapseImpl::CompleteSummary(double t_end)
{
  const CollapseMeasures &m0 = r.initial, &m = r.final;
  const CollapseOptions  *c  = &o;
  json                    j;
  PetscFunctionBegin;
  r.n_particles = (PetscInt)parts.size(), r.at_rest = r.rest_time < t_end, r.collapse_time = t_end;
  r.steps = sim.StepIndex(), r.collapse_steps = sim.StepIndex() - step_gate;
  r.fill_time = reuse ? 0.0 : r.gate_time - t0_fill - r.relax_time;
  j["n_particles"] = r.n_particles, j["n_initial"] = r.n_initial, j["initial_height"] = m0.H_f, j["target_height"] = c->H, j["initial_length"] = c->L, j["depth"] = c->D;
  j["solid_fraction"] = r.solid_fraction;
  j["final_height"] = m.H_f, j["runout_length"] = m.L_f, j["runout_ratio"] = (m.L_f - c->L) / c->L;
  j["repose_angle"] = m.theta, j["repose_fit_r2"] = m.r2, j["repose_fit_bins"] = m.fit_points, j["crest_x"] = m.x_crest;
  j["relax_time"] = reuse ? 0.0 : r.relax_time, j["rest_time"] = r.rest_time, j["at_rest"] = r.at_rest, j["collapse_time"] = t_end, j["steps"] = r.steps, j["collapse_steps"] = r.collapse_steps;
  j["wall_seconds"] = r.wall_seconds;
  {
    r.cost_collapse.grains = r.n_particles;
    auto cost = [](const CollapsePhaseCost &c) { return json{{"wall_seconds", c.wall}, {"cpu_seconds", c.cpu}, {"steps", c.steps}, {"grains", c.grains}}; };
    j["phases"] = {{"setup", cost(r.cost_setup)}, {"fill", cost(r.cost_fill)}, {"relax", cost(r.cost_relax)}, {"collapse", cost(r.cost_collapse)}};
  }
  {
    double cpu;
    PetscCall(CpuSeconds(comm, &cpu));
    j["cpu_seconds"] = cpu;
  }
  j["lost"] = r.lost, j["mass_initial"] = r.mass_initial, j["mass_final"] = r.mass_final, j["mass_lost"] = r.mass_initial - r.mass_final;
  j["packing_reused"] = reuse;
  if (r.stopped_phase == "collapse") j["interrupted_phase"] = "collapse";
  j["fill_packs"] = r.fill_packs, j["fill_grains"] = r.fill_grains, j["trimmed"] = r.trimmed, j["fill_time"] = r.fill_time, j["gate_time"] = r.gate_time;
  j["dt"] = sim.Dt(), j["profile_bin"] = sc.bin, j["mean_diameter"] = sc.dmean, j["contact_pairs"] = r.contact_pairs, j["wall_contacts"] = r.wall_contacts, j["ranks"] = size;
  {
    SimStats st;
    PetscCall(sim.Stats(&st));
    j["asleep"]              = st.n_asleep;            // frozen at the end (-sleep_velocity)
    j["sleep_pairs_skipped"] = st.sleep_pairs_skipped; // pair evaluations the frozen pairs saved
  }
  j["seconds_per_particle_step"] = r.wall_seconds / std::max(1.0, (double)parts.size() * (double)std::max<PetscInt>(1, sim.StepIndex() - (reuse ? step_gate : 0)));
  if (r.has_fabric) {
    j["fabric_initial"] = {r.fabric_initial[0], r.fabric_initial[4], r.fabric_initial[8]};
    j["fabric_final"]   = {r.fabric_final[0], r.fabric_final[4], r.fabric_final[8]};
    // Fig. 26's reading of the fabric: the mean angle of the major axes above the horizontal
    // (32.7 deg for axes drawn at random, 0 for grains lying flat, 90 standing upright).
    auto elevation = [](const std::vector<std::array<double, 3>> &d) { // unit axes (CollapseFabric)
      double a = 0;
      for (const auto &v : d) a += std::asin(std::min(1.0, std::fabs(v[2])));
      return a / (double)d.size() * 180 / M_PI;
    };
    if (!r.dirs_initial.empty()) j["major_axis_elevation_initial"] = elevation(r.dirs_initial);
    if (!r.dirs_final.empty()) j["major_axis_elevation_final"] = elevation(r.dirs_final);
  }
  summary = j;
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnCollapse::WriteOutputs()
{
  const ColumnCollapseImpl &s = *impl_;
  const CollapseResults    &r = s.r;
  const CollapseOptions    *c = &s.o;
  MPI_Comm                  comm = s.comm;
  PetscFunctionBegin;
  if (!s.measured) PetscFunctionReturn(0);
  if (!c->profile.empty()) PetscCall(WriteFileAtomic(comm, c->profile, r.profile_csv));
  const std::string speed = s.SpeedCsv();
  if (!c->speed.empty()) PetscCall(WriteFileAtomic(comm, c->speed, speed));
  if (!c->final_state.empty()) PetscCall(impl_->sim.WriteStateCSV(c->final_state));
  if (c->plot.empty()) PetscFunctionReturn(0);
  const std::string &pre = c->plot;
  PetscCall(WriteFileAtomic(comm, pre + "_profile.csv", r.profile_csv));
  PetscCall(WriteFileAtomic(comm, pre + "_speed.csv", speed));
  for (auto &vw : r.views) {
    char name[64];
    PetscCall(PetscSNPrintf(name, sizeof(name), "_grains_t%.3f.csv", vw.first));
    PetscCall(WriteFileAtomic(comm, pre + name, vw.second));
  }
  if (r.has_fabric) {
    std::ostringstream o;
    o << "phase,dx,dy,dz\n";
    for (auto &d : r.dirs_initial) o << "initial," << d[0] << "," << d[1] << "," << d[2] << "\n";
    for (auto &d : r.dirs_final) o << "final," << d[0] << "," << d[1] << "," << d[2] << "\n";
    PetscCall(WriteFileAtomic(comm, pre + "_fabric.csv", o.str()));
  }
  std::ostringstream o;
  o.precision(9);
  o << "{\"L_i\": " << c->L << ", \"H_i\": " << r.initial.H_f << ", \"H_f\": " << r.final.H_f << ", \"L_f\": " << r.final.L_f << ", \"theta\": " << r.final.theta << ", \"x_crest\": " << r.final.x_crest
    << ", \"intercept\": " << r.final.intercept << ", \"depth\": " << c->D << ", \"runout\": " << c->runout << "}\n";
  PetscCall(WriteFileAtomic(comm, pre + "_measures.json", o.str()));
  PetscFunctionReturn(0);
}

} // namespace reef
