// Volume I/O: raw + JSON header, multi-page TIFF (libtiff), HDF5 (C API, serial use).
#include <reef/atomicfile.hpp>
#include <reef/image.hpp>
#include <reef/sys.hpp>

#include <hdf5.h>
#include <nlohmann/json.hpp>
#include <tiffio.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace reef {

namespace {

bool HostLittle()
{
  const std::uint16_t one = 1;
  return *(const std::uint8_t *)&one == 1;
}

std::string DirName(const std::string &p)
{
  auto s = p.find_last_of('/');
  return s == std::string::npos ? std::string() : p.substr(0, s + 1);
}

std::string Stem(const std::string &p)
{
  auto s = p.find_last_of('/');
  std::string b = s == std::string::npos ? p : p.substr(s + 1);
  auto d = b.find_last_of('.');
  return d == std::string::npos ? b : b.substr(0, d);
}

bool EndsWith(const std::string &s, const char *suf)
{
  size_t n = std::strlen(suf);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower((unsigned char)s[s.size() - n + i]) != suf[i]) return false;
  return true;
}

size_t DtypeBytes(const std::string &t) { return t == "uint8" ? 1 : t == "uint16" ? 2 : t == "float32" ? 4 : 0; }

// Maps float samples onto 0..65535 (two passes over the data held by the caller).
void MapFloat(const float *src, std::int64_t n, float lo, float hi, std::uint16_t *dst)
{
  const double s = hi > lo ? 65535.0 / ((double)hi - lo) : 0;
  for (std::int64_t i = 0; i < n; ++i) {
    double q = (src[i] - lo) * s;
    dst[i]   = (std::uint16_t)(q < 0 ? 0 : q > 65535 ? 65535 : q + 0.5);
  }
}

