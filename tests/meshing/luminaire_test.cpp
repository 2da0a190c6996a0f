// IES LM-63 and EULUMDAT readers (meshing/luminaire.h), the luminaire's frame in a scene
// ([[luminaire]]: aim, rotate_deg, tilt_deg) and the photometric [[light]] keys (lumens,
// candela). Expected values are worked out by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "meshing_test_util.h"
#include "rad/core/photometry.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

using test::expect_input_error;
using test::ScratchDir;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
const fs::path kLuminaires = fs::path(RAD_SOURCE_DIR) / "data" / "luminaires";

// A type C file with 3 horizontal angles (0, 90, 180: bilateral symmetry about C0-C180),
// 3 vertical ones (0, 45, 90), candela multiplier 2 and ballast factor 0.9: each value
// read is x 1.8.
std::string ies_bilateral(const std::string& format = "IESNA:LM-63-2002", const std::string& blpf = "1.0") {
  return format +
         "\n[TEST] unit test\n[LUMINAIRE] hand table\nTILT=NONE\n"
         "1 1000 2.0 3 3 1 2 0.1 0.1 0\n"
         "0.9 " + blpf + " 20\n"
         "0 45 90\n"
         "0 90 180\n"
         "100 80 20\n"
         "50 40 10\n"
         "30 20 0\n";
}

TEST(Ies, PublishedAnglesExactlyAndInterpolatedByHand) {
  const IntensityDistribution d = parse_ies(ies_bilateral(), "hand.ies");
  EXPECT_EQ(d.format, "IES LM-63-2002");
  EXPECT_EQ(d.name, "hand table");
  EXPECT_DOUBLE_EQ(d.lamp_lumens, 1000);
  // Symmetry expanded: 0, 90, 180 and the mirrored 270, plus 360 = 0.
  ASSERT_EQ(d.c_deg, (std::vector<double>{0, 90, 180, 270, 360}));
  // Published angles: the file's value x 1.8 exactly (one multiplication each).
  EXPECT_DOUBLE_EQ(intensity_cd(d, 0, 0), 100 * 2.0 * 0.9);
  EXPECT_DOUBLE_EQ(intensity_cd(d, 90, 45), 40 * 2.0 * 0.9);
  EXPECT_EQ(intensity_cd(d, 180, 90), 0.0);
  // Mirrored: I(270) = I(90), I(360 - C) = I(C).
  EXPECT_DOUBLE_EQ(intensity_cd(d, 270, 45), 40 * 2.0 * 0.9);
  // C = 200 is C = 160: between C90 (40) and C180 (20), t = 70/90: 40 - 20 x 7/9.
  EXPECT_NEAR(intensity_cd(d, 200, 45), (40 - 20.0 * 7 / 9) * 1.8, 1e-12);
  // (C45, gamma 22.5): C0 gives (100 + 80)/2 = 90, C90 (50 + 40)/2 = 45, halfway 67.5.
  EXPECT_NEAR(intensity_cd(d, 45, 22.5), 67.5 * 1.8, 1e-12);
  // C taken modulo 360; beyond the published gamma range: 0.
  EXPECT_NEAR(intensity_cd(d, 45 + 720, 22.5), 67.5 * 1.8, 1e-12);
  EXPECT_NEAR(intensity_cd(d, -315, 22.5), 67.5 * 1.8, 1e-12);
  EXPECT_EQ(intensity_cd(d, 0, 90.5), 0.0);
  EXPECT_EQ(intensity_cd(d, 0, 170), 0.0);
}

TEST(Ies, BallastLampFactorCountsBefore2002Only) {
  // LM-63-1995's second number on the ballast line multiplies; 2002 calls it future use.
  EXPECT_DOUBLE_EQ(intensity_cd(parse_ies(ies_bilateral("IESNA:LM-63-1995", "0.5"), "a.ies"), 0, 0), 100 * 1.8 * 0.5);
  EXPECT_DOUBLE_EQ(intensity_cd(parse_ies(ies_bilateral("IESNA:LM-63-2002", "0.5"), "b.ies"), 0, 0), 100 * 1.8);
  const IntensityDistribution d2019 = parse_ies(ies_bilateral("IES:LM-63-2019", "0.5"), "c.ies");
  EXPECT_EQ(d2019.format, "IES LM-63-2019");
  EXPECT_DOUBLE_EQ(intensity_cd(d2019, 0, 0), 100 * 1.8);
  // 1986: no format line, free text before TILT=; the factor multiplies.
  const std::string old = ies_bilateral("any old header text", "0.5");
  EXPECT_EQ(parse_ies(old, "d.ies").format, "IES LM-63-1986");
  EXPECT_DOUBLE_EQ(intensity_cd(parse_ies(old, "d.ies"), 0, 0), 100 * 1.8 * 0.5);
}

