// IES LM-63 and EULUMDAT readers (luminaire.h). Both end in one IntensityDistribution:
// C planes 0..360 (symmetry expanded), gamma angles, candela for the whole luminaire.
#include "rad/meshing/luminaire.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string_view>

#include "loader_common.h"
#include "rad/core/path.h"
#include "rad/meshing/input_error.h"

namespace rad::meshing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAngleEps = 1e-9;
// Far beyond any published table (IES files have at most a few hundred angles); a bound
// keeps a corrupt count from asking for gigabytes before the file runs out.
constexpr long long kMaxAngles = 100000;

using detail::format_number;

// How the published C planes stand for the rest: the angle in [0, 360) whose plane is
// published and equal to the plane at c.
enum class Fold { none, rotational, c0_c180, c90_c270, quadrant };

double fold(Fold f, double c) {
  switch (f) {
    case Fold::none: return c;
    case Fold::rotational: return 0;
    case Fold::c0_c180: return c > 180 ? 360 - c : c;  // I(360 - C) = I(C)
    case Fold::c90_c270: {                              // I(180 - C) = I(C)
      if (c > 90 && c < 270) {
        const double m = 180 - c;
        return m < 0 ? m + 360 : m;
      }
      return c;
    }
    case Fold::quadrant: {  // both planes of symmetry
      if (c <= 90) return c;
      if (c <= 180) return 180 - c;
      if (c <= 270) return c - 180;
      return 360 - c;
    }
  }
  return c;
}

/// Expands published planes (any order of angles in [0, 360)) to the full 0..360 set.
void expand(IntensityDistribution& d, const std::vector<double>& published_c,
            const std::vector<std::vector<double>>& rows, Fold f) {
  auto find = [&](double a) -> int {
    for (size_t i = 0; i < published_c.size(); ++i)
      if (std::abs(published_c[i] - a) < kAngleEps) return static_cast<int>(i);
    return -1;
  };
  std::vector<std::pair<double, int>> planes;
  if (f == Fold::rotational) planes.push_back({0.0, find(0)});
  for (double p : published_c) {
    if (f == Fold::rotational) break;  // one plane for every C
    for (double x : {p, 360 - p, 180 - p, 180 + p}) {
      x = std::fmod(x + 720, 360.0);
      if (x > 360 - kAngleEps) x = 0;
      const int i = find(fold(f, x));
      if (i >= 0) planes.push_back({x, i});
    }
  }
  std::sort(planes.begin(), planes.end());
  d.c_deg.clear();
  d.candela.clear();
  for (const auto& [a, i] : planes) {
    if (!d.c_deg.empty() && a - d.c_deg.back() < kAngleEps) continue;
    d.c_deg.push_back(a);
    d.candela.push_back(rows[static_cast<size_t>(i)]);
  }
  // planes always holds 0 (every fold maps 0 onto a published angle the callers check).
  d.c_deg.push_back(360);
  d.candela.push_back(d.candela.front());
}

// --- IES LM-63 ------------------------------------------------------------------------

struct Token {
  std::string_view text;
  int line;
};

