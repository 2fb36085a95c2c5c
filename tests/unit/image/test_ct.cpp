// Volume I/O, filters, labelling, distance transform and the whole CT pipeline
// on a synthetic coral-sand volume whose truth is exact.
#include <gtest/gtest.h>
#include <reef/ctpipeline.hpp>
#include <reef/ctsynth.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sys/stat.h>

using namespace reef;

namespace {

std::string Tmp(const std::string &name)
{
  static std::string dir;
  if (dir.empty()) {
    char t[] = "/tmp/reef_ct_XXXXXX";
    dir      = mkdtemp(t);
  }
  return dir + "/" + name;
}

// Captures the first message of a PETSc error instead of printing it.
struct Captured {
  std::string msg;
};
PetscErrorCode Capture(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  auto *c = (Captured *)ctx;
  if (p == PETSC_ERROR_INITIAL && mess) c->msg = mess;
  return n;
}

template <class F>
std::string ErrorOf(F f)
{
  Captured c;
  PetscPushErrorHandler(Capture, &c);
  PetscErrorCode ierr = f();
  PetscPopErrorHandler();
  return ierr ? (c.msg.empty() ? std::string("(error without message)") : c.msg) : std::string();
}

Volume Ramp(std::int64_t nx, std::int64_t ny, std::int64_t nz)
{
  Volume v;
  v.resize({nx, ny, nz}, 0);
  v.h = 5e-5;
  for (std::int64_t i = 0; i < v.size(); ++i) v.v[(size_t)i] = (std::uint16_t)((i * 7919) % 65536);
  return v;
}

void WriteText(const std::string &p, const std::string &t) { std::ofstream(p) << t; }

} // namespace

TEST(VolumeIO, RawTiffHdf5RoundTrip)
{
  Volume a = Ramp(13, 7, 5);
  ASSERT_EQ(VolumeWriteRaw(Tmp("a.json"), a, "uint16"), 0);
  ASSERT_EQ(VolumeWriteTIFF(Tmp("a.tif"), a), 0);
  ASSERT_EQ(VolumeWriteHDF5(Tmp("a.h5"), "/scan/volume", a), 0);
  for (const std::string &p : {Tmp("a.json"), Tmp("a.tif"), Tmp("a.h5:/scan/volume")}) {
    Volume b;
    ASSERT_EQ(VolumeRead(p, p.find(".tif") != std::string::npos ? a.h : 0, &b), 0) << p;
    EXPECT_EQ(b.n, a.n) << p;
    EXPECT_DOUBLE_EQ(b.h, a.h) << p;
    EXPECT_EQ(b.v, a.v) << p;
  }
}

TEST(VolumeIO, BigEndianFloatAndUint8)
{
  // float32 big-endian: values map linearly onto 0..65535 and back through scale/offset.
  const int          n = 4 * 3 * 2;
  std::vector<float> f(n);
  for (int i = 0; i < n; ++i) f[i] = -1.5f + 0.25f * i;
  {
    std::ofstream o(Tmp("f.raw"), std::ios::binary);
    for (float x : f) {
      std::uint32_t u;
      std::memcpy(&u, &x, 4);
      u = __builtin_bswap32(u);
      o.write((const char *)&u, 4);
    }
  }
  WriteText(Tmp("f.json"), R"({"dims": [4, 3, 2], "voxel_size": 4e-05, "dtype": "float32", "byte_order": "big", "data": "f.raw"})");
  Volume v;
  ASSERT_EQ(VolumeRead(Tmp("f.json"), 0, &v), 0);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(v.offset + v.scale * v.v[i], f[i], 0.5 * v.scale);
  {
    std::ofstream o(Tmp("u8.raw"), std::ios::binary);
    for (int i = 0; i < n; ++i) o.put((char)(i * 10));
  }
  WriteText(Tmp("u8.json"), R"({"dims": [4, 3, 2], "voxel_size": 4e-05, "dtype": "uint8", "data": "u8.raw"})");
  ASSERT_EQ(VolumeRead(Tmp("u8.json"), 0, &v), 0);
  for (int i = 0; i < n; ++i) EXPECT_EQ(v.v[i], i * 10);
}