TEST(Ies, QuadrantAndFullSymmetry) {
  // 0..90: both planes of symmetry. I(135) = I(45), I(300) = I(60), I(200) = I(20).
  const std::string quad = "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 2 3 1 2 0 0 0\n1 1 0\n0 90\n"
                           "0 30 90\n10 20\n40 50\n70 80\n";
  const IntensityDistribution q = parse_ies(quad, "q.ies");
  EXPECT_EQ(q.lamp_lumens, 0.0);  // -1: absolute photometry
  ASSERT_EQ(q.c_deg, (std::vector<double>{0, 30, 90, 150, 180, 210, 270, 330, 360}));
  // C45 lies between C30 (40 at gamma 0) and C90 (70): t = 15/60 = 0.25 -> 40 + 0.25 x 30
  // = 47.5.
  EXPECT_NEAR(intensity_cd(q, 45, 0), 47.5, 1e-12);
  EXPECT_NEAR(intensity_cd(q, 135, 0), 47.5, 1e-12);
  EXPECT_NEAR(intensity_cd(q, 225, 0), 47.5, 1e-12);
  EXPECT_NEAR(intensity_cd(q, 315, 0), 47.5, 1e-12);
  EXPECT_EQ(intensity_cd(q, 150, 90), 50.0);
  // A full set ending at 270 (> 180: no symmetry): 270..360 interpolates towards C0.
  const std::string full = "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 2 4 1 2 0 0 0\n1 1 0\n0 90\n"
                           "0 90 180 270\n100 0\n200 0\n300 0\n400 0\n";
  const IntensityDistribution f = parse_ies(full, "f.ies");
  ASSERT_EQ(f.c_deg, (std::vector<double>{0, 90, 180, 270, 360}));
  EXPECT_NEAR(intensity_cd(f, 315, 0), 250, 1e-12);  // halfway between 400 (C270) and 100 (C0)
  EXPECT_NEAR(intensity_cd(f, 315, 45), 125, 1e-12);
}

TEST(Ies, TiltIncludeAndTiltFile) {
  // The tilt block (geometry 1, 3 pairs) then the usual numbers; the candela are unchanged.
  const std::string body = "1 1000 1 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n100 50\n";
  const std::string tilt = "1\n3\n0 45 90\n1.0 0.9 0.6\n";
  const IntensityDistribution d = parse_ies("IESNA:LM-63-2002\nTILT=INCLUDE\n" + tilt + body, "t.ies");
  EXPECT_EQ(d.tilt_geometry, 1);
  EXPECT_EQ(intensity_cd(d, 0, 0), 100.0);
  EXPECT_EQ(tilt_factor(d, 0), 1.0);
  EXPECT_EQ(tilt_factor(d, 45), 0.9);
  EXPECT_NEAR(tilt_factor(d, 60), 0.9 + (0.6 - 0.9) / 3, 1e-12);  // a third of the way to 90
  EXPECT_EQ(tilt_factor(d, 120), 0.6);                             // the end factor beyond
  EXPECT_EQ(tilt_factor(parse_ies(ies_bilateral(), "n.ies"), 30), 1.0);  // TILT=NONE
  // TILT=<file>: the block from a file beside the IES file; its errors name it.
  ScratchDir dir;
  dir.write("lamp.tlt", tilt);
  const fs::path ies = dir.write("f.ies", "IESNA:LM-63-2002\nTILT=lamp.tlt\n" + body);
  EXPECT_NEAR(tilt_factor(read_ies(ies), 60), 0.8, 1e-12);
  dir.write("bad.tlt", "1\n2\n0 90\n1 -0.5\n");
  const fs::path bad = dir.write("g.ies", "IESNA:LM-63-2002\nTILT=bad.tlt\n" + body);
  expect_input_error([&] { read_ies(bad); }, dir.path() / "bad.tlt", 4, "tilt multiplying factor -0.5 is negative");
  const fs::path gone = dir.write("h.ies", "IESNA:LM-63-2002\n[TEST] x\nTILT=gone.tlt\n" + body);
  expect_input_error([&] { read_ies(gone); }, gone, 3, "cannot open tilt file");
}

TEST(Ies, ConstantSphereHasClosedFormFlux) {
  // I = 100 cd everywhere: Phi = 4 pi x 100 lm.
  const std::string s = "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 90 180\n0\n100 100 100\n";
  EXPECT_NEAR(distribution_lumens(parse_ies(s, "c.ies")), 400 * kPi, 1e-9);
  // I = 100 cd over the lower hemisphere, linear from 100 at 90 to 0 at 180:
  // 2 pi 100 [1 + int_{pi/2}^{pi} (1 - (x - pi/2)/(pi/2)) sin x dx]; with u = x - pi/2 the
  // integral is int_0^{pi/2} (1 - 2u/pi) cos u du = 1 - (2/pi)(pi/2 - 1) = 2/pi.
  const std::string t = "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 90 180\n0\n100 100 0\n";
  EXPECT_NEAR(distribution_lumens(parse_ies(t, "t.ies")), 2 * kPi * 100 * (1 + 2 / kPi), 1e-9);
}

