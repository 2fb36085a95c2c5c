// Rolling resistance and faces under shear with every law's defaults, against
// rigid-body closed forms (docs/contact.md "Rolling resistance", "Friction").
//
// A sphere of radius R set down sliding at v0 (no spin) on a floor, friction mu,
// rolling resistance mu_r (a couple mu_r R F_n against the rolling):
//   slip:    dv/dt = -mu g, dw/dt = 5/2 (mu - mu_r) g / R, until v = w R at
//            t1 = v0 / (g (mu + 5/2 (mu - mu_r))), v1 = v0 - mu g t1;
//   rolling: dv/dt = -5/7 mu_r g, so it stops after t2 = v1 / (5/7 mu_r g),
//            having covered x1 + x2 = v0 t1 - mu g t1^2 / 2 + v1^2 / (2 5/7 mu_r g).
#include "single.hpp"

#include <gtest/gtest.h>
#include "options_guard.hpp"

#include <cstring>

using namespace reeftest;

namespace {

const double g = 9.81;

Opts Law(const char *type, double mu, const Opts &rolling)
{
  Opts o = {{"-contact_type", type}, {"-contact_mu", std::to_string(mu)}};
  if (!std::strcmp(type, "hertz")) o.insert(o.end(), {{"-contact_E", "5e7"}, {"-contact_nu", "0.3"}, {"-contact_damping_ratio", "0.3"}});
  else o.insert(o.end(), {{"-contact_kn", "2e5"}, {"-contact_kt", "1e5"}, {"-contact_damping_ratio", "0.3"}});
  o.insert(o.end(), rolling.begin(), rolling.end());
  return o;
}
Opts RollOpts(const char *type, const char *mu_r)
{
  Opts o = {{"-contact_rolling_type", type}, {"-contact_rolling_mu", mu_r}};
  if (!std::strcmp(type, "epsd")) o.push_back({"-contact_rolling_damping", "0.3"});
  return o;
}

const double R = 0.004;
Opts SphereShape() { return {{"-shape_type", "sphere"}, {"-shape_sphere_radius", "0.004"}}; }
Opts LSSphere() { return {{"-shape_type", "ls"}, {"-shape_ls_from", "sphere"}, {"-shape_ls_radius", "0.004"}, {"-shape_ls_nodes", "1000"}}; }
Opts SHSphere() { return {{"-shape_type", "sh"}, {"-shape_sh_from", "sphere"}, {"-shape_sh_radius", "0.004"}, {"-shape_sh_nodes", "1000"}}; }
Opts Cube() { return {{"-shape_type", "ls"}, {"-shape_ls_from", "box"}, {"-shape_ls_axes", "0.0045,0.0045,0.0045"}, {"-shape_ls_nodes", "2000"}}; }

// Gravity tilted by atan(tan_theta) about y: the floor is an incline falling along +x.
void Tilt(Single &s, double tan_theta)
{
  const double c = 1 / std::sqrt(1 + tan_theta * tan_theta);
  s.gravity[0] = g * tan_theta * c, s.gravity[1] = 0, s.gravity[2] = -g * c;
}

// The launch above: the speed it rolls at (the contact point's speed below 1e-2 v0), the stop
// (v below 1e-3 v0) and the distance covered, against the closed form. epsd with its dashpot
// (eta_r 0.3): an undamped rolling spring keeps rocking about the rest position.
void SlipRollStop(const Opts &shape, const char *law, const char *type, double mu, double mu_r, double v0)
{
  const double t1 = v0 / (g * (mu + 2.5 * (mu - mu_r))), v1 = v0 - mu * g * t1, ar = 5.0 / 7.0 * mu_r * g;
  const double t_stop = t1 + v1 / ar, x_stop = v0 * t1 - 0.5 * mu * g * t1 * t1 + v1 * v1 / (2 * ar);
  char         mur[32];
  snprintf(mur, sizeof mur, "%g", mu_r);
  Single s;
  s.shape = shape, s.law = Law(law, mu, RollOpts(type, mur)), s.gap = 0, s.t_final = 1.15 * t_stop, s.v[0] = v0;
  if (!std::strcmp(law, "hertz")) s.dt = 5e-6;
  std::vector<Sample> o;
  ASSERT_EQ(RunSingle(s, 20, o), 0);
  double ts = -1, tr = -1, xs = 0, vr = 0;
  for (auto &x : o) {
    // slip ends where the contact point stops: v = w (R - delta), the lever the centroid's height
    if (tr < 0 && x.t > 0.2 * t1 && std::fabs(x.v[0] - x.w[1] * x.x[2]) < 1e-2 * v0) tr = x.t, vr = x.v[0];
    if (ts < 0 && x.t > t1 && std::fabs(x.v[0]) < 1e-3 * v0) ts = x.t, xs = x.x[0] - o[0].x[0];
  }
  printf("%s, %s, mu_r %g %s: rolls from t %.5g s at %.5g m/s (closed form %.5g s, %.5g m/s), stops at t %.5g s after %.5g m (%.5g s, %.5g m)\n", shape[0].second.c_str(), law, mu_r, type,
         tr, vr, t1, v1, ts, xs, t_stop, x_stop);
  ASSERT_GT(ts, 0) << "the sphere did not stop";
  // (the time it starts rolling is not checked: the contact point's speed passes through zero
  // linearly, and the normal settling of the first milliseconds moves the instant it falls below
  // a threshold; the speed it rolls at, v1, fixes the slip phase)
  EXPECT_NEAR(vr, v1, 0.03 * v1);
  EXPECT_NEAR(ts, t_stop, 0.03 * t_stop);
  EXPECT_NEAR(xs, x_stop, 0.03 * x_stop);
  const Sample &e = o.back(); // and it stays stopped: no chatter of the couple at rest
  EXPECT_LT(std::hypot(e.v[0], e.v[1], e.v[2]), 1e-3 * v0);
  EXPECT_LT(std::fabs(e.w[1]) * R, 1e-3 * v0);
  EXPECT_LT(std::fabs(e.w[0]) * R + std::fabs(e.w[2]) * R, 1e-3 * v0); // nor turned aside
}

} // namespace