class IesReader {
 public:
  IesReader(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  IntensityDistribution read() {
    IntensityDistribution d;
    d.file = file_;
    // Lines up to TILT=: the format line, then [KEYWORD] lines.
    const std::vector<std::pair<std::string_view, int>> lines = split_lines(text_);
    size_t tilt = lines.size();
    for (size_t i = 0; i < lines.size(); ++i) {
      const std::string_view l = detail::trim_blanks(lines[i].first);
      if (l.substr(0, 5) == "TILT=" || l.substr(0, 5) == "TILT ") {
        tilt = i;
        break;
      }
    }
    const std::string_view first = lines.empty() ? "" : detail::trim_blanks(lines[0].first);
    bool keywords = true;
    if (first.substr(0, 14) == "IES:LM-63-2019") {
      d.format = "IES LM-63-2019";  // the 2002 layout with more keywords
    } else if (first.substr(0, 16) == "IESNA:LM-63-2002") {
      d.format = "IES LM-63-2002";
    } else if (first.substr(0, 16) == "IESNA:LM-63-1995") {
      d.format = "IES LM-63-1995";
    } else if (first.substr(0, 7) == "IESNA91") {
      d.format = "IES LM-63-1991";
    } else {
      d.format = "IES LM-63-1986";  // no format line: free text up to TILT=
      keywords = false;
    }
    // The last line with something on it: where a file that stops short is reported.
    for (const auto& [l, n] : lines)
      if (!detail::trim_blanks(l).empty()) last_line_ = n;
    const bool no_tilt = tilt == lines.size();
    for (size_t i = 1; i < tilt && keywords; ++i) {
      const std::string_view l = detail::trim_blanks(lines[i].first);
      if (l.empty()) continue;
      if (l.front() != '[' || l.find(']') == std::string_view::npos) {
        fail(lines[i].second, std::string(no_tilt ? "no TILT= line before the numbers: " : "") +
                                  "expected a [KEYWORD] line or TILT=, got '" +
                                  std::string(l.substr(0, 40)) + "'");
      }
      const std::string_view key = l.substr(0, l.find(']') + 1);
      if ((key == "[LUMINAIRE]" || (key == "[TEST]" && d.name.empty())))
        d.name = std::string(detail::trim_blanks(l.substr(key.size())));
    }
    if (no_tilt) {
      fail(std::max(last_line_, 1),
           "no TILT= line: an IES LM-63 file gives TILT=NONE (or INCLUDE) before its numbers");
    }
    const std::string_view tl = detail::trim_blanks(lines[tilt].first);
    const std::string_view tv = detail::trim_blanks(tl.substr(5));
    tokenize(lines, tilt + 1);
    tilt_line_ = lines[tilt].second;
    if (tv == "INCLUDE") {
      read_tilt(d);
    } else if (tv != "NONE") {
      // TILT=<file>: the same tilt block in a file of its own, beside this one.
      if (tv.empty()) fail(tilt_line_, "TILT= needs NONE, INCLUDE or a file name");
      const std::filesystem::path tilt_path = std::filesystem::path(file_).parent_path() / std::string(tv);
      const std::string tilt_file = tilt_path.string();
      const std::string tilt_text = detail::read_text_file(tilt_path, file_, tilt_line_, "tilt file");
      IesReader sub(tilt_text, tilt_file);
      std::vector<std::pair<std::string_view, int>> tilt_lines = split_lines(tilt_text);
      for (const auto& [l, n] : tilt_lines)
        if (!detail::trim_blanks(l).empty()) sub.last_line_ = n;
      sub.tokenize(tilt_lines, 0);
      sub.read_tilt(d);
      if (sub.next_ < sub.tokens_.size()) {
        sub.fail(sub.tokens_[sub.next_].line, "unexpected '" + std::string(sub.tokens_[sub.next_].text.substr(0, 40)) +
                                                  "' after the tilt factors");
      }
    }

    const long long lamps = integer("the number of lamps", 1, kMaxAngles);
    const Token& lumens_token = peek();
    const double lumens_per_lamp = number("the lumens per lamp");
    if (!(lumens_per_lamp > 0 || lumens_per_lamp == -1)) {
      fail(lumens_token.line, "lumens per lamp must be > 0, or -1 for absolute photometry, got " +
                                  format_number(lumens_per_lamp));
    }
    const double multiplier = positive("the candela multiplier");
    const long long nv = integer("the number of vertical angles", 2, kMaxAngles);
    const long long nh = integer("the number of horizontal angles", 1, kMaxAngles);
    const Token& type_token = peek();
    const long long type = integer("the photometric type", 1, 3);
    if (type != 1) {
      fail(type_token.line, std::string("photometric type ") + (type == 2 ? "B" : "A") +
                                " is not supported: only type C (1), the one of building "
                                "luminaires");
    }
    integer("the units type", 1, 2);
    number("the luminous opening's width");
    number("the luminous opening's length");
    number("the luminous opening's height");
    const double ballast = positive("the ballast factor");
    // 1995 and earlier: the ballast-lamp photometric factor; 2002: "future use" (1).
    const double blpf = positive("the ballast-lamp photometric factor (future use in 2002)");
    number("the input watts");
    const bool future_use = d.format == "IES LM-63-2002" || d.format == "IES LM-63-2019";
    const double scale = multiplier * ballast * (future_use ? 1.0 : blpf);
    d.lamp_lumens = lumens_per_lamp > 0 ? lamps * lumens_per_lamp : 0;

    d.gamma_deg = angles(nv, "vertical");
    if (!(d.gamma_deg.front() == 0 || d.gamma_deg.front() == 90) ||
        !(d.gamma_deg.back() == 90 || d.gamma_deg.back() == 180)) {
      fail(angle_lines_.back(),
           "type C vertical angles must start at 0 or 90 and end at 90 or 180, got " +
               format_number(d.gamma_deg.front()) + " to " + format_number(d.gamma_deg.back()));
    }
    std::vector<double> h = angles(nh, "horizontal");
    const int hline = angle_lines_.back();
    Fold f = Fold::none;
    if (h.front() != 0) {
      fail(hline, "the first horizontal angle must be 0, got " + format_number(h.front()) +
                      " (the 1991 90..270 form is not supported)");
    }
    const double last = h.back();
    if (nh == 1) {
      f = Fold::rotational;
    } else if (last == 90) {
      f = Fold::quadrant;
    } else if (last == 180) {
      f = Fold::c0_c180;
    } else if (last > 180 && last <= 360) {
      f = Fold::none;
    } else {
      fail(hline, "the last horizontal angle must be 0, 90, 180 or above 180 up to 360, got " +
                      format_number(last));
    }
    std::vector<std::vector<double>> rows(static_cast<size_t>(nh));
    for (auto& row : rows) {
      row.resize(static_cast<size_t>(nv));
      for (double& v : row) {
        const Token& t = peek();
        v = number("a candela value") * scale;
        if (v < 0) fail(t.line, "candela value " + std::string(t.text) + " is negative");
      }
    }
    if (next_ < tokens_.size()) {
      fail(tokens_[next_].line, "unexpected '" + std::string(tokens_[next_].text.substr(0, 40)) +
                                    "' after the last candela value (" + std::to_string(nh) +
                                    " x " + std::to_string(nv) + " expected)");
    }
    // The 360 plane of a full set is the 0 plane again; it is dropped and put back by expand.
    if (f == Fold::none && last == 360) {
      h.pop_back();
      rows.pop_back();
    }
    expand(d, h, rows, f);
    return d;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(file_, line, message);
  }

  static std::vector<std::pair<std::string_view, int>> split_lines(const std::string& text) {
    std::vector<std::pair<std::string_view, int>> lines;
    size_t start = 0;
    int line = 1;
    while (start <= text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      lines.push_back({std::string_view(text).substr(start, end - start), line});
      ++line;
      start = end + 1;
    }
    return lines;
  }

  void tokenize(const std::vector<std::pair<std::string_view, int>>& lines, size_t from) {
    for (size_t i = from; i < lines.size(); ++i) {
      for (std::string_view t : detail::split_blanks(lines[i].first)) {
        // Commas separate numbers in some files, as blanks do.
        size_t s = 0;
        while (s <= t.size()) {
          size_t e = t.find(',', s);
          if (e == std::string_view::npos) e = t.size();
          if (e > s) tokens_.push_back({t.substr(s, e - s), lines[i].second});
          s = e + 1;
        }
      }
    }
  }

  /// The tilt block: lamp-to-luminaire geometry (1..3), the number of pairs, the tilt
  /// angles (increasing, within [0, 180]) and their multiplying factors (finite, >= 0).
  void read_tilt(IntensityDistribution& d) {
    d.tilt_geometry = static_cast<int>(integer("the lamp-to-luminaire geometry", 1, 3));
    const long long n = integer("the number of tilt angles", 1, kMaxAngles);
    if (static_cast<long long>(tokens_.size() - next_) < 2 * n) {
      fail(last_line_, "the file ends inside the tilt block (" + std::to_string(n) +
                           " angles and factors expected, " + std::to_string(tokens_.size() - next_) +
                           " numbers left)");
    }
    d.tilt_angles_deg.assign(static_cast<size_t>(n), 0.0);
    d.tilt_factors.assign(static_cast<size_t>(n), 0.0);
    for (size_t i = 0; i < d.tilt_angles_deg.size(); ++i) {
      const int line = peek().line;
      const double a = d.tilt_angles_deg[i] = number("a tilt angle");
      if (a < 0 || a > 180) fail(line, "tilt angle " + format_number(a) + " is outside [0, 180]");
      if (i > 0 && !(a > d.tilt_angles_deg[i - 1])) {
        fail(line, "tilt angles must increase: " + format_number(a) + " follows " +
                       format_number(d.tilt_angles_deg[i - 1]));
      }
    }
    for (double& f : d.tilt_factors) {
      const int line = peek().line;
      f = number("a tilt multiplying factor");
      if (f < 0) fail(line, "tilt multiplying factor " + format_number(f) + " is negative");
    }
  }

  const Token& peek() {
    if (next_ >= tokens_.size()) {
      static const Token end{"", 0};
      return end;
    }
    return tokens_[next_];
  }

  const Token& take(const std::string& what) {
    if (next_ >= tokens_.size()) {
      fail(last_line_, "the file ends before " + what + " (" + std::to_string(tokens_.size()) +
                           " numbers after TILT= at line " + std::to_string(tilt_line_) + ")");
    }
    return tokens_[next_++];
  }

  double number(const std::string& what) {
    const Token& t = take(what);
    const std::optional<double> v = detail::parse_double(t.text);
    if (!v) fail(t.line, "'" + std::string(t.text.substr(0, 40)) + "' is not a number (" + what + ")");
    if (!std::isfinite(*v)) fail(t.line, what + " must be finite, got " + std::string(t.text));
    return *v;
  }

  double positive(const std::string& what) {
    const int line = peek().line;
    const double v = number(what);
    if (!(v > 0)) fail(line, what + " must be > 0, got " + format_number(v));
    return v;
  }

  long long integer(const std::string& what, long long lo, long long hi) {
    const int line = peek().line;
    const double v = number(what);
    if (v != std::floor(v)) fail(line, what + " must be an integer, got " + format_number(v));
    if (v < lo || v > hi) {
      fail(line, what + " must be between " + std::to_string(lo) + " and " + std::to_string(hi) +
                     ", got " + format_number(v));
    }
    return static_cast<long long>(v);
  }

  std::vector<double> angles(long long n, const std::string& which) {
    if (static_cast<long long>(tokens_.size() - next_) < n) {
      // Report it where the numbers run out, not after allocating for a corrupt count.
      fail(last_line_, "the file ends inside the " + which + " angles (" + std::to_string(n) +
                           " expected, " + std::to_string(tokens_.size() - next_) +
                           " numbers left)");
    }
    std::vector<double> a(static_cast<size_t>(n));
    angle_lines_.clear();
    for (long long i = 0; i < n; ++i) {
      const int line = peek().line;
      a[static_cast<size_t>(i)] = number("a " + which + " angle");
      angle_lines_.push_back(line);
      if (a[static_cast<size_t>(i)] < 0 || a[static_cast<size_t>(i)] > 360) {
        fail(line, which + " angle " + format_number(a[static_cast<size_t>(i)]) +
                       " is outside [0, 360]");
      }
      if (i > 0 && !(a[static_cast<size_t>(i)] > a[static_cast<size_t>(i - 1)])) {
        fail(line, which + " angles must increase: " + format_number(a[static_cast<size_t>(i)]) +
                       " follows " + format_number(a[static_cast<size_t>(i - 1)]));
      }
    }
    if (which == "vertical" && a.back() > 180) {
      fail(angle_lines_.back(), "vertical angle " + format_number(a.back()) + " is above 180");
    }
    return a;
  }

  const std::string& text_;
  const std::string& file_;
  std::vector<Token> tokens_;
  size_t next_ = 0;
  int last_line_ = 0;
  int tilt_line_ = 0;
  std::vector<int> angle_lines_;
};

// --- EULUMDAT -------------------------------------------------------------------------

class LdtReader {
 public:
  LdtReader(const std::string& text, const std::string& file) : file_(file) {
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string_view l = std::string_view(text).substr(start, end - start);
      lines_.push_back(detail::trim_blanks(l));
      start = end + 1;
    }
  }