// Midpoint quadrature of intensity_cd over the sphere: an independent route to the flux.
double brute_force_lumens(const IntensityDistribution& d) {
  const int nc = 720, ng = 1440;
  double sum = 0;
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ng; ++j) {
      const double c = (i + 0.5) * 360.0 / nc, g = (j + 0.5) * 180.0 / ng;
      sum += intensity_cd(d, c, g) * std::sin(g * kPi / 180);
    }
  return sum * (2 * kPi / nc) * (kPi / ng);
}

TEST(Ies, DownlightFileFluxMatchesItsLamps) {
  const IntensityDistribution d = read_ies(kLuminaires / "downlight_cos2.ies");
  EXPECT_EQ(d.format, "IES LM-63-2002");
  EXPECT_EQ(d.lamp_lumens, 1500);
  EXPECT_EQ(d.c_deg, (std::vector<double>{0, 360}));
  EXPECT_EQ(intensity_cd(d, 123, 0), 716.20);
  EXPECT_EQ(intensity_cd(d, 0, 90), 0.0);
  const double phi = distribution_lumens(d);
  // The closed form of the interpolant against a midpoint rule on a fine grid: agree to
  // the quadrature's error (h^2 / 24 x f'' over a 0.125 degree grid: below 1e-5).
  EXPECT_NEAR(phi, brute_force_lumens(d), 1e-5 * phi);
  // The file is I0 cos^2 with I0 = 3 x 1500 / (2 pi) (flux exactly 1500 lm, all lamp
  // flux leaving: LOR 1), rounded to 0.01 cd and sampled every 5 degrees: the chords of
  // the concave cos^2 sin lose h^2/12 of its curvature, about 0.1%; 0.3% allows that.
  std::printf("downlight_cos2.ies: %.3f lm from the distribution, %.1f lm of lamps\n", phi, d.lamp_lumens);
  EXPECT_NEAR(phi, d.lamp_lumens, 3e-3 * d.lamp_lumens);
}

// --- EULUMDAT -------------------------------------------------------------------------

/// A EULUMDAT text: Isym, the C angles, 3 gamma angles (0, 45, 90), the published rows.
std::string ldt(int isym, const std::vector<double>& c, const std::vector<std::vector<double>>& rows,
                double flux = 2000, double lorl = 75, std::string gamma_last = "90") {
  std::ostringstream o;
  o << "test company\n1\n" << isym << "\n" << c.size() << "\n" << 360.0 / c.size() << "\n3\n45\n"
    << "report\nhand luminaire\nL1\nhand.ldt\ntoday\n"
    << "600\n100\n60\n580\n80\n0\n0\n0\n0\n"  // 13..21 dimensions
    << "100\n" << lorl << "\n1.0\n0\n"        // 22 DFF, 23 LORL, 24 conversion, 25 tilt
    << "1\n1\nLED\n" << flux << "\n4000K\n80\n20\n";  // 26 one set
  for (int k = 0; k < 10; ++k) o << "0.5\n";
  for (double a : c) o << a << "\n";
  o << "0\n45\n" << gamma_last << "\n";
  for (const auto& r : rows)
    for (double v : r) o << v << "\n";
  return o.str();
}

