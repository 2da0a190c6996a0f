#pragma once
// Luminaire photometry files: IES LM-63 (1995, 2002) and EULUMDAT (.ldt), read into one
// in-memory intensity distribution (docs/conventions.md, "Luminaires").
//
// The luminaire's own frame (both formats, type C photometry): gamma = 0 is nadir,
// straight down the luminaire's axis (-Z of the luminaire), gamma = 180 zenith (+Z);
// C = 0 lies along the luminaire's length (+X), C = 90 along +Y: C grows counter-clockwise
// seen from above (looking down the nadir). A unit direction d of the luminaire's frame has
// gamma = acos(-d.z) and C = atan2(d.y, d.x) in [0, 360).
#include <filesystem>
#include <string>
#include <vector>

namespace rad::meshing {

/// A luminaire's intensity distribution I(C, gamma) in candela for the whole luminaire
/// (every multiplier of the file applied: IES candela multiplier x ballast factor x
/// ballast-lamp factor; EULUMDAT cd/klm x lamp flux / 1000 x conversion factor),
/// symmetry expanded to a full set of C planes from 0 to 360 (the 360 plane repeats 0).
struct IntensityDistribution {
  std::vector<double> c_deg;      ///< increasing, c_deg.front() == 0, c_deg.back() == 360
  std::vector<double> gamma_deg;  ///< increasing, within [0, 180]
  std::vector<std::vector<double>> candela;  ///< candela[i][j] at (c_deg[i], gamma_deg[j]), >= 0
  /// The lamps' rated flux the file gives (IES: lamps x lumens per lamp; EULUMDAT: lamp
  /// set 1's total flux), lm; 0 for absolute photometry (IES lumens per lamp = -1).
  double lamp_lumens = 0;
  /// EULUMDAT's LORL / 100 (the luminaire's flux over its lamps'); 0 where the file gives none.
  double light_output_ratio = 0;
  /// IES TILT=INCLUDE or TILT=<file>: the lamp output factor by the luminaire's tilt
  /// from its photometric position (tilt_factor); empty for TILT=NONE and EULUMDAT.
  int tilt_geometry = 0;  ///< IES lamp-to-luminaire geometry 1..3; 0 without a tilt block
  std::vector<double> tilt_angles_deg;  ///< increasing, within [0, 180]
  std::vector<double> tilt_factors;     ///< one per angle, >= 0
  std::string format;  ///< "IES LM-63-2019", "-2002", "-1995", "-1991", "-1986" or "EULUMDAT"
  std::string name;    ///< [LUMINAIRE] / [TEST] keyword, or the EULUMDAT luminaire name
  std::string file;    ///< where it was read from, for messages
};

/// Reads an IES LM-63 file (TILT=NONE, TILT=INCLUDE or TILT=<file> beside it; photometric
/// type C only). Throws InputError naming `path` (or the tilt file) and the line.
IntensityDistribution read_ies(const std::filesystem::path& path);
/// The same from text in memory; `file` names it in errors.
IntensityDistribution parse_ies(const std::string& text, const std::string& file);

/// Reads a EULUMDAT file (symmetry Isym 0..4). Throws InputError naming `path` and the line.
IntensityDistribution read_ldt(const std::filesystem::path& path);
IntensityDistribution parse_ldt(const std::string& text, const std::string& file);

/// read_ies for ".ies", read_ldt for ".ldt" (extension in any case); InputError otherwise.
IntensityDistribution read_luminaire(const std::filesystem::path& path);

/// I(C, gamma) in cd: bilinear in (C, gamma) between the published angles; C taken modulo
/// 360; 0 outside the published gamma range (e.g. above 90 for a downlight published over
/// 0..90).
double intensity_cd(const IntensityDistribution& d, double c_deg, double gamma_deg);

/// The luminous flux of the distribution, lm: the integral of intensity_cd over the sphere
/// (exact for the bilinear interpolant: each cell's integral in closed form).
double distribution_lumens(const IntensityDistribution& d);

/// The tilt block's multiplying factor at a tilt of `tilt_deg` from the photometric
/// position: linear between the file's angles, the end factors beyond them; 1 without one.
double tilt_factor(const IntensityDistribution& d, double tilt_deg);

/// Checks the table's shape and values (sizes agree, angles increasing, C from 0 to 360,
/// gamma within [0, 180], candela finite and >= 0); throws InputError naming d.file.
void check_distribution(const IntensityDistribution& d);

}  // namespace rad::meshing