  IntensityDistribution read() {
    IntensityDistribution d;
    d.file = file_;
    d.format = "EULUMDAT";
    text("the company identification");                       // 1
    integer("Ityp (the type indicator)", 0, 3);              // 2
    const int isym_line = line_ + 1;
    const long long isym = integer("Isym (the symmetry indicator)", 0, 4);  // 3
    const int mc_line = line_ + 1;
    const long long mc = integer("Mc (the number of C planes)", 1, kMaxAngles);  // 4
    number("Dc (the distance between C planes)");           // 5
    const long long ng = integer("Ng (the number of intensities per C plane)", 2, kMaxAngles);  // 6
    number("Dg (the distance between gamma angles)");       // 7
    text("the measurement report number");                   // 8
    d.name = std::string(text("the luminaire name"));        // 9
    for (const char* what : {"the luminaire number", "the file name", "the date/user"}) text(what);
    for (const char* what :
         {"the luminaire's length", "the luminaire's width", "the luminaire's height",
          "the luminous area's length", "the luminous area's width",
          "the luminous area's height at C0", "at C90", "at C180", "at C270",
          "the downward flux fraction"})
      number(what);                                          // 13..22
    const double lorl = number("LORL (the light output ratio)");  // 23
    if (lorl < 0 || lorl > 100) fail(line_, "LORL must be a percentage in [0, 100], got " + format_number(lorl));
    d.light_output_ratio = lorl / 100;
    const double cfli = positive("the conversion factor for luminous intensities");  // 24
    number("the tilt during measurement");                  // 25
    const long long sets = integer("the number of lamp sets", 1, 1000);  // 26
    double flux1 = 0;
    for (long long s = 0; s < sets; ++s) {
      const int lamps_line = line_ + 1;
      const long long lamps = integer("the number of lamps", -kMaxAngles, kMaxAngles);  // 26a
      if (lamps == 0) fail(lamps_line, "the number of lamps must not be 0");
      text("the lamp type");                                 // 26b
      const double flux = positive("the lamps' total luminous flux");  // 26c
      if (s == 0) flux1 = flux;
      text("the colour temperature");                        // 26d
      text("the colour rendering index");                    // 26e
      number("the wattage");                                 // 26f
    }
    d.lamp_lumens = flux1;
    for (int k = 0; k < 10; ++k) number("a direct ratio");  // 27
    if ((isym == 2 && mc % 2 != 0) || ((isym == 3 || isym == 4) && mc % 4 != 0)) {
      fail(mc_line, "Mc = " + std::to_string(mc) + " does not fit Isym = " + std::to_string(isym) +
                        " (Isym 2 needs an even Mc, 3 and 4 a multiple of 4)");
    }
    std::vector<double> c(static_cast<size_t>(std::min<long long>(mc, remaining())));
    if (static_cast<long long>(c.size()) < mc) ends("the C angles");
    for (size_t i = 0; i < c.size(); ++i) {
      c[i] = number("a C angle");
      if (i == 0 && c[i] != 0) fail(line_, "the first C angle must be 0, got " + format_number(c[i]));
      if (!(c[i] >= 0 && c[i] < 360)) fail(line_, "C angle " + format_number(c[i]) + " is outside [0, 360)");
      if (i > 0 && !(c[i] > c[i - 1])) {
        fail(line_, "C angles must increase: " + format_number(c[i]) + " follows " + format_number(c[i - 1]));
      }
    }
    if (static_cast<long long>(remaining()) < ng) ends("the gamma angles");
    d.gamma_deg.resize(static_cast<size_t>(ng));
    for (size_t j = 0; j < d.gamma_deg.size(); ++j) {
      const double g = d.gamma_deg[j] = number("a gamma angle");
      if (j == 0 && g != 0) fail(line_, "the first gamma angle must be 0, got " + format_number(g));
      if (j > 0 && !(g > d.gamma_deg[j - 1])) {
        fail(line_, "gamma angles must increase: " + format_number(g) + " follows " +
                        format_number(d.gamma_deg[j - 1]));
      }
      if (j + 1 == d.gamma_deg.size() && g != 90 && g != 180) {
        fail(line_, "the last gamma angle must be 90 or 180, got " + format_number(g));
      }
    }
    // The planes published (EULUMDAT's Mc1..Mc2, 1-based, wrapping past Mc for Isym 3).
    long long mc1 = 1, mc2 = mc;
    Fold f = Fold::none;
    switch (isym) {
      case 1: mc2 = 1; f = Fold::rotational; break;
      case 2: mc2 = mc / 2 + 1; f = Fold::c0_c180; break;
      case 3: mc1 = 3 * mc / 4 + 1; mc2 = mc1 + mc / 2; f = Fold::c90_c270; break;
      case 4: mc2 = mc / 4 + 1; f = Fold::quadrant; break;
      default: break;
    }
    std::vector<double> published;
    for (long long k = mc1; k <= mc2; ++k) published.push_back(c[static_cast<size_t>((k - 1) % mc)]);
    // Each published plane must be the one its symmetry says (C180 for Isym 2, ...).
    const double expect_last = isym == 2 ? 180 : isym == 3 ? 90 : isym == 4 ? 90 : published.back();
    if (published.back() != expect_last || (isym == 3 && published.front() != 270)) {
      fail(isym_line, "Isym = " + std::to_string(isym) + " publishes C planes " +
                          format_number(published.front()) + " to " + format_number(published.back()) +
                          " of the C angles listed; expected " +
                          (isym == 3 ? std::string("270 to 90") : "0 to " + format_number(expect_last)));
    }
    const long long count = static_cast<long long>(published.size()) * ng;
    if (remaining() < count) ends("the luminous intensities (" + std::to_string(count) + " expected)");
    const double to_cd = flux1 / 1000 * cfli;
    std::vector<std::vector<double>> rows(published.size(), std::vector<double>(static_cast<size_t>(ng)));
    for (auto& row : rows) {
      for (double& v : row) {
        v = number("a luminous intensity");
        if (v < 0) fail(line_, "luminous intensity " + format_number(v) + " is negative");
        v *= to_cd;
      }
    }
    for (size_t i = line_; i < lines_.size(); ++i) {
      if (!lines_[i].empty()) {
        fail(static_cast<int>(i + 1), "unexpected '" + std::string(lines_[i].substr(0, 40)) +
                                          "' after the last luminous intensity");
      }
    }
    expand(d, published, rows, f);
    return d;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(file_, line, message);
  }
  [[noreturn]] void ends(const std::string& what) const {
    fail(static_cast<int>(lines_.size()), "the file ends inside " + what + " (" +
                                              std::to_string(lines_.size()) + " lines)");
  }
  long long remaining() const { return static_cast<long long>(lines_.size()) - line_; }