TEST(Ldt, SymmetriesExpandToTheFullCircle) {
  const std::vector<double> c4 = {0, 90, 180, 270};
  // Isym 1: one plane for all C; cd/klm x 2000 lm / 1000 = x 2.
  const IntensityDistribution s1 = parse_ldt(ldt(1, c4, {{100, 50, 0}}), "s1.ldt");
  EXPECT_EQ(s1.c_deg, (std::vector<double>{0, 360}));
  EXPECT_EQ(intensity_cd(s1, 77, 45), 100.0);
  EXPECT_NEAR(intensity_cd(s1, 77, 22.5), 150.0, 1e-12);
  EXPECT_DOUBLE_EQ(s1.light_output_ratio, 0.75);
  EXPECT_EQ(s1.lamp_lumens, 2000);
  // Isym 2 (C0-C180 plane): C0, C90, C180 given; I(270) = I(90).
  const IntensityDistribution s2 = parse_ldt(ldt(2, c4, {{10, 0, 0}, {20, 0, 0}, {30, 0, 0}}), "s2.ldt");
  EXPECT_EQ(s2.c_deg, (std::vector<double>{0, 90, 180, 270, 360}));
  EXPECT_EQ(intensity_cd(s2, 270, 0), 40.0);
  EXPECT_NEAR(intensity_cd(s2, 315, 0), 30.0, 1e-12);  // between 40 (C270) and 20 (C360)
  // Isym 3 (C90-C270 plane): planes C270, C0, C90 in that order; I(180) = I(0),
  // I(135) = I(45) = (C0 + C90)/2.
  const IntensityDistribution s3 = parse_ldt(ldt(3, c4, {{10, 0, 0}, {20, 0, 0}, {30, 0, 0}}), "s3.ldt");
  EXPECT_EQ(s3.c_deg, (std::vector<double>{0, 90, 180, 270, 360}));
  EXPECT_EQ(intensity_cd(s3, 270, 0), 20.0);
  EXPECT_EQ(intensity_cd(s3, 0, 0), 40.0);
  EXPECT_EQ(intensity_cd(s3, 90, 0), 60.0);
  EXPECT_EQ(intensity_cd(s3, 180, 0), 40.0);
  EXPECT_NEAR(intensity_cd(s3, 135, 0), 50.0, 1e-12);
  EXPECT_NEAR(intensity_cd(s3, 225, 0), 30.0, 1e-12);  // between C180 (40) and C270 (20)
  // Isym 4 (both planes): C0 and C90; I(180) = I(0), I(270) = I(90).
  const IntensityDistribution s4 = parse_ldt(ldt(4, c4, {{10, 6, 0}, {20, 8, 0}}), "s4.ldt");
  EXPECT_EQ(intensity_cd(s4, 180, 45), 12.0);
  EXPECT_EQ(intensity_cd(s4, 270, 45), 16.0);
  EXPECT_NEAR(intensity_cd(s4, 225, 45), 14.0, 1e-12);
  // Isym 0: every plane, 270..360 towards C0.
  const IntensityDistribution s0 =
      parse_ldt(ldt(0, c4, {{10, 0, 0}, {20, 0, 0}, {30, 0, 0}, {50, 0, 0}}), "s0.ldt");
  EXPECT_NEAR(intensity_cd(s0, 315, 0), 60.0, 1e-12);
  EXPECT_EQ(intensity_cd(s0, 0, 60), 0.0);
  EXPECT_EQ(intensity_cd(s0, 0, 91), 0.0);  // published to 90 only
}

TEST(Ldt, AsymmetricFileFluxMatchesLorTimesLamps) {
  const IntensityDistribution d = read_ldt(kLuminaires / "asym_wallwash.ldt");
  EXPECT_EQ(d.format, "EULUMDAT");
  EXPECT_EQ(d.c_deg.size(), 25u);  // 24 planes + 360
  EXPECT_EQ(d.gamma_deg.size(), 37u);
  // The first value (C0, gamma 0) is I0 / 2 cd/klm x 2000 lm / 1000 = I0.
  const double i0 = 1600.0 * 4 / (2 * kPi);
  EXPECT_NEAR(intensity_cd(d, 0, 0), i0, 1.5e-3);  // written to 0.001 cd/klm, x 2
  // The peak is towards C30: I(30, 45) = I0 cos^3(45) (1 + 0.8 sin 45).
  const double g = kPi / 4;
  EXPECT_NEAR(intensity_cd(d, 30, 45), i0 * std::pow(std::cos(g), 3) * (1 + 0.8 * std::sin(g)), 2e-3);
  EXPECT_NEAR(intensity_cd(d, 210, 45), i0 * std::pow(std::cos(g), 3) * (1 - 0.8 * std::sin(g)), 2e-3);
  const double phi = distribution_lumens(d);
  EXPECT_NEAR(phi, brute_force_lumens(d), 1e-5 * phi);
  // 2 pi I0 / 4 = LORL x lamps = 0.8 x 2000 lm (the cos(C - 30) term integrates to 0 over
  // 24 even planes exactly); the 5 degree chords of cos^3 lose about 0.15%: 0.4% allows it.
  std::printf("asym_wallwash.ldt: %.3f lm from the distribution, LORL x lamps = %.1f lm\n", phi,
              d.light_output_ratio * d.lamp_lumens);
  EXPECT_NEAR(phi, d.light_output_ratio * d.lamp_lumens, 4e-3 * 1600);
}

// --- malformed files: file and line named ----------------------------------------------

void expect_ies_error(const std::string& text, int line, const std::string& part) {
  expect_input_error([&] { parse_ies(text, "bad.ies"); }, "bad.ies", line, part);
}