TEST(VolumeIO, BadInputsGiveClearErrors)
{
  Volume v;
  WriteText(Tmp("bad1.json"), R"({"dims": [4, 3], "voxel_size": 4e-05, "dtype": "uint16", "data": "x.raw"})");
  std::string e = ErrorOf([&] { return VolumeRead(Tmp("bad1.json"), 0, &v); });
  EXPECT_NE(e.find("bad1.json"), std::string::npos) << e;
  EXPECT_NE(e.find("dims"), std::string::npos) << e;
  WriteText(Tmp("bad2.json"), R"({"dims": [4, 3, 2], "voxel_size": 4e-05, "dtype": "int16", "data": "x.raw"})");
  e = ErrorOf([&] { return VolumeRead(Tmp("bad2.json"), 0, &v); });
  EXPECT_NE(e.find("int16"), std::string::npos) << e;
  EXPECT_NE(e.find("uint8"), std::string::npos) << e; // names the valid values
  WriteText(Tmp("bad3.json"), "{not json");
  e = ErrorOf([&] { return VolumeRead(Tmp("bad3.json"), 0, &v); });
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  // Truncated data: 47 of 48 bytes.
  {
    std::ofstream o(Tmp("t.raw"), std::ios::binary);
    o << std::string(47, 'x');
  }
  WriteText(Tmp("t.json"), R"({"dims": [4, 3, 2], "voxel_size": 4e-05, "dtype": "uint16", "byte_order": "little", "data": "t.raw"})");
  e = ErrorOf([&] { return VolumeRead(Tmp("t.json"), 0, &v); });
  EXPECT_NE(e.find("47 bytes"), std::string::npos) << e;
  EXPECT_NE(e.find("48 bytes"), std::string::npos) << e;
  e = ErrorOf([&] { return VolumeRead(Tmp("missing.tif"), 1e-5, &v); });
  EXPECT_NE(e.find("missing.tif"), std::string::npos) << e;
  e = ErrorOf([&] { return VolumeRead(Tmp("x.vol"), 0, &v); });
  EXPECT_NE(e.find("valid inputs"), std::string::npos) << e;
  // Empty (constant) volume and a threshold that leaves nothing.
  PipelineOptions     o;
  PipelineStats       st;
  std::vector<ParticleResult> res;
  Volume              c;
  c.resize({8, 8, 8}, 1234);
  c.h = 4e-5;
  e   = ErrorOf([&] { return PipelineRunVolume(o, &c, &res, &st); });
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  Volume r = Ramp(16, 16, 16);
  o.threshold_set = true;
  o.threshold     = 70000;
  e               = ErrorOf([&] { return PipelineRunVolume(o, &r, &res, &st); });
  EXPECT_NE(e.find("-ct_threshold 70000"), std::string::npos) << e;
  EXPECT_NE(e.find("valid thresholds"), std::string::npos) << e;
}

TEST(Filters, OtsuSplitsTwoLevelsAndWienerRemovesNoise)
{
  // Two flat halves with Gaussian noise: Otsu's threshold lies between the levels, and the
  // Wiener filter lowers the noise variance in flat regions by about the window size.
  Volume v;
  v.resize({32, 32, 32}, 0);
  v.h = 1e-4;
  std::mt19937                     g(5);
  std::normal_distribution<double> nd(0, 800);
  for (std::int64_t k = 0; k < 32; ++k)
    for (std::int64_t j = 0; j < 32; ++j)
      for (std::int64_t i = 0; i < 32; ++i) v.v[(size_t)v.idx(i, j, k)] = (std::uint16_t)((i < 16 ? 10000 : 30000) + nd(g));
  double t;
  ASSERT_EQ(VolumeOtsu(v, &t), 0);
  EXPECT_GT(t, 10000 + 4 * 800);
  EXPECT_LT(t, 30000 - 4 * 800);
  double nu;
  ASSERT_EQ(VolumeWiener(&v, 1, -1, &nu), 0);
  double s2 = 0;
  int    c  = 0;
  for (std::int64_t k = 4; k < 28; ++k)
    for (std::int64_t j = 4; j < 28; ++j)
      for (std::int64_t i = 2; i < 12; ++i, ++c) s2 += std::pow(v.v[(size_t)v.idx(i, j, k)] - 10000.0, 2);
  EXPECT_LT(std::sqrt(s2 / c), 800 / 2.0);
  ASSERT_EQ(VolumeMedian(&v, 1, false), 0);
  ASSERT_EQ(VolumeMedian(&v, 1, true), 0);
  EXPECT_NEAR(v.v[(size_t)v.idx(8, 16, 16)], 10000, 400);
  EXPECT_NEAR(v.v[(size_t)v.idx(24, 16, 16)], 30000, 400);
}