PetscErrorCode CheckDims(const std::string &file, const Index3 &d)
{
  PetscFunctionBegin;
  for (int a = 0; a < 3; ++a)
    PetscCheck(d[a] > 0 && d[a] < (1 << 20), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s: dimension %d is %lld; valid dimensions are 1 .. 1048575 voxels", file.c_str(), a, (long long)d[a]);
  PetscFunctionReturn(0);
}

PetscErrorCode ReadRaw(const std::string &header, double voxel_size, Volume *vol)
{
  Index3      dims;
  double      voxel;
  std::string dtype, order, raw;

  PetscFunctionBegin;
  PetscCall(VolumeReadHeader(header, &dims, &voxel, &dtype, &order, &raw));
  const size_t       bytes  = DtypeBytes(dtype);
  const std::int64_t nvox   = dims[0] * dims[1] * dims[2];
  const std::int64_t expect = nvox * (std::int64_t)bytes;
  struct stat        st;
  PetscCheck(stat(raw.c_str(), &st) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "%s: data file \"%s\" named by key \"data\" cannot be opened",
             header.c_str(), raw.c_str());
  PetscCheck((std::int64_t)st.st_size == expect, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: data file \"%s\" holds %lld bytes, but dims %lld x %lld x %lld of %s need exactly %lld bytes (truncated or wrong header?)", header.c_str(),
             raw.c_str(), (long long)st.st_size, (long long)dims[0], (long long)dims[1], (long long)dims[2], dtype.c_str(), (long long)expect);
  FILE *fp = std::fopen(raw.c_str(), "rb");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open %s", raw.c_str());
  vol->n      = dims;
  vol->origin = {0, 0, 0};
  vol->h      = voxel_size > 0 ? voxel_size : voxel;
  vol->dtype  = dtype;
  vol->source = header;
  vol->scale  = 1;
  vol->offset = 0;
  PetscCallCXX(vol->v.assign((size_t)nvox, 0));
  const bool   swap  = (order == "little") != HostLittle();
  const size_t chunk = (size_t)1 << 22; // samples per read
  if (dtype == "float32") {
    // Two passes: the range first, then the mapped values.
    std::vector<float> buf(chunk);
    float              lo = std::numeric_limits<float>::max(), hi = -lo;
    for (int pass = 0; pass < 2; ++pass) {
      std::fseek(fp, 0, SEEK_SET);
      for (std::int64_t done = 0; done < nvox;) {
        size_t m = (size_t)std::min<std::int64_t>((std::int64_t)chunk, nvox - done);
        PetscCheck(std::fread(buf.data(), 4, m, fp) == m, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: short read at sample %lld", raw.c_str(), (long long)done);
        if (swap)
          for (size_t i = 0; i < m; ++i) {
            std::uint32_t u;
            std::memcpy(&u, &buf[i], 4);
            u = __builtin_bswap32(u);
            std::memcpy(&buf[i], &u, 4);
          }
        if (pass == 0) {
          for (size_t i = 0; i < m; ++i) {
            PetscCheck(std::isfinite(buf[i]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: sample %lld is not a finite number", raw.c_str(),
                       (long long)(done + (std::int64_t)i));
            lo = std::min(lo, buf[i]);
            hi = std::max(hi, buf[i]);
          }
        } else MapFloat(buf.data(), (std::int64_t)m, lo, hi, vol->v.data() + done);
        done += (std::int64_t)m;
      }
    }
    vol->offset = lo;
    vol->scale  = hi > lo ? ((double)hi - lo) / 65535.0 : 1;
  } else if (dtype == "uint16") {
    PetscCheck(std::fread(vol->v.data(), 2, (size_t)nvox, fp) == (size_t)nvox, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: short read", raw.c_str());
    if (swap)
      for (auto &x : vol->v) x = __builtin_bswap16(x);
  } else {
    std::vector<std::uint8_t> buf(chunk);
    for (std::int64_t done = 0; done < nvox;) {
      size_t m = (size_t)std::min<std::int64_t>((std::int64_t)chunk, nvox - done);
      PetscCheck(std::fread(buf.data(), 1, m, fp) == m, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: short read", raw.c_str());
      for (size_t i = 0; i < m; ++i) vol->v[(size_t)done + i] = buf[i];
      done += (std::int64_t)m;
    }
  }
  std::fclose(fp);
  PetscFunctionReturn(0);
}

void TiffQuiet(const char *, const char *, va_list) {}

PetscErrorCode ReadTIFF(const std::string &path, double voxel_size, Volume *vol)
{
  PetscFunctionBegin;
  TIFFSetWarningHandler(TiffQuiet);
  TIFFSetErrorHandler(TiffQuiet);
  TIFF *tif = TIFFOpen(path.c_str(), "r");
  PetscCheck(tif, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "%s: cannot open as TIFF (missing file or not a TIFF)", path.c_str());
  std::uint32_t w = 0, hgt = 0;
  std::uint16_t bps = 0, spp = 1, fmt = SAMPLEFORMAT_UINT;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &hgt);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
  std::int64_t nz = 0;
  do ++nz;
  while (TIFFReadDirectory(tif));
  const bool ok = (bps == 8 || bps == 16) && spp == 1 && fmt == SAMPLEFORMAT_UINT;
  if (!ok) TIFFClose(tif);
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: %u bits x %u samples per pixel (format %u); valid TIFF stacks are single-sample unsigned 8- or 16-bit greyscale", path.c_str(), (unsigned)bps,
             (unsigned)spp, (unsigned)fmt);
  PetscCheck(voxel_size > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: a TIFF stack carries no voxel size; give one with -voxel_size (m)", path.c_str());
  vol->n      = {(std::int64_t)w, (std::int64_t)hgt, nz};
  vol->origin = {0, 0, 0};
  vol->h      = voxel_size;
  vol->dtype  = bps == 8 ? "uint8" : "uint16";
  vol->source = path;
  vol->scale  = 1;
  vol->offset = 0;
  PetscCall(CheckDims(path, vol->n));
  PetscCallCXX(vol->v.assign((size_t)vol->size(), 0));
  std::vector<std::uint8_t> line(TIFFScanlineSize(tif));
  TIFFSetDirectory(tif, 0);
  for (std::int64_t k = 0; k < nz; ++k) {
    if (k) TIFFReadDirectory(tif);
    std::uint32_t wk = 0, hk = 0;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &wk);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &hk);
    if (wk != w || hk != hgt) TIFFClose(tif);
    PetscCheck(wk == w && hk == hgt, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: page %lld is %u x %u, page 0 is %u x %u; all pages must match",
               path.c_str(), (long long)k, wk, hk, w, hgt);
    line.resize(TIFFScanlineSize(tif));
    for (std::uint32_t j = 0; j < hgt; ++j) {
      if (TIFFReadScanline(tif, line.data(), j, 0) < 0) {
        TIFFClose(tif);
        SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: cannot read row %u of page %lld (truncated file?)", path.c_str(), j, (long long)k);
      }
      std::uint16_t *dst = vol->v.data() + vol->idx(0, j, k);
      if (bps == 16) std::memcpy(dst, line.data(), 2 * (size_t)w);
      else
        for (std::uint32_t i = 0; i < w; ++i) dst[i] = line[i];
    }
  }
  TIFFClose(tif);
  PetscFunctionReturn(0);
}

PetscErrorCode ReadHDF5(const std::string &spec, double voxel_size, Volume *vol)
{
  std::string file = spec, dset = "/volume";
  auto        c = spec.rfind(":/");
  if (c != std::string::npos) {
    file = spec.substr(0, c);
    dset = spec.substr(c + 1);
  }
  PetscFunctionBegin;
  H5E_auto2_t func;
  void       *cdata;
  H5Eget_auto2(H5E_DEFAULT, &func, &cdata);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = f >= 0 ? H5Dopen2(f, dset.c_str(), H5P_DEFAULT) : -1;
  H5Eset_auto2(H5E_DEFAULT, func, cdata);
  PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "%s: cannot open as HDF5", file.c_str());
  if (d < 0) H5Fclose(f);
  PetscCheck(d >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: no dataset \"%s\" (write FILE.h5:/path to name another one)", file.c_str(),
             dset.c_str());
  hid_t   sp = H5Dget_space(d);
  int     nd = H5Sget_simple_extent_ndims(sp);
  hsize_t ext[3] = {0, 0, 0};
  if (nd == 3) H5Sget_simple_extent_dims(sp, ext, nullptr);
  H5Sclose(sp);
  hid_t       ty  = H5Dget_type(d);
  H5T_class_t cls = H5Tget_class(ty);
  size_t      sz  = H5Tget_size(ty);
  H5T_sign_t  sg  = cls == H5T_INTEGER ? H5Tget_sign(ty) : H5T_SGN_NONE;
  H5Tclose(ty);
  std::string dtype = cls == H5T_INTEGER && sz == 1 && sg == H5T_SGN_NONE   ? "uint8"
                      : cls == H5T_INTEGER && sz == 2 && sg == H5T_SGN_NONE ? "uint16"
                      : cls == H5T_FLOAT && sz == 4                        ? "float32"
                                                                           : "";
  if (nd != 3 || dtype.empty()) {
    H5Dclose(d);
    H5Fclose(f);
  }
  PetscCheck(nd == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%s has %d dimensions; a volume is a 3-D dataset (z, y, x)", file.c_str(), dset.c_str(), nd);
  PetscCheck(!dtype.empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%s: element type not supported; valid types are uint8, uint16, float32",
             file.c_str(), dset.c_str());
  double voxel = voxel_size;
  if (voxel <= 0 && H5Aexists(d, "voxel_size") > 0) {
    hid_t a = H5Aopen(d, "voxel_size", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_DOUBLE, &voxel);
    H5Aclose(a);
  }
  if (voxel <= 0) {
    H5Dclose(d);
    H5Fclose(f);
  }
  PetscCheck(voxel > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s:%s has no attribute voxel_size; give the voxel size with -voxel_size (m)", file.c_str(),
             dset.c_str());
  vol->n      = {(std::int64_t)ext[2], (std::int64_t)ext[1], (std::int64_t)ext[0]};
  vol->origin = {0, 0, 0};
  vol->h      = voxel;
  vol->dtype  = dtype;
  vol->source = spec;
  vol->scale  = 1;
  vol->offset = 0;
  PetscCall(CheckDims(spec, vol->n));
  PetscCallCXX(vol->v.assign((size_t)vol->size(), 0));
  herr_t err;
  if (dtype == "float32") {
    // Slab by slab, so that no full float copy is held.
    std::vector<float> buf((size_t)(vol->n[0] * vol->n[1]));
    float              lo = std::numeric_limits<float>::max(), hi = -lo;
    hid_t              fs = H5Dget_space(d);
    hsize_t            cnt[3] = {1, ext[1], ext[2]};
    hid_t              ms     = H5Screate_simple(3, cnt, nullptr);
    err                       = 0;
    for (int pass = 0; pass < 2 && err >= 0; ++pass)
      for (hsize_t k = 0; k < ext[0] && err >= 0; ++k) {
        hsize_t off[3] = {k, 0, 0};
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, off, nullptr, cnt, nullptr);
        err = H5Dread(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, buf.data());
        if (pass == 0)
          for (float x : buf) {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
          }
        else MapFloat(buf.data(), (std::int64_t)buf.size(), lo, hi, vol->v.data() + vol->idx(0, 0, (std::int64_t)k));
      }
    H5Sclose(ms);
    H5Sclose(fs);
    vol->offset = lo;
    vol->scale  = hi > lo ? ((double)hi - lo) / 65535.0 : 1;
  } else err = H5Dread(d, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, vol->v.data());
  H5Dclose(d);
  H5Fclose(f);
  PetscCheck(err >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: reading dataset %s failed", file.c_str(), dset.c_str());
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode VolumeReadHeader(const std::string &header, Index3 *dims, double *voxel, std::string *dtype, std::string *byte_order, std::string *rawpath)
{
  nlohmann::json j;
  PetscFunctionBegin;
  std::ifstream in(header);
  PetscCheck(in.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open volume header %s", header.c_str());
  try {
    in >> j;
  } catch (const std::exception &e) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s is not valid JSON (%s); a volume header is {\"dims\": [nx, ny, nz], \"voxel_size\": m, \"dtype\": ..., \"byte_order\": ..., \"data\": file}", header.c_str(), e.what());
  }
  const char *form = "{\"dims\": [nx, ny, nz], \"voxel_size\": metres, \"dtype\": \"uint8\"|\"uint16\"|\"float32\", \"byte_order\": \"little\"|\"big\", \"data\": \"file.raw\"}";
  PetscCheck(j.is_object(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: a volume header is an object %s", header.c_str(), form);
  PetscCheck(j.contains("dims") && j["dims"].is_array() && j["dims"].size() == 3, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: key \"dims\" must be an array of three positive integers; header form: %s", header.c_str(), form);
  for (int a = 0; a < 3; ++a) {
    const auto &v = j["dims"][a];
    PetscCheck(v.is_number_integer() && v.get<long long>() > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s: dims[%d] = %s; valid values are positive integers", header.c_str(), a, v.dump().c_str());
    (*dims)[a] = v.get<long long>();
  }
  PetscCall(CheckDims(header, *dims));
  PetscCheck(j.contains("voxel_size") && j["voxel_size"].is_number() && j["voxel_size"].get<double>() > 0 && j["voxel_size"].get<double>() < 1,
             PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: \"voxel_size\" = %s; valid values are a length in metres, 0 < voxel_size < 1 (e.g. 4e-05)",
             header.c_str(), j.contains("voxel_size") ? j["voxel_size"].dump().c_str() : "(missing)");
  *voxel = j["voxel_size"].get<double>();
  *dtype = j.value("dtype", std::string("(missing)"));
  PetscCheck(DtypeBytes(*dtype), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: \"dtype\" = \"%s\"; valid values are \"uint8\", \"uint16\", \"float32\"",
             header.c_str(), dtype->c_str());
  *byte_order = j.value("byte_order", std::string("little"));
  PetscCheck(*byte_order == "little" || *byte_order == "big", PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: \"byte_order\" = \"%s\"; valid values are \"little\", \"big\"", header.c_str(), byte_order->c_str());
  PetscCheck(j.contains("data") && j["data"].is_string() && !j["data"].get<std::string>().empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "%s: key \"data\" must name the raw file (x fastest)", header.c_str());
  std::string d = j["data"].get<std::string>();
  *rawpath      = d[0] == '/' ? d : DirName(header) + d;
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeRead(const std::string &path, double voxel_size, Volume *vol)
{
  PetscFunctionBegin;
  PetscCheck(!path.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "No input volume given; valid inputs are HEADER.json, FILE.tif[f], FILE.h5[:/dataset]");
  std::string base = path.substr(0, path.rfind(":/") == std::string::npos ? path.size() : path.rfind(":/"));
  if (EndsWith(path, ".json")) PetscCall(ReadRaw(path, voxel_size, vol));
  else if (EndsWith(path, ".tif") || EndsWith(path, ".tiff")) PetscCall(ReadTIFF(path, voxel_size, vol));
  else if (EndsWith(base, ".h5") || EndsWith(base, ".hdf5") || EndsWith(base, ".hdf")) PetscCall(ReadHDF5(path, voxel_size, vol));
  else SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Input \"%s\": unknown kind; valid inputs are HEADER.json (raw + header), FILE.tif or FILE.tiff, FILE.h5[:/dataset]", path.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeWriteRaw(const std::string &header, const Volume &vol, const std::string &dtype)
{
  PetscFunctionBegin;
  PetscCheck(DtypeBytes(dtype), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "dtype \"%s\"; valid values are uint8, uint16, float32", dtype.c_str());
  std::string raw  = Stem(header) + ".raw";
  std::string rawp = DirName(header) + raw;
  const std::int64_t n   = vol.size();
  const size_t       blk = (size_t)1 << 20;
  const bool         sw  = !HostLittle();
  PetscCall(WriteStreamAtomic(PETSC_COMM_SELF, rawp, [&](FILE *fp) {
    bool ok = true;
    if (dtype == "uint16" && !sw) return std::fwrite(vol.v.data(), 2, (size_t)n, fp) == (size_t)n;
    std::vector<char> buf(blk * 4);
    for (std::int64_t s = 0; s < n && ok; s += (std::int64_t)blk) {
      size_t m = (size_t)std::min<std::int64_t>((std::int64_t)blk, n - s);
      for (size_t i = 0; i < m; ++i) {
        std::uint16_t x = vol.v[(size_t)s + i];
        if (dtype == "uint8") buf[i] = (char)(x > 255 ? 255 : x);
        else if (dtype == "uint16") {
          x = sw ? __builtin_bswap16(x) : x;
          std::memcpy(&buf[2 * i], &x, 2);
        } else {
          float         g = (float)(vol.offset + vol.scale * x);
          std::uint32_t u;
          std::memcpy(&u, &g, 4);
          if (sw) u = __builtin_bswap32(u);
          std::memcpy(&buf[4 * i], &u, 4);
        }
      }
      ok = std::fwrite(buf.data(), DtypeBytes(dtype), m, fp) == m;
    }
    return ok;
  }));
  nlohmann::json j;
  j["dims"]       = {vol.n[0], vol.n[1], vol.n[2]};
  j["voxel_size"] = vol.h;
  j["dtype"]      = dtype;
  j["byte_order"] = "little";
  j["data"]       = raw;
  PetscCall(WriteFileAtomic(PETSC_COMM_SELF, header, j.dump(1) + "\n"));
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeWriteTIFF(const std::string &path, const Volume &vol)
{
  PetscFunctionBegin;
  TIFF *tif = TIFFOpen(path.c_str(), vol.size() * 2 > ((std::int64_t)1 << 31) ? "w8" : "w");
  PetscCheck(tif, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write TIFF %s", path.c_str());
  for (std::int64_t k = 0; k < vol.n[2]; ++k) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, (std::uint32_t)vol.n[0]);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, (std::uint32_t)vol.n[1]);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, (std::uint32_t)vol.n[1]);
    TIFFSetField(tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
    TIFFSetField(tif, TIFFTAG_PAGENUMBER, (std::uint16_t)k, (std::uint16_t)vol.n[2]);
    for (std::int64_t j = 0; j < vol.n[1]; ++j)
      if (TIFFWriteScanline(tif, (void *)(vol.v.data() + vol.idx(0, j, k)), (std::uint32_t)j, 0) < 0) {
        TIFFClose(tif);
        SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing %s failed at page %lld", path.c_str(), (long long)k);
      }
    TIFFWriteDirectory(tif);
  }
  TIFFClose(tif);
  PetscFunctionReturn(0);
}

PetscErrorCode VolumeWriteHDF5(const std::string &path, const std::string &dataset, const Volume &vol)
{
  PetscFunctionBegin;
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(f >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot create HDF5 file %s", path.c_str());
  hsize_t ext[3] = {(hsize_t)vol.n[2], (hsize_t)vol.n[1], (hsize_t)vol.n[0]};
  hid_t   sp     = H5Screate_simple(3, ext, nullptr);
  hid_t   lcpl   = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t  d   = H5Dcreate2(f, dataset.c_str(), H5T_STD_U16LE, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  herr_t err = d >= 0 ? H5Dwrite(d, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, vol.v.data()) : -1;
  if (d >= 0) {
    hid_t as = H5Screate(H5S_SCALAR);
    hid_t a  = H5Acreate2(d, "voxel_size", H5T_NATIVE_DOUBLE, as, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &vol.h);
    H5Aclose(a);
    H5Sclose(as);
    H5Dclose(d);
  }
  H5Pclose(lcpl);
  H5Sclose(sp);
  H5Fclose(f);
  PetscCheck(err >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Writing dataset %s to %s failed", dataset.c_str(), path.c_str());
  PetscFunctionReturn(0);
}

} // namespace reef