TEST(Ies, MalformedFilesNameTheLine) {
  const std::string head = "IESNA:LM-63-2002\n[TEST] x\nTILT=NONE\n";
  // 1 missing TILT
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\n1 1000 1 3 1 1 2 0 0 0\n", 3, "no TILT= line before the numbers");
  expect_ies_error("free text of a 1986 file\nmore text\n", 2, "no TILT= line");
  // 2 a bad tilt block: angles not increasing, a factor that is not a number, cut short
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\nTILT=INCLUDE\n1\n3\n0 45 30\n1 1 1\n", 6, "tilt angles must increase: 30 follows 45");
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\nTILT=INCLUDE\n1\n2\n0 45\n1 x\n", 7, "'x' is not a number (a tilt multiplying factor)");
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\nTILT=INCLUDE\n1\n3\n0 45 90\n1\n", 7, "the file ends inside the tilt block");
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\nTILT=INCLUDE\n4\n", 4, "the lamp-to-luminaire geometry must be between 1 and 3");
  // 3 truncated: the candela values run out
  expect_ies_error(head + "1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 45 90\n0\n100 50\n\n", 8, "the file ends before a candela value");
  // 4 negative count
  expect_ies_error(head + "1 1000 1 -3 1 1 2 0 0 0\n", 4, "the number of vertical angles must be between 2");
  // 5 not a number
  expect_ies_error(head + "1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 45 90\n0\n100 abc 0\n", 8, "'abc' is not a number (a candela value)");
  // 6 NaN
  expect_ies_error(head + "1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 45 90\n0\n100\nnan\n0\n", 9, "a candela value must be finite, got nan");
  // 7 angles not increasing
  expect_ies_error(head + "1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0\n45\n45\n0\n1 1 1\n", 8, "vertical angles must increase: 45 follows 45");
  // 8 wrong gamma range
  expect_ies_error(head + "1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 30 60\n0\n1 1 1\n", 6, "must start at 0 or 90 and end at 90 or 180, got 0 to 60");
  // 9 type B refused
  expect_ies_error(head + "1 1000 1 3 1 2 2 0 0 0\n", 4, "photometric type B is not supported");
  // 10 numbers left over
  expect_ies_error(head + "1 1000 1 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n1 1\n7\n", 9, "unexpected '7' after the last candela value");
  // 11 a bad horizontal range, 12 a negative candela
  expect_ies_error(head + "1 1000 1 2 2 1 2 0 0 0\n1 1 0\n0 90\n0 120\n1 1 1 1\n", 7, "the last horizontal angle must be 0, 90, 180");
  expect_ies_error(head + "1 1000 1 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n1 -1\n", 8, "candela value -1 is negative");
  // 13 a stray line among the keywords
  expect_ies_error("IESNA:LM-63-2002\n[TEST] x\nhello\nTILT=NONE\n", 3, "expected a [KEYWORD] line or TILT=");
}

void expect_ldt_error(const std::string& text, int line, const std::string& part) {
  expect_input_error([&] { parse_ldt(text, "bad.ldt"); }, "bad.ldt", line, part);
}

/// ldt() with line `n` (1-based) replaced by `value`.
std::string with_line(std::string text, int n, const std::string& value) {
  size_t start = 0;
  for (int i = 1; i < n; ++i) start = text.find('\n', start) + 1;
  const size_t end = text.find('\n', start);
  return text.replace(start, end - start, value);
}

TEST(Ldt, MalformedFilesNameTheLine) {
  const std::vector<double> c4 = {0, 90, 180, 270};
  const std::string good = ldt(4, c4, {{10, 6, 0}, {20, 8, 0}});
  ASSERT_NO_THROW(parse_ldt(good, "good.ldt"));
  // Lines: 1..25 header, 26 sets, 27..32 the set, 33..42 DR, 43..46 C, 47..49 gamma, 50.. I.
  expect_ldt_error(with_line(good, 3, "5"), 3, "Isym (the symmetry indicator) must be between 0 and 4, got 5");
  expect_ldt_error(with_line(good, 4, "-4"), 4, "Mc (the number of C planes) must be between 1");
  expect_ldt_error(with_line(good, 6, "three"), 6, "'three' is not a number (Ng");
  expect_ldt_error(with_line(good, 51, "nan"), 51, "a luminous intensity must be finite, got nan");
  expect_ldt_error(with_line(good, 52, "-1"), 52, "luminous intensity -1 is negative");
  expect_ldt_error(with_line(good, 45, "80"), 45, "C angles must increase: 80 follows 90");
  expect_ldt_error(ldt(4, c4, {{10, 6, 0}, {20, 8, 0}}, 2000, 75, "60"), 49, "the last gamma angle must be 90 or 180, got 60");
  expect_ldt_error(ldt(4, {0, 120, 240}, {{1, 1, 1}, {1, 1, 1}}), 4, "Mc = 3 does not fit Isym = 4");
  expect_ldt_error(with_line(good, 29, "0"), 29, "the lamps' total luminous flux must be > 0, got 0");
  expect_ldt_error(with_line(good, 23, "150"), 23, "LORL must be a percentage in [0, 100]");
  // Truncated: the last intensity missing (54 lines left).
  std::string cut = good.substr(0, good.rfind("0\n"));
  expect_ldt_error(cut, 54, "the file ends inside the luminous intensities (6 expected)");
  expect_ldt_error(good + "12\n", 56, "unexpected '12' after the last luminous intensity");
}