TEST(Filters, SampleThresholdIgnoresAirRoundTheContainer)
{
  // A solid ball in a gel-filled cylinder that covers a tenth of the field of view, air round it:
  // the whole-volume midpoint takes its lower mode from the air; the sample threshold lands
  // half-way between gel and solid, as on a scan cropped to the container. With the smaller ball
  // Otsu's whole-volume split separates air from the rest, and the region is taken a second time.
  const double air = 0.08 * 65535, gel = 0.22 * 65535, solid = 0.80 * 65535, ideal = 0.5 * (gel + solid);
  for (double rball : {10.0, 5.0}) {
    Volume v;
    v.resize({96, 96, 40}, 0);
    v.h = 1e-4;
    std::mt19937                     g(7);
    std::normal_distribution<double> nd(0, 0.02 * 65535);
    for (std::int64_t k = 0; k < 40; ++k)
      for (std::int64_t j = 0; j < 96; ++j)
        for (std::int64_t i = 0; i < 96; ++i) {
          const double x = i - 47.5, y = j - 47.5, z = k - 19.5, rc = std::hypot(x, y), rs = std::sqrt(x * x + y * y + z * z);
          const double base = rc < 17 ? gel : air;
          v.v[(size_t)v.idx(i, j, k)] = (std::uint16_t)std::clamp((rs < rball ? solid : base) + nd(g), 0.0, 65535.0);
        }
    double tmid, totsu, tsample, tcoarse;
    ASSERT_EQ(VolumeOtsu(v, &totsu), 0);
    ASSERT_EQ(VolumeMidpointThreshold(v, totsu, &tmid), 0);
    ASSERT_EQ(VolumeSampleThreshold(v, 4, &tsample, &tcoarse), 0);
    std::printf("air-dominated field, ball radius %g: otsu %.0f midpoint %.0f sample %.0f, ideal %.0f\n", rball, totsu, tmid, tsample, ideal);
    EXPECT_NEAR(tsample, ideal, 0.01 * 65535);
    EXPECT_GT(std::fabs(tmid - ideal), 0.03 * 65535); // what the sample threshold avoids
  }
}

TEST(Label, ConnectivityAndBoxes)
{
  // Two 3^3 cubes that touch at one corner: one component with 26-connectivity, two with 6.
  Mask m;
  m.resize({10, 10, 10}, 0);
  for (int k = 1; k < 4; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 1; i < 4; ++i) {
        m.v[(size_t)m.idx(i, j, k)]         = 1;
        m.v[(size_t)m.idx(i + 3, j + 3, k + 3)] = 1;
      }
  Labels                 L;
  std::vector<Component> c;
  ASSERT_EQ(LabelComponents(m, 26, &L, &c), 0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].voxels, 54);
  EXPECT_EQ(c[0].lo, (Index3{1, 1, 1}));
  EXPECT_EQ(c[0].hi, (Index3{6, 6, 6}));
  ASSERT_EQ(LabelComponents(m, 6, &L, &c), 0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].voxels, 27);
  // A U shape whose arms meet late in raster order still ends as one label.
  Mask u;
  u.resize({7, 5, 1}, 0);
  for (int j = 0; j < 5; ++j) u.v[(size_t)u.idx(0, j, 0)] = u.v[(size_t)u.idx(6, j, 0)] = 1;
  for (int i = 0; i < 7; ++i) u.v[(size_t)u.idx(i, 4, 0)] = 1;
  ASSERT_EQ(LabelComponents(u, 6, &L, &c), 0);
  EXPECT_EQ(c.size(), 1u);
}

