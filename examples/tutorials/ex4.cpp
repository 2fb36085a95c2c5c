// ex4: synthetic coral-sand CT volume -> CT pipeline -> LS shape library + morphology report.
//
// A lump-like and a stick-like particle with intraparticle voids are rendered into a
// gel-filled cylinder with exact truth (reef-ctgen), written as raw + JSON header, read
// back, filtered, binarised, labelled, void-filled, described and written as an HDF5
// shape library (one LS group per particle). The summary compares every particle with
// the truth it was made from.
static const char help[] = "Synthetic CT volume -> CT pipeline -> shape library and morphology report.\n"
                           "  -ex4_dir DIR   folder for every file written (default ex4_out)\n"
                           "  -summary FILE  JSON summary (particles found, errors against the truth)\n"
                           "  -ctgen_* (synthetic volume) and -ct_*, -morph_* (pipeline) options apply.\n";

#include <reef/ctpipeline.hpp>
#include <reef/ctsynth.hpp>
#include <reef/sys.hpp>

#include <cmath>
#include <sys/stat.h>

struct AppCtx {
  std::string dir = "ex4_out", summary;
};

static PetscErrorCode ProcessOptions(AppCtx *ctx)
{
  char      buf[PETSC_MAX_PATH_LEN];
  PetscBool set;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetString(NULL, NULL, "-ex4_dir", buf, sizeof(buf), &set));
  if (set) ctx->dir = buf;
  PetscCall(PetscOptionsGetString(NULL, NULL, "-summary", buf, sizeof(buf), &set));
  if (set) ctx->summary = buf;
  PetscFunctionReturn(0);
}

static PetscErrorCode Run(AppCtx *ctx)
{
  reef::SynthOptions               so;
  reef::Volume                     grey;
  reef::Grid<std::uint16_t>        labels;
  std::vector<reef::SynthParticle> truth;
  PetscFunctionBeginUser;
  mkdir(ctx->dir.c_str(), 0755);
  // 1. The synthetic scan and its truth.
  so.nlump  = 1;
  so.nstick = 1;
  so.voxel  = 1e-4;
  PetscCall(reef::SynthOptionsFromOptions(NULL, &so));
  PetscCall(reef::SynthGenerate(so, &grey, &labels, &truth));
  const std::string scan = ctx->dir + "/scan";
  PetscCall(reef::SynthWrite(scan, grey, &labels, truth, so));
  std::vector<std::uint16_t>().swap(grey.v);
  std::vector<std::uint16_t>().swap(labels.v);
  // 2. The pipeline on the written file, as reef-ct would run it.
  reef::PipelineOptions po;
  po.input      = scan + ".json";
  po.library    = ctx->dir + "/shapes.h5";
  po.csv        = ctx->dir + "/morphology.csv";
  po.morph_json = ctx->dir + "/morphology.json";
  PetscCall(reef::PipelineOptionsFromOptions(NULL, &po));
  po.summary.clear(); // ex4 writes its own summary below
  std::vector<reef::ParticleResult> res;
  reef::PipelineStats               st;
  PetscCall(reef::PipelineRun(po, &res, &st));
  // 3. Report: every particle found against the truth (matched by apparent centroid).
  nlohmann::json out = reef::PipelineSummary(po, res, st, false), cmp = nlohmann::json::array();
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "ex4: %zu particles placed, %zu found (threshold %g)\n", truth.size(), res.size(), st.threshold));
  for (const auto &r : res) {
    const reef::SynthParticle *t = nullptr;
    double                     bd = 1e300;
    for (const auto &q : truth) {
      double d = 0;
      for (int a = 0; a < 3; ++a) d += std::pow(q.centroid[a] - r.m.centroid[a], 2);
      if (d < bd) {
        bd = d;
        t  = &q;
      }
    }
    nlohmann::json c;
    c["label"]                 = r.label;
    c["truth_label"]           = t->label;
    c["type"]                  = t->type;
    c["centroid_distance"]     = std::sqrt(bd);
    c["solid_volume_error"]    = r.m.solid_volume / t->solid_volume - 1;
    c["apparent_volume_error"] = r.m.apparent_volume / t->apparent_volume - 1;
    c["porosity"]              = r.m.porosity;
    c["truth_porosity"]        = t->porosity;
    cmp.push_back(c);
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %u (%s): solid %+.3f%%, apparent %+.3f%%, porosity %.3f (truth %.3f), a_yx %.3f a_zx %.3f S %.3f R %.3f\n",
                          r.label, t->type.c_str(), 100 * (r.m.solid_volume / t->solid_volume - 1), 100 * (r.m.apparent_volume / t->apparent_volume - 1),
                          r.m.porosity, t->porosity, r.m.a_yx, r.m.a_zx, r.m.sphericity, r.m.roundness));
  }
  out["placed"]     = truth.size();
  out["comparison"] = cmp;
  out["library"]    = po.library;
  if (!ctx->summary.empty()) PetscCall(reef::WriteFileAtomic(PETSC_COMM_SELF, ctx->summary, out.dump(1) + "\n"));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  AppCtx ctx;
  PetscCall(reef::ReefInitialize(&argc, &argv, NULL, help)); // checks the files and option files first
  PetscCall(ProcessOptions(&ctx));
  PetscCall(Run(&ctx));
  PetscCall(reef::ReefFinalize());
  return 0;
}

/*TEST
  test:
    suffix: small
    args: -options_file share/options/ex4.opts -summary ex4_small.json
TEST*/