// --- scenes ---------------------------------------------------------------------------

const char* kBox =
    "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 4 3 2\n";  // a floor facing +y

struct LuminaireScene : ::testing::Test {
  ScratchDir dir;
  fs::path scene(const std::string& lights) {
    dir.write("box.obj", kBox);
    fs::copy_file(kLuminaires / "asym_wallwash.ldt", dir.path() / "a.ldt",
                  fs::copy_options::overwrite_existing);
    return dir.write("s.toml", "[[mesh]]\nfile = \"box.obj\"\n" + lights);
  }
};

TEST_F(LuminaireScene, DefaultAimIsDownTheYAxisWithC0AlongX) {
  const Scene s = load_scene(scene("[[luminaire]]\nfile = \"a.ldt\"\nposition = [0.5, 2, 0.5]\n"));
  ASSERT_EQ(s.lights.size(), 1u);
  const PointLight& l = s.lights[0];
  ASSERT_TRUE(l.distribution);
  EXPECT_EQ(l.nadir, (Vec3{0, -1, 0}));
  EXPECT_EQ(l.c0, (Vec3{1, 0, 0}));
  const IntensityDistribution& d = *l.distribution;
  // White light: W/sr per channel = cd / 683 (Y(1,1,1) = 1).
  EXPECT_NEAR(light_intensity(l, {0, -1, 0}).g, intensity_cd(d, 0, 0) / 683, 1e-12);
  // gamma 45 in the C0 plane: towards +x and down. C90 = cross(c0, nadir) = -z.
  const double s2 = std::sqrt(0.5);
  EXPECT_NEAR(light_intensity(l, {s2, -s2, 0}).r, intensity_cd(d, 0, 45) / 683, 1e-12);
  EXPECT_NEAR(light_intensity(l, {0, -s2, -s2}).r, intensity_cd(d, 90, 45) / 683, 1e-12);
  EXPECT_NEAR(light_intensity(l, {0, -s2, s2}).r, intensity_cd(d, 270, 45) / 683, 1e-12);
  // Its power: the distribution's lumens / 683 per channel.
  EXPECT_NEAR(l.power_W, distribution_lumens(d) / 683, 1e-9);
}

TEST_F(LuminaireScene, RotatedAimedAndTiltedPatterns) {
  const Scene a = load_scene(scene("[[luminaire]]\nfile = \"a.ldt\"\nposition = [0.5, 2, 0.5]\n"
                                   "[[luminaire]]\nfile = \"a.ldt\"\nposition = [0.5, 2, 0.5]\nrotate_deg = 90\n"
                                   "[[luminaire]]\nfile = \"a.ldt\"\nposition = [0.5, 2, 0.5]\naim = [1, 0, 0]\n"
                                   "[[luminaire]]\nfile = \"a.ldt\"\nposition = [0.5, 2, 0.5]\ntilt_deg = 30\n"
                                   "multiplier = 2\ncolor = [1, 0.5, 0.25]\n"));
  ASSERT_EQ(a.lights.size(), 4u);
  const PointLight &base = a.lights[0], &rot = a.lights[1], &aim = a.lights[2], &tilt = a.lights[3];
  // rotate_deg = 90 about the aim turns C0 to where C90 was (-z): the rotated light
  // towards R w equals the original towards w, R = +90 degrees from +x towards -z about -y.
  auto R = [](const Vec3& w) { return Vec3{w.z, w.y, -w.x}; };  // x -> -z, z -> x
  EXPECT_NEAR(length(rot.c0 - Vec3{0, 0, -1}), 0, 1e-12);
  for (const Vec3& w : {normalized(Vec3{1, -1, 0}), normalized(Vec3{0.3, -0.8, 0.5}),
                        normalized(Vec3{-0.6, -0.2, -0.7}), normalized(Vec3{0.9, -0.1, 0.2})}) {
    const double i = light_intensity(base, w).r;
    EXPECT_GT(i, 0);
    EXPECT_NEAR(light_intensity(rot, R(w)).r, i, 1e-9 * i);
  }
  // The peak (C30, strongly) turns with it: towards C30 in the original is brighter than C210.
  const Vec3 c30 = normalized(Vec3{std::cos(kPi / 6), -1, -std::sin(kPi / 6)});
  const Vec3 c210 = normalized(Vec3{-std::cos(kPi / 6), -1, std::sin(kPi / 6)});
  EXPECT_GT(light_intensity(base, c30).r, 2 * light_intensity(base, c210).r);
  // aim = +x: nadir along +x, C0 the scene's +z (X projected off an X aim falls back to Z).
  EXPECT_EQ(aim.nadir, (Vec3{1, 0, 0}));
  EXPECT_NEAR(light_intensity(aim, {1, 0, 0}).r, intensity_cd(*aim.distribution, 0, 0) / 683, 1e-12);
  // gamma 60 towards -y: C90 = cross(+z, +x) = +y, so -y is C270.
  EXPECT_NEAR(light_intensity(aim, {0.5, -std::sqrt(0.75), 0}).r, intensity_cd(*aim.distribution, 270, 60) / 683, 1e-12);
  EXPECT_GT(intensity_cd(*aim.distribution, 270, 60), 0);
  EXPECT_EQ(light_intensity(aim, {-1, 0, 0}).r, 0.0);
  // tilt_deg = 30: nadir leans towards C0 (+x): (sin 30, -cos 30, 0); straight down is then
  // gamma 30 in the C180 plane. Colour (1, 0.5, 0.25): W/sr = 2 cd / 683 x c / Y(c).
  EXPECT_NEAR(length(tilt.nadir - Vec3{0.5, -std::sqrt(0.75), 0}), 0, 1e-12);
  const double y = core::luminance_weight({1, 0.5, 0.25});
  const double cd = 2 * intensity_cd(*tilt.distribution, 180, 30);
  EXPECT_NEAR(light_intensity(tilt, {0, -1, 0}).b, cd / 683 * 0.25 / y, 1e-9 * cd);
  EXPECT_NEAR(core::photometric(light_intensity(tilt, {0, -1, 0})), cd, 1e-9 * cd);
}

