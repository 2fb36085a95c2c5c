// Image: CT volumes, their I/O, the filters of the CT pipeline, connected
// components, exact distance transforms, ball morphology and surface meshes.
//
// Volumes are x-fastest arrays. A grey volume is held as uint16 whatever its
// file type (float32 files are mapped linearly onto 0..65535 and the map is
// kept in scale/offset), so that a 1250^3 scan takes 3.9 GB. Indices are
// 64-bit: 1250^3 exceeds a 32-bit PetscInt.
#pragma once

#include <reef/geom.hpp>

#include <petscsys.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace reef {

// Grey volume; the physical grey value of a voxel is offset + scale * v[i].
struct Volume : Grid<std::uint16_t> {
  double      scale = 1, offset = 0;
  std::string dtype = "uint16"; // type of the file it came from
  std::string source;           // file it came from
};

// ---------------------------------------------------------------- I/O
// Reads a volume. path is one of
//   HEADER.json               raw data described by the JSON header (see docs/ct-pipeline.md)
//   FILE.tif | FILE.tiff      multi-page 8/16-bit greyscale TIFF, one page per z slice
//   FILE.h5[:/dataset]        3-D HDF5 dataset (C order z,y,x; default dataset "/volume");
//                             attribute "voxel_size" (m) on the dataset if present
// voxel_size overrides the file's voxel size when > 0 (required for TIFF without it).
PetscErrorCode VolumeRead(const std::string &path, double voxel_size, Volume *vol);
// Parses and checks a raw-volume header; *rawpath is the data file with the header's folder prepended.
PetscErrorCode VolumeReadHeader(const std::string &header, Index3 *dims, double *voxel, std::string *dtype, std::string *byte_order,
                                std::string *rawpath);
// Writes HEADER.json plus the raw file next to it (same stem, ".raw"); dtype "uint8"|"uint16"|"float32".
// Data are written little-endian; grey values are converted with the volume's scale/offset for float32.
PetscErrorCode VolumeWriteRaw(const std::string &header, const Volume &vol, const std::string &dtype);
PetscErrorCode VolumeWriteTIFF(const std::string &path, const Volume &vol);
PetscErrorCode VolumeWriteHDF5(const std::string &path, const std::string &dataset, const Volume &vol);


// ---------------------------------------------------------------- filters (in place, slab by slab)
// Adaptive Wiener filter (MATLAB wiener2 extended to 3-D): with local mean m and
// variance s2 over a (2r+1)^3 box, out = m + max(s2 - nu, 0)/max(s2, nu) (in - m).
// noise_var < 0: nu = mean local variance over the volume (estimated from up to 64 slices).
// *nu_used (may be null) returns nu in grey units of the data.
PetscErrorCode VolumeWiener(Volume *vol, int radius, double noise_var, double *nu_used);
// Median over a (2r+1)^3 box (three_d) or over (2r+1)^2 in each z slice (MATLAB medfilt2 per slice).
PetscErrorCode VolumeMedian(Volume *vol, int radius, bool three_d);
// Otsu's threshold on the 65536-bin histogram; a voxel is solid when v > *t.
PetscErrorCode VolumeOtsu(const Volume &vol, double *t);
// Half-way level between the grey modes either side of t (histogram smoothed over 1/256 of
// the range): the 50 % iso-level of the blurred solid/background edge, unbiased by partial volume.
PetscErrorCode VolumeMidpointThreshold(const Volume &vol, double t, double *tmid);
// Threshold from the grey levels of the sample alone: the voxels above Otsu's split of the whole
// histogram, dilated by a box of `shell` voxels, make the region whose histogram gets Otsu's split
// and then the midpoint rule, so that air round the container neither pulls the split nor supplies
// the lower mode. While the voxels above the coarse split hold two phases themselves (a valley deeper
// than half the lower of their modes at their own Otsu split: the split separated air from the rest),
// they are split again, up to three times. *tcoarse (may be null): the coarse split the region came from.
PetscErrorCode VolumeSampleThreshold(const Volume &vol, int shell, double *t, double *tcoarse);
// Solid mask: 1 where v > t. *nsolid counts them.
PetscErrorCode VolumeBinarize(const Volume &vol, double t, Mask *mask, std::int64_t *nsolid);

// ---------------------------------------------------------------- labelling
struct Component {
  std::uint32_t label  = 0; // value in the label volume
  std::int64_t  voxels = 0;
  Index3        lo{0, 0, 0}, hi{0, 0, 0}; // inclusive bounding box
  double        sum[3] = {0, 0, 0};       // sum of voxel indices (centroid = sum/voxels)
};
// 3-D connected components of mask != 0 (connectivity 6, 18 or 26), two-pass union-find.
// Labels are 1..N in raster order of first voxel; comps[l-1] describes label l.
PetscErrorCode LabelComponents(const Mask &mask, int connectivity, Labels *labels, std::vector<Component> *comps);
// Copies voxels equal to `label` inside comp's box, padded by pad voxels on every side, into a crop.
PetscErrorCode LabelsExtract(const Labels &labels, const Component &comp, std::int64_t pad, Mask *crop);

// ---------------------------------------------------------------- distance transforms and morphology
// SquaredEDT (reef/geom.hpp) is the distance transform these are built on.
// Dilation and erosion by a ball of radius r voxels (EDT thresholding), closing = dilate then erode.
PetscErrorCode MaskDilate(Mask *m, double r);
PetscErrorCode MaskErode(Mask *m, double r);
PetscErrorCode MaskClose(Mask *m, double r);
// Fills every background region not 6-connected to the crop's border.
PetscErrorCode MaskFillHoles(Mask *m);
// Grows the crop by pad voxels on each side (origin moves accordingly).
PetscErrorCode MaskPad(Mask *m, std::int64_t pad);
// Box-average downsampling by an integer factor k (partial blocks at the far end average what they hold).
PetscErrorCode MaskDownsample(const Mask &m, int k, Field *frac);
// Signed distance (m, > 0 inside): +(d_out - h/2) inside, -(d_in - h/2) outside, voxel centres.
PetscErrorCode MaskSignedDistance(const Mask &m, Field *phi);
// Separable Gaussian smoothing of a field (sigma in voxels, kernel cut at 3 sigma), in place.
PetscErrorCode FieldGaussian(Field *f, double sigma);

// Surface meshes (Mesh, MeshIsosurface, MeshWriteSTL/PLY): reef/geom.hpp.

} // namespace reef
