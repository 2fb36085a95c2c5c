// The CT pipeline: whole-volume stages in place, then per-particle crops.
#include <reef/ctpipeline.hpp>

#include <reef/shapelib.hpp>
#include <reef/sys.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <sys/resource.h>
#include <sys/stat.h>

namespace reef {

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double PeakRSSGB()
{
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1048576.0; // kB -> GB
}

// A list of up to 64 reals; -help shows the current list (PetscOptionsRealArray would show 64 values).
PetscErrorCode RealList(PetscOptionItems *PetscOptionsObject, const char name[], const char text[], std::vector<double> *v)
{
  PetscReal buf[65];
  PetscInt  n = 65; // one more than the list takes: a longer list is refused, not cut
  PetscBool set;
  PetscFunctionBegin;
  if (PetscOptionsObject->printhelp && PetscOptionsObject->count == 1) {
    std::ostringstream d;
    for (size_t i = 0; i < v->size(); ++i) d << (i ? "," : "") << (*v)[i];
    PetscCall((*PetscHelpPrintf)(PetscOptionsObject->comm, "  -%s%s <%s>: %s (RealArray)\n", PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "", name + 1,
                                 v->empty() ? "none" : d.str().c_str(), text));
  }
  PetscCall(PetscOptionsGetRealArray(PetscOptionsObject->options, PetscOptionsObject->prefix, name, buf, &n, &set));
  PetscCheck(!set || n <= 64, PetscOptionsObject->comm, PETSC_ERR_ARG_SIZ, "%s takes at most 64 values", name);
  if (set) v->assign(buf, buf + n);
  PetscFunctionReturn(0);
}

std::string Join(const std::string &dir, const std::string &f) { return dir.empty() ? f : dir + "/" + f; }

} // namespace

