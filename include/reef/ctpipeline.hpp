// The CT pipeline of paper section 2.1: noise removal (adaptive Wiener), median
// filter, binarisation (Otsu or a threshold), 3-D labelling, speck removal, then
// per particle: the solid crop (scheme "voids") or the void-filled crop (scheme
// "filled": closing by a ball, then hole filling), morphology, surface mesh,
// level-set grids at the scan resolution and downsampled, and a shape library.
#pragma once

#include <reef/morph.hpp>

#include <nlohmann/json.hpp>

#include <functional>

namespace reef {

struct PipelineOptions {
  std::string input;              // -input: HEADER.json | FILE.tif | FILE.h5[:/dataset]
  std::string scheme = "voids";   // -scheme voids|filled
  std::string summary;            // -summary FILE.json
  std::string outdir;             // -ct_output_dir: meshes (and default library/csv/morph files) go here
  std::string library;            // -ct_library FILE.h5 (shape library; empty: none)
  std::string csv, morph_json;    // -ct_csv, -ct_morph
  double      voxel_size = 0;     // -voxel_size: overrides the file's voxel size (m)
  bool        wiener = true;      // -ct_wiener
  PetscInt    wiener_radius = 1;  // -ct_wiener_radius
  double      wiener_noise = -1;  // -ct_wiener_noise (grey units of the file; < 0: estimated)
  std::string median = "none";    // -ct_median none|2d|3d (off by default: it removes pores a few voxels across, +1 % solid at 40 um)
  PetscInt    median_radius = 1;  // -ct_median_radius
  double      threshold = -1;     // -ct_threshold (grey units of the file; unset: Otsu)
  bool        threshold_set = false;
  std::string threshold_method = "sample"; // -ct_threshold_method sample|midpoint|otsu: sample = midpoint on the histogram of the
                                           // voxels near the solid (outside air excluded); midpoint = half-way between the grey
                                           // modes either side of Otsu's split of the whole volume; otsu = that split
  PetscInt    threshold_shell = 4; // -ct_threshold_shell: width (voxels) of the background shell round the solid for "sample"
  PetscInt    connectivity = 26;  // -ct_connectivity 6|18|26
  double      min_volume = 0.5e-9; // -ct_min_volume: components smaller than this (m^3) are specks
  PetscInt    max_particles = 10000; // -ct_max_particles: more components than this above -ct_min_volume are refused (noise, a wrong header)
  double      close_radius = 0.3e-3; // -ct_close_radius: ball radius (m) of the closing that fills voids
  std::string mesh = "none";      // -ct_mesh none|stl|ply
  std::vector<double> ls_spacing{2e-4, 0}; // -ct_ls_spacing: LS grid spacings (m); 0 = scan resolution; first is the library's main grid
  std::vector<double> porosity_curve{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}; // -ct_porosity_factors: downsampling factors
  bool        morph = true;       // -ct_morph_descriptors
  MorphOptions morph_opt;         // -morph_*
};

struct ParticleResult;
struct ShapeLibraryEntry;
// Called once per particle with its void-filled surface mesh and, when a library is written,
// the particle's library entry before it is written (else null); extra values go into
// ParticleResult::extra. Lets tools add fits from other modules (e.g. spherical harmonics
// into entry->sh_*) without the image module linking them.
using PipelineParticleHook = std::function<PetscErrorCode(ParticleResult &, const Mesh &surface, ShapeLibraryEntry *entry)>;

struct ParticleResult {
  std::uint32_t label = 0;        // 1..N in raster order of the particle's first voxel
  std::int64_t  voxels = 0;       // voxels of the scheme's mask (solid for voids, void-filled for filled)
  Morphology    m;
  std::vector<std::array<double, 3>> porosity_curve; // (spacing m, solid volume m^3, porosity)
  std::vector<std::array<double, 2>> ls_volume;      // (spacing m, volume of phi > 0 m^3)
  nlohmann::json extra;                              // values added by a PipelineParticleHook
};

struct PipelineStats {
  double      threshold = 0, noise_var = 0; // grey units of the file
  std::int64_t components = 0, specks = 0, solid_voxels = 0;
  nlohmann::json timing;          // seconds per stage
  double      peak_rss_gb = 0;
};

PetscErrorCode PipelineOptionsFromOptions(const char prefix[], PipelineOptions *opt);
// Runs every selected stage; writes the library, meshes, CSV, morphology JSON and summary that are asked for.
PetscErrorCode PipelineRun(const PipelineOptions &opt, std::vector<ParticleResult> *res, PipelineStats *stats, const PipelineParticleHook &hook = nullptr);
// The same, on a volume already in memory (consumed: its memory is released after binarisation).
PetscErrorCode PipelineRunVolume(const PipelineOptions &opt, Volume *vol, std::vector<ParticleResult> *res, PipelineStats *stats,
                                 const PipelineParticleHook &hook = nullptr);
// The summary object of the -summary contract (and the fuller morphology report).
nlohmann::json PipelineSummary(const PipelineOptions &opt, const std::vector<ParticleResult> &res, const PipelineStats &stats, bool full);

// The pipeline's file options (-input, -ct_library, -ct_csv, -ct_morph), for the run's
// file checks; ReefInitializePackage calls it.
PetscErrorCode CTPipelineRegisterFileOptions();

} // namespace reef
