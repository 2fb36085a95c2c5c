// bench_ct: throughput of each CT pipeline stage on an n^3 synthetic scan (default 512^3 at 40 um).
//   bench_ct -n 512 -summary bench_ct.json [-median3d 1]
// Whole-volume stages report Mvoxel/s; per-particle stages report seconds per particle.
static const char help[] = "CT pipeline stage throughput on a synthetic n^3 volume.\n";

#include <reef/ctpipeline.hpp>
#include <reef/ctsynth.hpp>
#include <reef/sys.hpp>

#include <chrono>
#include <cmath>
#include <sys/resource.h>

static double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

static PetscErrorCode Run()
{
  PetscInt  n = 512;
  PetscBool m3 = PETSC_TRUE;
  char      out[PETSC_MAX_PATH_LEN] = "";
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &n, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-median3d", &m3, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-summary", out, sizeof(out), NULL));
  reef::SynthOptions so;
  so.voxel             = 40e-6;
  so.cylinder_diameter = n * so.voxel;
  so.height            = n * so.voxel;
  so.nlump             = 3;
  so.nstick            = 0;
  so.dmin = so.dmax = std::min(8e-3, 0.3 * n * so.voxel);
  so.gap            = 0.5e-3;
  so.check_ranges   = false;
  PetscCall(reef::SynthOptionsFromOptions(NULL, &so));
  reef::Volume                     v;
  std::vector<reef::SynthParticle> truth;
  double                           t = Now();
  PetscCall(reef::SynthGenerate(so, &v, nullptr, &truth));
  nlohmann::json j;
  const double   mv = v.size() / 1e6;
  j["dims"]         = {v.n[0], v.n[1], v.n[2]};
  j["particles"]    = truth.size();
  j["generate_s"]   = Now() - t;
  auto stage = [&](const char *name, double dt) {
    j["stages"][name] = {{"seconds", dt}, {"mvoxel_per_s", mv / dt}};
    PetscPrintf(PETSC_COMM_SELF, "%-14s %8.3f s  %8.1f Mvoxel/s\n", name, dt, mv / dt);
  };
  reef::Volume w = v;
  t              = Now();
  PetscCall(reef::VolumeWiener(&w, 1, -1, nullptr));
  stage("wiener_r1", Now() - t);
  reef::Volume m = w;
  t              = Now();
  PetscCall(reef::VolumeMedian(&m, 1, false));
  stage("median_2d_r1", Now() - t);
  if (m3) {
    reef::Volume m3v = w;
    t                = Now();
    PetscCall(reef::VolumeMedian(&m3v, 1, true));
    stage("median_3d_r1", Now() - t);
  }
  double thr;
  t = Now();
  PetscCall(reef::VolumeOtsu(m, &thr));
  stage("otsu", Now() - t);
  reef::Mask   mask;
  std::int64_t ns;
  t = Now();
  PetscCall(reef::VolumeBinarize(m, thr, &mask, &ns));
  stage("binarize", Now() - t);
  reef::Labels                 L;
  std::vector<reef::Component> comps;
  t = Now();
  PetscCall(reef::LabelComponents(mask, 26, &L, &comps));
  stage("label_26", Now() - t);
  std::vector<float> d2;
  t = Now();
  PetscCall(reef::SquaredEDT(mask, 0, &d2));
  stage("edt_full", Now() - t);
  // Per particle: the largest components (the particles).
  std::sort(comps.begin(), comps.end(), [](auto &a, auto &b) { return a.voxels > b.voxels; });
  comps.resize(std::min(comps.size(), truth.size()));
  double tc = 0, tm = 0, tl = 0;
  for (auto &c : comps) {
    reef::Mask s, a;
    PetscCall(reef::LabelsExtract(L, c, 11, &s));
    a = s;
    t = Now();
    PetscCall(reef::MaskClose(&a, 7.5));
    PetscCall(reef::MaskFillHoles(&a));
    tc += Now() - t;
    t = Now();
    reef::Morphology  d;
    reef::MorphOptions mo;
    PetscCall(reef::MorphCompute(a, &s, mo, &d, nullptr));
    tm += Now() - t;
    t = Now();
    reef::Field phi, fr;
    PetscCall(reef::MaskSignedDistance(s, &phi));
    PetscCall(reef::MaskDownsample(s, 5, &fr));
    tl += Now() - t;
  }
  const double np = std::max<double>(1, comps.size());
  j["per_particle"] = {{"particles", comps.size()}, {"fill_voids_s", tc / np}, {"morphology_s", tm / np}, {"levelset_s", tl / np}};
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "per particle (%zu): fill voids %.2f s, morphology %.2f s, level set %.2f s\n", comps.size(), tc / np, tm / np, tl / np));
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  j["peak_rss_gb"] = u.ru_maxrss / 1048576.0;
  if (out[0]) PetscCall(reef::WriteFileAtomic(PETSC_COMM_SELF, out, j.dump(1) + "\n"));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(Run());
  PetscCall(PetscFinalize());
  return 0;
}