PetscErrorCode PipelineOptionsFromOptions(const char prefix[], PipelineOptions *o)
{
  char      buf[PETSC_MAX_PATH_LEN];
  PetscBool set;
  PetscFunctionBegin;
  PetscOptionsBegin(PETSC_COMM_SELF, prefix, "CT pipeline", "PipelineRun");
  auto str = [&](const char *opt, const char *help, std::string *s) -> PetscErrorCode {
    PetscFunctionBegin;
    PetscCall(PetscStrncpy(buf, s->c_str(), sizeof(buf)));
    PetscCall(PetscOptionsString(opt, help, "", buf, buf, sizeof(buf), &set));
    if (set) *s = buf;
    PetscFunctionReturn(0);
  };
  PetscCall(str("-input", "Input volume: HEADER.json | FILE.tif | FILE.h5[:/dataset]", &o->input));
  PetscCall(str("-scheme", "voids (solid phase as is) | filled (voids filled by closing and hole filling)", &o->scheme));
  PetscCall(str("-summary", "JSON summary file", &o->summary));
  PetscCall(str("-ct_output_dir", "Folder for meshes", &o->outdir));
  PetscCall(str("-ct_library", "Shape library (HDF5) to write", &o->library));
  PetscCall(str("-ct_csv", "Morphology table (CSV) to write", &o->csv));
  PetscCall(str("-ct_morph", "Full morphology report (JSON) to write", &o->morph_json));
  PetscCall(PetscOptionsReal("-voxel_size", "Voxel size (m), overrides the file's", "", o->voxel_size, &o->voxel_size, &set));
  PetscCheck(!set || (o->voxel_size > 0 && std::isfinite(o->voxel_size)), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-voxel_size %g; give a positive voxel size in m (or leave it out for the file's)", o->voxel_size);
  PetscBool b = o->wiener ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-ct_wiener", "Adaptive Wiener filter", "", b, &b, NULL));
  o->wiener = b;
  PetscCall(PetscOptionsInt("-ct_wiener_radius", "Wiener window half-width (voxels)", "", o->wiener_radius, &o->wiener_radius, NULL));
  PetscCall(PetscOptionsReal("-ct_wiener_noise", "Wiener noise variance (grey units^2; < 0: estimated)", "", o->wiener_noise, &o->wiener_noise, NULL));
  PetscCall(str("-ct_median", "Median filter: none | 2d (each slice, as medfilt2) | 3d", &o->median));
  PetscCall(PetscOptionsInt("-ct_median_radius", "Median window half-width (voxels)", "", o->median_radius, &o->median_radius, NULL));
  PetscCall(PetscOptionsReal("-ct_threshold", "Grey threshold (solid: grey > t); default: from -ct_threshold_method", "", o->threshold, &o->threshold, &set));
  if (set) o->threshold_set = true;
  PetscCall(str("-ct_threshold_method",
                "sample (midpoint on the histogram near the solid, outside air excluded) | midpoint (half-way between the grey modes either side of Otsu's threshold) | otsu",
                &o->threshold_method));
  PetscCall(PetscOptionsInt("-ct_threshold_shell", "Background shell round the solid (voxels) whose grey levels the sample threshold uses", "",
                            o->threshold_shell, &o->threshold_shell, NULL));
  PetscCall(PetscOptionsInt("-ct_connectivity", "Labelling connectivity 6|18|26", "", o->connectivity, &o->connectivity, NULL));
  PetscCall(PetscOptionsReal("-ct_min_volume", "Components smaller than this (m^3) are removed as specks", "", o->min_volume, &o->min_volume, NULL));
  PetscCall(PetscOptionsBoundedInt("-ct_max_particles",
                                   "Most particles (components of at least -ct_min_volume) a volume may hold; more are refused before the per-particle work (noise, a wrong byte_order or dtype)",
                                   "", o->max_particles, &o->max_particles, NULL, 1));
  PetscCall(PetscOptionsReal("-ct_close_radius", "Ball radius (m) of the closing that fills voids", "", o->close_radius, &o->close_radius, NULL));
  PetscCall(str("-ct_mesh", "Surface meshes: none | stl | ply", &o->mesh));
  b = o->morph ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-ct_morph_descriptors", "Compute morphology descriptors", "", b, &b, NULL));
  o->morph = b;
  PetscCall(PetscOptionsInt("-morph_smooth_iters", "Constrained-smoothing sweeps", "", o->morph_opt.smooth_iters, &o->morph_opt.smooth_iters, NULL));
  PetscCall(PetscOptionsReal("-morph_curvature_sigma", "Gaussian (voxels) before curvature", "", o->morph_opt.curv_sigma, &o->morph_opt.curv_sigma, NULL));
  PetscCall(PetscOptionsReal("-morph_corner_tol", "Corner margin of eq. 5", "", o->morph_opt.corner_tol, &o->morph_opt.corner_tol, NULL));
  b = o->morph_opt.pores ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-morph_pores", "Pore size distribution", "", b, &b, NULL));
  o->morph_opt.pores = b;
  b = o->morph_opt.roundness ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-morph_roundness", "Wadell roundness", "", b, &b, NULL));
  o->morph_opt.roundness = b;
  PetscCall(RealList(PetscOptionsObject, "-ct_ls_spacing", "Level-set grid spacings (m; 0 = scan resolution); the first is the library's main grid", &o->ls_spacing));
  PetscCall(RealList(PetscOptionsObject, "-ct_porosity_factors", "Downsampling factors of the porosity-against-resolution curve (integers >= 1)", &o->porosity_curve));
  PetscOptionsEnd();
  PetscCheck(o->scheme == "voids" || o->scheme == "filled", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-scheme %s; valid schemes are voids, filled",
             o->scheme.c_str());
  PetscCheck(o->threshold_method == "sample" || o->threshold_method == "otsu" || o->threshold_method == "midpoint", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "-ct_threshold_method %s; valid methods are sample, midpoint, otsu", o->threshold_method.c_str());
  PetscCheck(o->threshold_shell >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_threshold_shell %d; valid widths are >= 1 voxel",
             (int)o->threshold_shell);
  PetscCheck(o->median == "none" || o->median == "2d" || o->median == "3d", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-ct_median %s; valid values are none, 2d, 3d",
             o->median.c_str());
  PetscCheck(o->mesh == "none" || o->mesh == "stl" || o->mesh == "ply", PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-ct_mesh %s; valid values are none, stl, ply",
             o->mesh.c_str());
  PetscCheck(o->min_volume >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_min_volume %g; valid values are >= 0 (m^3)", o->min_volume);
  PetscCheck(o->close_radius >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_close_radius %g; valid values are >= 0 (m)", o->close_radius);
  for (double s : o->ls_spacing)
    PetscCheck(s >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ct_ls_spacing %g; spacings are >= 0 (m; 0 = scan resolution)", s);
  for (double f : o->porosity_curve)
    PetscCheck(f >= 1 && f <= 4096 && std::fabs(f - std::round(f)) < 1e-9, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "-ct_porosity_factors %.17g; factors are integers from 1 to 4096 (a downsampling of the scan)", f);
  // Output files are checked before any work (a bad path would otherwise fail after the whole pipeline).
  const std::pair<const char *, const std::string *> outs[] = {{"-summary", &o->summary}, {"-ct_csv", &o->csv}, {"-ct_morph", &o->morph_json}, {"-ct_library", &o->library}};
  for (const auto &q : outs)
    if (!q.second->empty()) PetscCall(CheckOutputPath(PETSC_COMM_SELF, q.first, *q.second));
  if (o->mesh != "none") PetscCall(CheckOutputPath(PETSC_COMM_SELF, "-ct_output_dir", Join(o->outdir, "particle_0001_" + o->scheme + "." + o->mesh)));
  PetscFunctionReturn(0);
}

PetscErrorCode PipelineRun(const PipelineOptions &o, std::vector<ParticleResult> *res, PipelineStats *st, const PipelineParticleHook &hook)
{
  Volume vol;
  PetscFunctionBegin;
  double t0 = Now();
  PetscCall(VolumeRead(o.input, o.voxel_size, &vol));
  st->timing["read"] = Now() - t0;
  PetscCall(PipelineRunVolume(o, &vol, res, st, hook));
  PetscFunctionReturn(0);
}

// The grey-value stage: filters (Wiener, median), the threshold and the binary mask of the solid.
// The grey data are released once the mask is made.
static PetscErrorCode FilterAndBinarize(const PipelineOptions &o, const std::string &src, Volume *vol, PipelineStats *st, Mask *mask)
{
  PetscFunctionBegin;
  std::uint16_t lo = 65535, hi = 0;
  for (auto x : vol->v) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  PetscCheck(hi > lo, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: every voxel has grey value %g: the volume is empty (nothing to segment)", src.c_str(),
             vol->offset + vol->scale * lo);
  double t = Now();
  if (o.wiener) {
    double nu = o.wiener_noise >= 0 ? o.wiener_noise / (vol->scale * vol->scale) : -1;
    PetscCall(VolumeWiener(vol, (int)o.wiener_radius, nu, &nu));
    st->noise_var       = nu * vol->scale * vol->scale;
    st->timing["wiener"] = Now() - t;
  }
  t = Now();
  if (o.median != "none") {
    PetscCall(VolumeMedian(vol, (int)o.median_radius, o.median == "3d"));
    st->timing["median"] = Now() - t;
  }
  t = Now();
  double thr; // data units
  if (o.threshold_set) {
    thr = (o.threshold - vol->offset) / vol->scale;
  } else {
    if (o.threshold_method == "sample") PetscCall(VolumeSampleThreshold(*vol, (int)o.threshold_shell, &thr, nullptr));
    else {
      PetscCall(VolumeOtsu(*vol, &thr));
      if (o.threshold_method == "midpoint") PetscCall(VolumeMidpointThreshold(*vol, thr, &thr));
    }
  }
  st->threshold = vol->offset + vol->scale * thr;
  std::int64_t nsolid = 0;
  PetscCall(VolumeBinarize(*vol, thr, mask, &nsolid));
  const double glo = vol->offset + vol->scale * lo, ghi = vol->offset + vol->scale * hi;
  PetscCheck(nsolid > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-ct_threshold %g leaves no solid voxel in %s; valid thresholds lie between the grey values %g and %g (omit -ct_threshold for the automatic one)",
             st->threshold, src.c_str(), glo, ghi);
  PetscCheck(nsolid < vol->size(), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "Threshold %g makes every voxel of %s solid; valid thresholds lie between the grey values %g and %g", st->threshold, src.c_str(), glo, ghi);
  st->solid_voxels = nsolid;
  std::vector<std::uint16_t>().swap(vol->v); // the grey data are not needed any more
  st->timing["binarize"] = Now() - t;
  PetscFunctionReturn(0);
}

// The components that are grains: at least -ct_min_volume, no more than -ct_max_particles, not
// all specks (a volume read with the wrong byte order or type is noise).
static PetscErrorCode KeepGrains(const PipelineOptions &o, const std::string &src, const std::vector<Component> &comps, double h, PipelineStats *st, std::vector<Component> *kept)
{
  PetscFunctionBegin;
  const double vmin   = o.min_volume / (h * h * h);
  std::vector<Component> keep;
  for (auto &c : comps)
    if ((double)c.voxels >= vmin) keep.push_back(c);
  st->specks = (std::int64_t)(comps.size() - keep.size());
  {
    std::int64_t tiny = 0;
    for (const auto &c : keep) tiny += c.voxels <= 8;
    if (keep.size() >= 100 && tiny > (std::int64_t)(0.9 * (double)keep.size()))
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "reef-ct warning: %lld of the %zu particles of %s have at most 8 voxels: noise, not grains? (check the header's byte_order and dtype, or raise -ct_min_volume)\n",
                            (long long)tiny, keep.size(), src.c_str()));
  }
  PetscCheck((std::int64_t)keep.size() <= o.max_particles, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "%s: %zu components of at least -ct_min_volume %g m^3 (%g voxels) after thresholding at %g, more than -ct_max_particles %" PetscInt_FMT
             " (largest %lld voxels): this is noise, not grains; check the header's byte_order and dtype, raise -ct_min_volume, or raise -ct_max_particles",
             src.c_str(), keep.size(), o.min_volume, vmin, st->threshold, o.max_particles,
             (long long)std::max_element(keep.begin(), keep.end(), [](const Component &a, const Component &b) { return a.voxels < b.voxels; })->voxels);
  PetscCheck(!keep.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "%s: no component of at least -ct_min_volume %g m^3 (%g voxels) after thresholding at %g (%lld smaller components); lower -ct_min_volume or change -ct_threshold",
             src.c_str(), o.min_volume, vmin, st->threshold, (long long)comps.size());
  *kept = std::move(keep);
  PetscFunctionReturn(0);
}

// The run's files: -summary, the morphology JSON and the per-particle CSV, each written atomically.
static PetscErrorCode WritePipelineOutputs(const PipelineOptions &o, const std::vector<ParticleResult> &res, const PipelineStats &st)
{
  PetscFunctionBegin;
  nlohmann::json sum       = PipelineSummary(o, res, st, false);
  if (!o.summary.empty()) PetscCall(WriteFileAtomic(PETSC_COMM_SELF, o.summary, sum.dump(1) + "\n"));
  if (!o.morph_json.empty()) PetscCall(WriteFileAtomic(PETSC_COMM_SELF, o.morph_json, PipelineSummary(o, res, st, true).dump(1) + "\n"));
  if (!o.csv.empty()) {
    std::ostringstream c;
    c.precision(9);
    c << "label,voxels,solid_volume,apparent_volume,porosity,equivalent_diameter,surface_area,mesh_volume,Lx,Ly,Lz,a_yx,a_zx,sphericity,roundness,r_ins,"
         "ncorners,pore_mean_thickness,centroid_x,centroid_y,centroid_z\n";
    for (const auto &r : res)
      c << r.label << ',' << r.voxels << ',' << r.m.solid_volume << ',' << r.m.apparent_volume << ',' << r.m.porosity << ',' << r.m.equivalent_diameter << ','
        << r.m.area << ',' << r.m.volume << ',' << r.m.L[0] << ',' << r.m.L[1] << ',' << r.m.L[2] << ',' << r.m.a_yx << ',' << r.m.a_zx << ','
        << r.m.sphericity << ',' << r.m.roundness << ',' << r.m.r_ins << ',' << r.m.ncorners << ',' << r.m.pore_mean_thickness << ',' << r.m.centroid[0]
        << ',' << r.m.centroid[1] << ',' << r.m.centroid[2] << '\n';
    PetscCall(WriteFileAtomic(PETSC_COMM_SELF, o.csv, c.str()));
  }
  PetscFunctionReturn(0);
}

// -ct_library: the shape library the particles go into, with the scan's scheme, voxel and source.
static PetscErrorCode OpenLibrary(const PipelineOptions &o, const std::string &src, double h, ShapeLibraryWriter *lib)
{
  PetscFunctionBegin;
  if (!o.library.empty()) {
    char vs[32];
    std::snprintf(vs, sizeof vs, "%.17g", h);
    PetscCall(lib->Open(o.library, {{"scheme", o.scheme}, {"voxel_size", vs}, {"source", src}}));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode PipelineRunVolume(const PipelineOptions &o, Volume *vol, std::vector<ParticleResult> *res, PipelineStats *st, const PipelineParticleHook &hook)
{
  PetscFunctionBegin;
  const std::string src = vol->source.empty() ? std::string("(volume)") : vol->source;
  PetscCheck(vol->size() > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: the volume is empty (0 voxels)", src.c_str());
  const double h = vol->h;
  Mask         mask;
  PetscCall(FilterAndBinarize(o, src, vol, st, &mask));
  double t = Now();
  t                      = Now();
  Labels                 labels;
  std::vector<Component> comps;
  PetscCall(LabelComponents(mask, (int)o.connectivity, &labels, &comps));
  std::vector<std::uint8_t>().swap(mask.v);
  st->timing["label"] = Now() - t;
  st->components      = (std::int64_t)comps.size();
  std::vector<Component> keep;
  PetscCall(KeepGrains(o, src, comps, h, st, &keep));
  // Per particle.
  ShapeLibraryWriter lib;
  PetscCall(OpenLibrary(o, src, h, &lib));
  const std::int64_t pad = (std::int64_t)std::ceil(o.close_radius / h) + 3;
  double             tcrop = 0, tclose = 0, tmorph = 0, tmesh = 0, tls = 0;
  res->clear();
  for (size_t q = 0; q < keep.size(); ++q) {
    ParticleResult r;
    r.label = (std::uint32_t)(q + 1);
    Mask solid, app;
    t = Now();
    PetscCall(LabelsExtract(labels, keep[q], pad, &solid));
    tcrop += Now() - t;
    t   = Now();
    app = solid;
    PetscCall(MaskClose(&app, o.close_radius / h));
    PetscCall(MaskFillHoles(&app));
    for (std::int64_t i = 0; i < app.size(); ++i) app.v[(size_t)i] |= solid.v[(size_t)i];
    tclose += Now() - t;
    t = Now();
    Mesh surf;
    if (o.morph) PetscCall(MorphCompute(app, &solid, o.morph_opt, &r.m, &surf));
    else {
      std::int64_t ns = 0, na = 0;
      for (auto x : solid.v) ns += x;
      for (auto x : app.v) na += x;
      r.m.solid_voxels = ns;
      r.m.apparent_voxels = na;
      r.m.solid_volume = ns * h * h * h;
      r.m.apparent_volume = na * h * h * h;
      r.m.porosity = 1.0 - (double)ns / (double)na;
      r.m.equivalent_diameter = std::cbrt(6 * r.m.apparent_volume / M_PI);
      for (int a = 0; a < 3; ++a) r.m.centroid[a] = (keep[q].sum[a] / keep[q].voxels + 0.5) * h;
    }
    tmorph += Now() - t;
    const Mask &use = o.scheme == "voids" ? solid : app;
    r.voxels        = o.scheme == "voids" ? r.m.solid_voxels : r.m.apparent_voxels;
    // Porosity against resolution (paper Fig. 12): box-average both masks, threshold at 1/2.
    for (double f : o.porosity_curve) {
      const int k = (int)std::round(f);
      Field     fs, fa;
      PetscCall(MaskDownsample(solid, k, &fs));
      PetscCall(MaskDownsample(app, k, &fa));
      std::int64_t ns = 0, na = 0;
      for (float x : fs.v) ns += x >= 0.5f;
      for (float x : fa.v) na += x >= 0.5f;
      const double hk = h * k;
      r.porosity_curve.push_back({hk, ns * hk * hk * hk, na ? 1.0 - (double)ns / (double)na : 0.0});
    }
    t = Now();
    if (o.mesh != "none") {
      Mesh mv;
      if (o.scheme == "voids" || !o.morph) {
        Field phi;
        PetscCall(MaskSmoothSurface(use, o.morph_opt.smooth_iters, o.morph_opt.band, o.morph_opt.slack, &phi));
        PetscCall(MeshIsosurface(phi, 0.0, &mv));
      } else mv = surf;
      char name[64];
      std::snprintf(name, sizeof(name), "particle_%04u_%s.%s", r.label, o.scheme.c_str(), o.mesh.c_str());
      if (o.mesh == "stl") PetscCall(MeshWriteSTL(Join(o.outdir, name), mv));
      else PetscCall(MeshWritePLY(Join(o.outdir, name), mv));
    }
    tmesh += Now() - t;
    t = Now();
    if (lib.IsOpen() || !o.ls_spacing.empty()) {
      ShapeLibraryEntry e;
      if (lib.IsOpen()) {
        char gname[32];
        std::snprintf(gname, sizeof(gname), "p%04u", r.label);
        e.name       = gname;
        e.type       = SHAPE_LS;
        e.provenance = "ct";
        e.source     = src;
        e.label      = r.label;
        e.volume     = o.scheme == "voids" ? r.m.solid_volume : r.m.apparent_volume;
        e.apparent_volume = r.m.apparent_volume, e.equivalent_diameter = r.m.equivalent_diameter, e.surface_area = r.m.area;
        e.morph      = {{"solid_volume", r.m.solid_volume}, {"porosity", r.m.porosity}, {"a_yx", r.m.a_yx}, {"a_zx", r.m.a_zx}, {"sphericity", r.m.sphericity},
                        {"roundness", r.m.roundness}, {"r_ins", r.m.r_ins}};
      }
      for (size_t s = 0; s < o.ls_spacing.size(); ++s) {
        // The largest whole number of voxels not above the spacing asked (2e-4 m of 8e-5 m voxels:
        // 2, a 160 um grid), so that a run may still ask for that spacing (-shape_ls_spacing coarsens).
        const int k = o.ls_spacing[s] <= 0 ? 1 : std::max(1, (int)std::floor(o.ls_spacing[s] / h * (1 + 1e-9)));
        if (o.ls_spacing[s] > 0 && std::fabs(k * h - o.ls_spacing[s]) > 1e-9 * o.ls_spacing[s] && res->empty())
          PetscCall(PetscPrintf(PETSC_COMM_SELF, "reef-ct: -ct_ls_spacing %g is not a whole number of %g m voxels: the grid is %d voxels, %g m\n", o.ls_spacing[s], h, k, k * h));
        Field     phi;
        Mask      mk;
        if (k == 1) mk = use;
        else {
          Field fr;
          PetscCall(MaskDownsample(use, k, &fr));
          mk.n = fr.n;
          mk.h = fr.h;
          PetscCallCXX(mk.v.resize((size_t)fr.size()));
          for (std::int64_t i = 0; i < fr.size(); ++i) mk.v[(size_t)i] = fr.v[(size_t)i] >= 0.5f;
        }
        PetscCall(MaskSignedDistance(mk, &phi));
        std::int64_t npos = 0;
        for (float x : phi.v) npos += x > 0;
        r.ls_volume.push_back({k * h, npos * std::pow(k * h, 3)});
        if (lib.IsOpen()) {
          // First grid node = centre of the first coarse voxel, in metres from the volume's first voxel corner.
          ShapeLibraryGrid L;
          for (int a = 0; a < 3; ++a) L.dims[a] = (long long)phi.n[a], L.origin[a] = use.origin[a] * h + 0.5 * k * h;
          L.spacing = phi.h;
          L.phi     = std::move(phi.v);
          if (s == 0) e.ls = std::move(L);
          else {
            char sub[32];
            std::snprintf(sub, sizeof(sub), "ls_%dum", (int)std::round(k * h * 1e6));
            e.ls_more.emplace_back(sub, std::move(L));
          }
        }
      }
      if (hook) PetscCall(hook(r, surf, lib.IsOpen() ? &e : nullptr));
      if (lib.IsOpen()) PetscCall(lib.Add(e));
    } else if (hook) PetscCall(hook(r, surf, nullptr));
    tls += Now() - t;
    res->push_back(std::move(r));
  }
  PetscCall(lib.Close());
  st->timing["crop"]       = tcrop;
  st->timing["fill_voids"] = tclose;
  st->timing["morphology"] = tmorph;
  st->timing["mesh"]       = tmesh;
  st->timing["levelset"]   = tls;
  st->peak_rss_gb          = PeakRSSGB();
  PetscCall(WritePipelineOutputs(o, *res, *st));
  PetscFunctionReturn(0);
}

nlohmann::json PipelineSummary(const PipelineOptions &o, const std::vector<ParticleResult> &res, const PipelineStats &st, bool full)
{
  nlohmann::json j, arr = nlohmann::json::array();
  for (const auto &r : res) {
    nlohmann::json p;
    p["label"]               = r.label;
    p["voxels"]              = r.voxels;
    p["solid_volume"]        = r.m.solid_volume;
    p["apparent_volume"]     = r.m.apparent_volume;
    p["porosity"]            = r.m.porosity;
    p["equivalent_diameter"] = r.m.equivalent_diameter;
    p["a_yx"]                = r.m.a_yx;
    p["a_zx"]                = r.m.a_zx;
    p["sphericity"]          = r.m.sphericity;
    p["roundness"]           = r.m.roundness;
    p["centroid"]            = {r.m.centroid[0], r.m.centroid[1], r.m.centroid[2]};
    if (full) {
      p["surface_area"]        = r.m.area;
      p["mesh_volume"]         = r.m.volume;
      p["L"]                   = {r.m.L[0], r.m.L[1], r.m.L[2]};
      p["principal_axes"]      = {{r.m.axes[0][0], r.m.axes[0][1], r.m.axes[0][2]}, {r.m.axes[1][0], r.m.axes[1][1], r.m.axes[1][2]}, {r.m.axes[2][0], r.m.axes[2][1], r.m.axes[2][2]}};
      p["r_ins"]               = r.m.r_ins;
      p["corners"]             = r.m.ncorners;
      p["pore_size_edges"]     = r.m.pore_edges;
      p["pore_volume_fraction"] = r.m.pore_volume_fraction;
      p["pore_bodies"]         = r.m.pore_bodies;
      p["pore_mean_thickness"] = r.m.pore_mean_thickness;
      nlohmann::json pc        = nlohmann::json::array();
      for (const auto &c : r.porosity_curve) pc.push_back({{"spacing", c[0]}, {"solid_volume", c[1]}, {"porosity", c[2]}});
      p["porosity_curve"] = pc;
      nlohmann::json lv   = nlohmann::json::array();
      for (const auto &c : r.ls_volume) lv.push_back({{"spacing", c[0]}, {"volume", c[1]}});
      p["ls_volume"] = lv;
      if (!r.extra.is_null()) p["extra"] = r.extra;
    }
    arr.push_back(p);
  }
  j["particles"]    = arr;
  j["scheme"]       = o.scheme;
  j["input"]        = o.input;
  j["threshold"]    = st.threshold;
  j["noise_var"]    = st.noise_var;
  j["components"]   = st.components;
  j["specks"]       = st.specks;
  j["solid_voxels"] = st.solid_voxels;
  j["timing"]       = st.timing;
  j["peak_rss_gb"]  = st.peak_rss_gb;
  return j;
}

PetscErrorCode CTPipelineRegisterFileOptions()
{
  PetscFunctionBegin;
  PetscCall(FileOptionRegister("-input", FileRole::In));
  PetscCall(FileOptionRegister("-ct_library", FileRole::Out));
  PetscCall(FileOptionRegister("-ct_csv", FileRole::Out));
  PetscCall(FileOptionRegister("-ct_morph", FileRole::Out));
  PetscFunctionReturn(0);
}

} // namespace reef