  std::string_view text(const std::string& what) {
    if (line_ >= static_cast<int>(lines_.size())) ends(what + " (line " + std::to_string(line_ + 1) + ")");
    return lines_[static_cast<size_t>(line_++)];
  }

  double number(const std::string& what) {
    const std::string_view t = text(what);
    std::optional<double> v = detail::parse_double(t);
    if (!v && t.find(',') != std::string_view::npos) {  // a decimal comma ("0,5")
      std::string dot(t);
      std::replace(dot.begin(), dot.end(), ',', '.');
      v = detail::parse_double(dot);
    }
    if (!v) fail(line_, "'" + std::string(t.substr(0, 40)) + "' is not a number (" + what + ")");
    if (!std::isfinite(*v)) fail(line_, what + " must be finite, got " + std::string(t));
    return *v;
  }

  double positive(const std::string& what) {
    const double v = number(what);
    if (!(v > 0)) fail(line_, what + " must be > 0, got " + format_number(v));
    return v;
  }

  long long integer(const std::string& what, long long lo, long long hi) {
    const double v = number(what);
    if (v != std::floor(v)) fail(line_, what + " must be an integer, got " + format_number(v));
    if (v < lo || v > hi) {
      fail(line_, what + " must be between " + std::to_string(lo) + " and " + std::to_string(hi) +
                      ", got " + format_number(v));
    }
    return static_cast<long long>(v);
  }