TEST_F(LuminaireScene, ErrorsNameTheLuminaireFileAndTheScene) {
  dir.write("bad.ies", "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 0\n0 45 x\n");
  const fs::path p = scene("[[luminaire]]\nfile = \"bad.ies\"\nposition = [0, 1, 0]\n");
  const std::string what = expect_input_error([&] { load_scene(p); }, dir.path() / "bad.ies", 5,
                                              "'x' is not a number (a vertical angle)");
  EXPECT_NE(what.find("(in the luminaire included at " + p.string() + ":4)"), std::string::npos) << what;
  const fs::path q = scene("[[luminaire]]\nfile = \"gone.ies\"\nposition = [0, 1, 0]\n");
  expect_input_error([&] { load_scene(q); }, q, 4, "cannot open luminaire file 'gone.ies'");
  const fs::path r = scene("[[luminaire]]\nfile = \"a.ldt\"\nposition = [0, 1, 0]\naim = [0, 0, 0]\n");
  expect_input_error([&] { load_scene(r); }, r, 6, "'aim' must not be zero");
  const fs::path t = scene("[[luminaire]]\nfile = \"a.ldt\"\nposition = [0, 1, 0]\nspin = 3\n");
  expect_input_error([&] { load_scene(t); }, t, 6, "unknown key 'spin' in [[luminaire]]");
  dir.write("x.txt", "");
  const fs::path u = scene("[[luminaire]]\nfile = \"x.txt\"\nposition = [0, 1, 0]\n");
  expect_input_error([&] { load_scene(u); }, dir.path() / "x.txt", 0, "unsupported luminaire format '.txt'");
}

TEST_F(LuminaireScene, TiltFactorAtTheInstalledTilt) {
  // Tilt factors 1 at 0, 0.6 at 90: a luminaire aimed 30 degrees off straight down gets
  // 1 - 0.4 x 30/90 = 13/15 of its candela (and of its flux).
  dir.write("t.ies", "IESNA:LM-63-2002\nTILT=INCLUDE\n1\n2\n0 90\n1 0.6\n"
                     "1 1000 1 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n100 50\n");
  const Scene s = load_scene(scene("[[luminaire]]\nfile = \"t.ies\"\nposition = [0, 1, 0]\ntilt_deg = 30\n"
                                   "[[luminaire]]\nfile = \"t.ies\"\nposition = [0, 1, 0]\n"));
  EXPECT_NEAR(s.lights[0].distribution_multiplier, 13.0 / 15, 1e-12);
  EXPECT_NEAR(light_intensity(s.lights[0], s.lights[0].nadir).g, 100.0 * 13 / 15 / 683, 1e-12);
  EXPECT_EQ(s.lights[1].distribution_multiplier, 1.0);
}