TEST(EDT, ExactAgainstBruteForce)
{
  Mask m;
  m.resize({11, 9, 7}, 1);
  std::mt19937 g(3);
  for (auto &x : m.v) x = (g() % 17) ? 1 : 0;
  std::vector<float> d2;
  ASSERT_EQ(SquaredEDT(m, 0, &d2), 0);
  for (std::int64_t k = 0; k < 7; ++k)
    for (std::int64_t j = 0; j < 9; ++j)
      for (std::int64_t i = 0; i < 11; ++i) {
        double best = 1e30;
        for (std::int64_t c = 0; c < 7; ++c)
          for (std::int64_t b = 0; b < 9; ++b)
            for (std::int64_t a = 0; a < 11; ++a)
              if (!m.v[(size_t)m.idx(a, b, c)]) best = std::min(best, (double)((a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k)));
        ASSERT_EQ(d2[(size_t)m.idx(i, j, k)], (float)best) << i << " " << j << " " << k;
      }
  // Closing by a ball of radius 3 fills a spherical cavity of radius 2 sealed by a
  // 1-voxel wall; hole filling alone fills the same cavity when it is closed.
  Mask s;
  s.resize({24, 24, 24}, 0);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) {
        const double r2 = (i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) + (k - 11.5) * (k - 11.5);
        s.v[(size_t)s.idx(i, j, k)] = r2 <= 81 && r2 > 9;
      }
  Mask f = s;
  ASSERT_EQ(MaskFillHoles(&f), 0);
  std::int64_t n0 = 0, n1 = 0;
  for (auto x : s.v) n0 += x;
  for (auto x : f.v) n1 += x;
  std::int64_t ball = 0;
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) ball += (i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) + (k - 11.5) * (k - 11.5) <= 81;
  EXPECT_LT(n0, ball);
  EXPECT_EQ(n1, ball);
}

// The acceptance run: a lump-like and a stick-like particle at 40 um.
class SyntheticCT : public ::testing::Test {
protected:
  static void SetUpTestSuite()
  {
    SynthOptions o;
    o.nlump = 1;
    o.nstick = 1;
    o.voxel  = 40e-6;
    o.dmin = o.dmax = 7e-3;
    o.seed          = 11;
    o.gap           = 0.6e-3;
    o.wall          = 0.6e-3;
    ASSERT_EQ(SynthGenerate(o, &grey, nullptr, &truth), 0);
    voxel = o.voxel;
  }
  static const SynthParticle *Match(const ParticleResult &r)
  {
    const SynthParticle *best = nullptr;
    double               bd   = 1e300;
    for (const auto &t : truth) {
      double d = 0;
      for (int a = 0; a < 3; ++a) d += std::pow(t.centroid[a] - r.m.centroid[a], 2);
      if (d < bd) {
        bd   = d;
        best = &t;
      }
    }
    return std::sqrt(bd) < 0.5e-3 ? best : nullptr; // centroids agree within half a millimetre
  }
  static Volume                     grey;
  static std::vector<SynthParticle> truth;
  static double                     voxel;
};
Volume                     SyntheticCT::grey;
std::vector<SynthParticle> SyntheticCT::truth;
double                     SyntheticCT::voxel;