  const std::string& file_;
  std::vector<std::string_view> lines_;
  int line_ = 0;  ///< lines read so far: the last one read is line_ (1-based)
};

}  // namespace

IntensityDistribution parse_ies(const std::string& text, const std::string& file) {
  IntensityDistribution d = IesReader(text, file).read();
  check_distribution(d);
  return d;
}

IntensityDistribution parse_ldt(const std::string& text, const std::string& file) {
  IntensityDistribution d = LdtReader(text, file).read();
  check_distribution(d);
  return d;
}

IntensityDistribution read_ies(const std::filesystem::path& path) {
  return parse_ies(detail::read_text_file(path, path.string(), 0, "IES file"), path.string());
}

IntensityDistribution read_ldt(const std::filesystem::path& path) {
  return parse_ldt(detail::read_text_file(path, path.string(), 0, "EULUMDAT file"), path.string());
}

IntensityDistribution read_luminaire(const std::filesystem::path& path) {
  const std::string ext = core::lower_extension(path);
  if (ext == ".ies") return read_ies(path);
  if (ext == ".ldt") return read_ldt(path);
  throw InputError(path.string(), 0,
                   "unsupported luminaire format '" + path.extension().string() +
                       "' (expected .ies, IES LM-63, or .ldt, EULUMDAT)");
}