TEST_F(LuminaireScene, LightsInLumensAndCandela) {
  const Scene s = load_scene(scene(
      "[[light]]\nposition = [0, 1, 0]\nlumens = 1000\n"
      "[[light]]\nposition = [0, 1, 0]\ncandela = 100\ncolor = [1, 0.5, 0.25]\n"
      "[[light]]\nposition = [0, 1, 0]\nlumens = 1000\nspot_direction = [0, -1, 0]\n"
      "spot_outer_deg = 40\nspot_inner_deg = 25\n"));
  ASSERT_EQ(s.lights.size(), 3u);
  // White: 683 lm per W per channel.
  EXPECT_NEAR(s.lights[0].power_W, 1000.0 / 683, 1e-12);
  // 100 cd in any direction: 683 Y(I) = 100.
  EXPECT_NEAR(core::photometric(light_intensity(s.lights[1], {1, 0, 0})), 100, 1e-9);
  // The spot's flux, integrated over the sphere numerically (midpoint in the cosine to
  // the axis, 200000 steps; the curve's kinks at the cone edges cost < 1e-6), is 1000 lm.
  const PointLight& spot = s.lights[2];
  const int n = 200000;
  double phi = 0;
  for (int k = 0; k < n; ++k) {
    const double a = -1 + (k + 0.5) * 2.0 / n;  // cos of the angle to the axis
    const Vec3 w{std::sqrt(1 - a * a), -a, 0};
    phi += core::photometric(light_intensity(spot, w)) * 2 * kPi * (2.0 / n);
  }
  EXPECT_NEAR(phi, 1000, 1e-3);
  const fs::path two = scene("[[light]]\nposition = [0, 1, 0]\npower_W = 1\nlumens = 5\n");
  expect_input_error([&] { load_scene(two); }, two, 6, "[[light]] needs exactly one of 'power_W', 'lumens' or 'candela'");
  const fs::path black = scene("[[light]]\nposition = [0, 1, 0]\nlumens = 5\ncolor = [0, 0, 0]\n");
  expect_input_error([&] { load_scene(black); }, black, 5, "'lumens' needs a 'color' of luminance Y > 0");
}

TEST(LuminaireScenes, IesRoomLoadsItsThreeLuminaires) {
  const Scene s = load_scene(fs::path(RAD_SOURCE_DIR) / "data" / "ies_room" / "ies_room.toml");
  ASSERT_EQ(s.lights.size(), 3u);
  for (const PointLight& l : s.lights) ASSERT_TRUE(l.distribution);
  EXPECT_EQ(s.lights[0].distribution->format, "IES LM-63-2002");
  EXPECT_EQ(s.lights[2].distribution->format, "EULUMDAT");
  // Two 1500 lm downlights (white: 1500 / 683 W per channel each).
  EXPECT_NEAR(s.lights[0].power_W * 683, distribution_lumens(*s.lights[0].distribution), 1e-9);
  // The LDT one spun 60 degrees: C0 = cos 60 (+x) + sin 60 C90, C90 = -z for the default aim.
  EXPECT_NEAR(length(s.lights[2].c0 - Vec3{0.5, 0, -std::sqrt(0.75)}), 0, 1e-12);
  // Its peak (C30) is then towards -z, the back wall: brighter than towards +z.
  const double s2 = std::sqrt(0.5);
  EXPECT_GT(light_intensity(s.lights[2], {0, -s2, -s2}).g, 2 * light_intensity(s.lights[2], {0, -s2, s2}).g);
}

TEST(LuminaireValidation, DistributionsMustBeFiniteAndNonNegative) {
  Scene s;
  s.source = "hand";
  s.materials.push_back(Material{"m", {0.5, 0.5, 0.5}, {}});
  s.surfaces.push_back(Surface{"s"});
  s.polygons.push_back(Polygon{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 0, 0, "", 0});
  auto d = std::make_shared<IntensityDistribution>();
  d->file = "hand.ies";
  d->c_deg = {0, 360};
  d->gamma_deg = {0, 90};
  d->candela = {{1, 0}, {1, 0}};
  PointLight l;
  l.distribution = d;
  s.lights.push_back(l);
  EXPECT_NO_THROW(validate_scene(s));
  d->candela[1][0] = -1;
  expect_input_error([&] { validate_scene(s); }, "hand.ies", 0, "candela values must be finite and >= 0");
  d->candela[1][0] = std::nan("");
  expect_input_error([&] { validate_scene(s); }, "hand.ies", 0, "candela values must be finite and >= 0");
  d->candela[1][0] = 1;
  s.lights[0].c0 = {0, 0, 1};  // along the nadir (0, 0, -1): not a frame
  expect_input_error([&] { validate_scene(s); }, "hand", 0, "nadir and C0 directions must be unit and orthogonal");
}

}  // namespace
}  // namespace rad::meshing