class Rolling : public ::testing::Test {
protected:
  reef::test::OptionsGuard opts_; // each test in a database of its own
  void SetUp() override { ASSERT_EQ(reef::ReefInitializePackage(), 0); }
};

TEST_F(Rolling, SphereShapeSlipsRollsAndStopsConstant)
{
  for (const char *law : {"linear", "hertz", "feng"}) SlipRollStop(SphereShape(), law, "constant", 0.5, 0.05, 0.3);
}
TEST_F(Rolling, SphereShapeSlipsRollsAndStopsEpsd)
{
  for (const char *law : {"linear", "hertz", "feng"}) SlipRollStop(SphereShape(), law, "epsd", 0.5, 0.05, 0.3);
}
TEST_F(Rolling, LevelSetSphereSlipsRollsAndStops)
{
  for (const char *law : {"linear", "hertz", "feng"}) SlipRollStop(LSSphere(), law, "constant", 0.5, 0.05, 0.3);
}
TEST_F(Rolling, SHSphereSlipsRollsAndStops)
{
  for (const char *law : {"linear", "hertz", "feng"}) SlipRollStop(SHSphere(), law, "constant", 0.5, 0.05, 0.3);
}
TEST_F(Rolling, OtherResistanceAndFriction) { SlipRollStop(SphereShape(), "linear", "constant", 0.3, 0.15, 0.5); }

// epsd holds a sphere at rest on a slope below its rolling limit: the couple mu_r R m g cos
// theta balances the friction's m g sin theta R where tan theta < mu_r (a constant couple
// cannot: it vanishes with the rolling). Above it the sphere rolls down.
TEST_F(Rolling, EpsdHoldsASphereOnASlopeBelowTheRollingLimit)
{
  for (const char *law : {"linear", "feng"}) {
    for (const double tt : {0.5, 2.0}) { // tan theta = tt mu_r
      Single s;
      s.shape = SphereShape(), s.law = Law(law, 0.5, RollOpts("epsd", "0.1")), s.gap = 0, s.t_final = 0.3;
      Tilt(s, tt * 0.1);
      std::vector<Sample> o;
      ASSERT_EQ(RunSingle(s, 1000, o), 0);
      const double moved = o.back().x[0] - o[o.size() / 3].x[0];
      printf("%s, tan theta = %g mu_r: moved %.3g m from 0.1 to 0.3 s\n", law, tt, moved);
      if (tt < 1) EXPECT_LT(std::fabs(moved), 1e-6);
      else EXPECT_GT(moved, 1e-3);
    }
  }
}

// An LS cube on an incline, each law with its defaults: below the friction angle (tan theta
// 0.8 mu) it stays within 50 um over 0.2 s; above it (1.5 mu) it slides at g (sin - mu cos).
TEST_F(Rolling, LevelSetCubeOnAnInclineWithEveryLawsDefaults)
{
  for (const char *law : {"feng", "linear", "hertz"}) {
    const double mu = 0.5;
    Single       s;
    s.shape = Cube(), s.law = Law(law, mu, {}), s.gap = 0, s.t_final = 0.2;
    Tilt(s, 0.8 * mu);
    std::vector<Sample> o;
    ASSERT_EQ(RunSingle(s, 1000, o), 0);
    const double moved = std::fabs(o.back().x[0] - o[0].x[0]);
    printf("%s: at tan theta = 0.8 mu the cube moves %.3g m in 0.2 s\n", law, moved);
    EXPECT_LT(moved, 50e-6);
    const double tt = 1.5 * mu, st = tt / std::sqrt(1 + tt * tt), ct = 1 / std::sqrt(1 + tt * tt), a_exact = g * (st - mu * ct);
    Single       q;
    q.shape = Cube(), q.law = Law(law, mu, {}), q.gap = 0, q.t_final = 0.2;
    Tilt(q, tt);
    ASSERT_EQ(RunSingle(q, 1000, o), 0);
    double st_ = 0, sv = 0, stt = 0, stv = 0, n = 0;
    for (auto &x : o)
      if (x.t >= 0.05 - 1e-9) st_ += x.t, sv += x.v[0], stt += x.t * x.t, stv += x.t * x.v[0], n += 1;
    const double a = (n * stv - st_ * sv) / (n * stt - st_ * st_);
    printf("%s: at tan theta = 1.5 mu it slides at %.5g m/s^2, g (sin - mu cos) = %.5g\n", law, a, a_exact);
    EXPECT_NEAR(a, a_exact, 0.05 * a_exact);
  }
}
