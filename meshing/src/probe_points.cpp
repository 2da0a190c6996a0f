#include "rad/meshing/probe_points.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "rad/meshing/input_error.h"

namespace rad::meshing {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Quotes at most 24 characters of a field in a message.
std::string shown(const std::string& s) { return "'" + (s.size() > 24 ? s.substr(0, 24) + "..." : s) + "'"; }

}  // namespace

std::vector<ProbePointRow> read_probe_points(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(file, 0, "not found or not a regular file");
  std::ifstream in(path);
  if (!in) throw InputError(file, 0, "cannot open for reading");
  std::vector<ProbePointRow> rows;
  std::string line;
  int number = 0;
  static const char* kNames[6] = {"x", "y", "z", "nx", "ny", "nz"};
  while (std::getline(in, line)) {
    ++number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(t);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(trim(f));
    if (!t.empty() && t.back() == ',') fields.push_back("");
    if (rows.empty() && fields.size() == 6 && fields[0] == "x" && fields[1] == "y" && fields[2] == "z" &&
        fields[3] == "nx" && fields[4] == "ny" && fields[5] == "nz")
      continue;  // the header
    if (fields.size() != 6)
      throw InputError(file, number, "expected 6 comma-separated numbers x,y,z,nx,ny,nz, found " +
                                         std::to_string(fields.size()) + " fields");
    double v[6];
    for (int k = 0; k < 6; ++k) {
      std::size_t used = 0;
      bool ok = !fields[k].empty();
      if (ok) {
        try {
          v[k] = std::stod(fields[k], &used);
        } catch (...) {
          ok = false;
        }
      }
      if (!ok || used != fields[k].size() || !std::isfinite(v[k]))
        throw InputError(file, number, std::string(kNames[k]) + " = " + shown(fields[k]) + " is not a finite number");
    }
    ProbePointRow r;
    r.position = {v[0], v[1], v[2]};
    r.normal = {v[3], v[4], v[5]};
    r.line = number;
    const double n2 = dot(r.normal, r.normal);
    if (!(n2 > 0) || !std::isfinite(n2)) throw InputError(file, number, "the normal (nx,ny,nz) must be non-zero, with a finite length");
    rows.push_back(r);
  }
  if (in.bad()) throw InputError(file, 0, "read error");
  if (rows.empty()) throw InputError(file, 0, "no points (expected rows x,y,z,nx,ny,nz)");
  return rows;
}

}  // namespace rad::meshing