double intensity_cd(const IntensityDistribution& d, double c_deg, double gamma_deg) {
  const std::vector<double>& g = d.gamma_deg;
  if (g.empty() || d.c_deg.size() < 2) return 0;
  if (!(gamma_deg >= g.front() - kAngleEps && gamma_deg <= g.back() + kAngleEps)) return 0;
  gamma_deg = std::clamp(gamma_deg, g.front(), g.back());
  double c = std::fmod(c_deg, 360.0);
  if (c < 0) c += 360;
  if (!std::isfinite(c)) return 0;
  auto bracket = [](const std::vector<double>& a, double x, double& t) {
    size_t i = static_cast<size_t>(std::upper_bound(a.begin(), a.end(), x) - a.begin());
    i = std::clamp<size_t>(i, 1, a.size() - 1) - 1;
    const double w = a[i + 1] - a[i];
    t = w > 0 ? std::clamp((x - a[i]) / w, 0.0, 1.0) : 0.0;
    return i;
  };
  if (g.size() == 1) return 0;
  double tc, tg;
  const size_t i = bracket(d.c_deg, c, tc);
  const size_t j = bracket(g, gamma_deg, tg);
  const auto& a = d.candela[i];
  const auto& b = d.candela[i + 1];
  const double lo = a[j] + tg * (a[j + 1] - a[j]);
  const double hi = b[j] + tg * (b[j + 1] - b[j]);
  return lo + tc * (hi - lo);
}