TEST_F(SyntheticCT, VolumesPorosityAndDescriptors)
{
  const double NOISE2 = 0.07; // the second noise level (fraction of full scale)
  ASSERT_EQ(truth.size(), 2u);
  PipelineOptions o; // the default stages: Wiener, no median, sample threshold
  o.porosity_curve   = {1, 2, 5, 10};
  o.ls_spacing       = {2e-4};
  Volume                      v = grey;
  std::vector<ParticleResult> res;
  PipelineStats               st;
  ASSERT_EQ(PipelineRunVolume(o, &v, &res, &st), 0);
  std::printf("%lld x %lld x %lld voxels, noise 0.04, default stages, threshold %.0f, stages %s\n", (long long)grey.n[0], (long long)grey.n[1],
              (long long)grey.n[2], st.threshold, st.timing.dump().c_str());
  ASSERT_EQ(res.size(), truth.size()); // exactly the particles that were placed
  std::vector<int> seen(truth.size(), 0);
  for (const auto &r : res) {
    const SynthParticle *t = Match(r);
    ASSERT_TRUE(t) << "particle " << r.label << " matches no placed particle";
    seen[t->label - 1]++;
    std::printf("%s: solid %+.4f apparent %+.4f porosity %.4f (truth %.4f) a_yx %.3f a_zx %.3f S %.3f R %.3f\n", t->type.c_str(),
                r.m.solid_volume / t->solid_volume - 1, r.m.apparent_volume / t->apparent_volume - 1, r.m.porosity, t->porosity, r.m.a_yx, r.m.a_zx,
                r.m.sphericity, r.m.roundness);
    EXPECT_NEAR(r.m.solid_volume / t->solid_volume, 1, 0.02);
    EXPECT_NEAR(r.m.apparent_volume / t->apparent_volume, 1, 0.02);
    EXPECT_NEAR(r.m.porosity, t->porosity, 0.02);
    if (t->type == "lump") {
      EXPECT_TRUE(r.m.a_yx >= 0.5 && r.m.a_yx <= 1.0) << r.m.a_yx;
      EXPECT_TRUE(r.m.a_zx >= 0.4 && r.m.a_zx <= 0.8) << r.m.a_zx;
      EXPECT_TRUE(r.m.sphericity >= 0.8 && r.m.sphericity <= 0.95) << r.m.sphericity;
      EXPECT_TRUE(r.m.roundness >= 0.55 && r.m.roundness <= 0.8) << r.m.roundness;
    } else {
      EXPECT_TRUE(r.m.a_yx >= 0.2 && r.m.a_yx <= 0.5) << r.m.a_yx;
      EXPECT_TRUE(r.m.a_zx >= 0.2 && r.m.a_zx <= 0.5) << r.m.a_zx;
      EXPECT_TRUE(r.m.sphericity >= 0.7 && r.m.sphericity <= 0.85) << r.m.sphericity;
      EXPECT_TRUE(r.m.roundness >= 0.45 && r.m.roundness <= 0.75) << r.m.roundness;
    }
    // Porosity falls as the LS resolution coarsens (paper Fig. 12), 40 -> 400 um.
    ASSERT_EQ(r.porosity_curve.size(), 4u);
    EXPECT_NEAR(r.porosity_curve[0][2], r.m.porosity, 1e-12);
    EXPECT_LT(r.porosity_curve[3][2], r.porosity_curve[0][2] - 0.01);
    EXPECT_LE(r.porosity_curve[2][2], r.porosity_curve[1][2] + 0.005);
    // Pore bodies are counted mostly between 40 and 240 um.
    std::int64_t in = 0, all = 0;
    for (size_t b = 0; b < r.m.pore_bodies.size(); ++b) {
      const double d = (b + 1) * voxel; // bin b holds thickness b + 1 voxels
      all += r.m.pore_bodies[b];
      if (d >= 40e-6 - 1e-9 && d <= 240e-6 + 1e-9) in += r.m.pore_bodies[b];
    }
    EXPECT_GT(in, all / 2);
  }
  for (int s : seen) EXPECT_EQ(s, 1);

  // The same scan with more noise (sigma 0.04 -> NOISE2 of full scale, added after the blur as the
  // generator does), default stages, scheme "filled": the same targets hold (one test, so the scan is made once).
  {
    const double sadd = 65535 * std::sqrt(NOISE2 * NOISE2 - 0.04 * 0.04);
    Volume       w    = grey;
    std::mt19937 g(17);
    std::normal_distribution<double> nd(0, sadd);
    for (auto &x : w.v) x = (std::uint16_t)std::clamp(x + nd(g) + 0.5, 0.0, 65535.0);
    PipelineOptions d;
    d.scheme         = "filled";
    d.morph          = false;
    d.porosity_curve = {};
    d.ls_spacing     = {};
    std::vector<ParticleResult> res2;
    PipelineStats               st2;
    ASSERT_EQ(PipelineRunVolume(d, &w, &res2, &st2), 0);
    ASSERT_EQ(res2.size(), truth.size());
    std::vector<int> seen2(truth.size(), 0);
    for (const auto &r : res2) {
      const SynthParticle *t = Match(r);
      ASSERT_TRUE(t);
      seen2[t->label - 1]++;
      std::printf("noise %.2f, default stages, threshold %.0f, %s: solid %+.4f apparent %+.4f porosity %.4f (truth %.4f)\n", NOISE2, st2.threshold,
                  t->type.c_str(), r.m.solid_volume / t->solid_volume - 1, r.m.apparent_volume / t->apparent_volume - 1, r.m.porosity, t->porosity);
      EXPECT_NEAR(r.m.solid_volume / t->solid_volume, 1, 0.02);
      EXPECT_NEAR(r.m.apparent_volume / t->apparent_volume, 1, 0.02);
      EXPECT_NEAR(r.m.porosity, t->porosity, 0.02);
      EXPECT_EQ(r.voxels, r.m.apparent_voxels);
    }
    for (int s : seen2) EXPECT_EQ(s, 1);
  }
}