double distribution_lumens(const IntensityDistribution& d) {
  // Integrate over C first: linear between planes, so each plane's weight is half the
  // widths beside it (radians). Then over gamma, linear within each interval, times
  // sin(gamma): int_{g0}^{g1} (a + b (x - g0)) sin x dx in closed form.
  const size_t nc = d.c_deg.size(), ng = d.gamma_deg.size();
  if (nc < 2 || ng < 2) return 0;
  std::vector<double> mean(ng, 0.0);  // int I dC over the full circle, at each gamma
  for (size_t i = 0; i + 1 < nc; ++i) {
    const double w = (d.c_deg[i + 1] - d.c_deg[i]) * kPi / 180;
    for (size_t j = 0; j < ng; ++j) mean[j] += 0.5 * w * (d.candela[i][j] + d.candela[i + 1][j]);
  }
  double flux = 0;
  for (size_t j = 0; j + 1 < ng; ++j) {
    const double g0 = d.gamma_deg[j] * kPi / 180, g1 = d.gamma_deg[j + 1] * kPi / 180;
    const double h = g1 - g0;
    if (!(h > 0)) continue;
    const double b = (mean[j + 1] - mean[j]) / h;
    const double i0 = std::cos(g0) - std::cos(g1);                           // int sin
    const double i1 = -h * std::cos(g1) + std::sin(g1) - std::sin(g0);       // int (x-g0) sin
    flux += mean[j] * i0 + b * i1;
  }
  return flux;
}

double tilt_factor(const IntensityDistribution& d, double tilt_deg) {
  const std::vector<double>& a = d.tilt_angles_deg;
  const std::vector<double>& f = d.tilt_factors;
  if (a.empty() || f.size() != a.size()) return 1;
  if (!(tilt_deg > a.front())) return f.front();
  if (!(tilt_deg < a.back())) return f.back();
  const size_t i = static_cast<size_t>(std::upper_bound(a.begin(), a.end(), tilt_deg) - a.begin()) - 1;
  const double t = (tilt_deg - a[i]) / (a[i + 1] - a[i]);
  return f[i] + t * (f[i + 1] - f[i]);
}

void check_distribution(const IntensityDistribution& d) {
  const std::string& f = d.file;
  auto fail = [&](const std::string& m) { throw InputError(f, 0, "intensity distribution: " + m); };
  if (d.c_deg.size() < 2 || d.c_deg.front() != 0 || d.c_deg.back() != 360)
    fail("the C planes must run from 0 to 360");
  if (d.gamma_deg.size() < 2) fail("at least 2 gamma angles are needed");
  if (d.candela.size() != d.c_deg.size()) fail("one row of candela per C plane is needed");
  for (size_t i = 1; i < d.c_deg.size(); ++i)
    if (!(d.c_deg[i] > d.c_deg[i - 1])) fail("C angles must increase");
  for (size_t j = 0; j < d.gamma_deg.size(); ++j) {
    if (!(d.gamma_deg[j] >= 0 && d.gamma_deg[j] <= 180)) fail("gamma angles must lie in [0, 180]");
    if (j > 0 && !(d.gamma_deg[j] > d.gamma_deg[j - 1])) fail("gamma angles must increase");
  }
  if (d.tilt_angles_deg.size() != d.tilt_factors.size()) fail("one tilt factor per tilt angle is needed");
  for (size_t i = 0; i < d.tilt_factors.size(); ++i) {
    if (!(d.tilt_factors[i] >= 0 && std::isfinite(d.tilt_factors[i]))) fail("tilt factors must be finite and >= 0");
    if (!(d.tilt_angles_deg[i] >= 0 && d.tilt_angles_deg[i] <= 180)) fail("tilt angles must lie in [0, 180]");
    if (i > 0 && !(d.tilt_angles_deg[i] > d.tilt_angles_deg[i - 1])) fail("tilt angles must increase");
  }
  for (const auto& row : d.candela) {
    if (row.size() != d.gamma_deg.size()) fail("one candela value per gamma angle is needed");
    for (double v : row)
      if (!(v >= 0 && std::isfinite(v))) fail("candela values must be finite and >= 0");
  }
}

}  // namespace rad::meshing
