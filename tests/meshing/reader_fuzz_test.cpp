// The reader fuzz set: for every input reader a few small valid seed files and
// deterministic mutations of each (truncations, byte flips, inserted random bytes,
// duplicated chunks, numbers replaced by nan/inf/1e400/-0/huge integers; fixed seeds).
// Every case must either load -- and then validate_scene passes or throws InputError --
// or throw InputError whose message names one of the case's files: never another
// exception, a crash or a hang (CI runs this under ASan+UBSan, so memory errors fail it).
// A new reader joins the set with one entry in readers() below.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <random>

#include "gltf_test_util.h"
#include "meshing_test_util.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/mesh_formats.h"
#include "rad/meshing/probe_points.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

struct Reader {
  std::string name;
  std::string file;                 ///< the name the mutated seed is written under
  std::vector<std::string> seeds;   ///< valid contents of `file`
  std::vector<std::pair<std::string, std::string>> companions;  ///< other files, unmutated
  std::function<void(const fs::path& file)> load;  ///< may throw InputError only
  bool binary = false;             ///< numbers are replaced as 4-byte words, not as text
};

Material grey() { return Material{"grey", {0.5, 0.5, 0.5}, {}}; }

/// Loads a mesh the reader way, then validates it as load_scene would.
std::function<void(const fs::path&)> mesh_loader(
    std::function<void(const fs::path&, Scene&)> read) {
  return [read](const fs::path& p) {
    Scene s;
    s.source = p.string();
    read(p, s);
    validate_scene(s);
  };
}

const std::string kPlyHead =
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
    "element face 2\nproperty list uchar int vertex_indices\nend_header\n";

std::string binary_ply(bool big) {
  std::string out = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment fuzz seed\n" + kPlyHead;
  auto put = [&](const void* p, size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big) std::reverse(b.begin(), b.end());
    out += b;
  };
  const float v[4][3] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};
  for (const auto& p : v) {
    for (float c : p) put(&c, 4);
    out += char(7);
  }
  out += char(4);
  for (int32_t i : {0, 1, 2, 3}) put(&i, 4);
  out += char(3);
  for (int32_t i : {0, 2, 1}) put(&i, 4);
  return out;
}

std::vector<Reader> readers() {
  const std::string obj =
      "# seed\nmtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\nvt 0 0\nvn 0 1 0\n"
      "o floor\nusemtl grey\nf 1/1/1 4/1/1 3/1/1 2/1/1\ng wall\nf -6 -5 \\\n -1 -2\n";
  const std::string obj2 = "v 0 0 0\nv 2 0 0\nv 2 0 2\nv 1 0 1\nv 0 0 2\nf 1 5 4 3 2\n";
  const std::string mtl = "newmtl grey\nKd 0.5 0.5 0.5\nKe 0 0 0\nillum 1\nnewmtl lamp\nKd 0.1\nKe 3 2 1\n";
  const std::string toml =
      "unit = \"mm\"\n[[mesh]]\nfile = \"box.obj\"\ntranslate = [1, 2, 3]\nscale = [1, 2, 1]\n"
      "rotate_deg = [0, 90, 0]\n[[mesh]]\nfile = \"t.ply\"\nunit = \"cm\"\nsurface = \"tri\"\n"
      "material = { reflectance = [0.2, 0.3, 0.4], emission = [1, 1, 1] }\n"
      "[[light]]\nposition = [0.5, 2, 0.5]\npower_W = 10\ncolor = [1, 0.5, 0.25]\n"
      "[[light]]\nposition = [0, 3, 0]\npower_W = 1\nspot_direction = [0, -1, 0]\n"
      "spot_inner_deg = 20\nspot_outer_deg = 30\n"
      "[[camera]]\nname = \"c\"\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov_deg = 40\n"
      "[meshing]\npatch_size = 0.5\nelement_size = 0.25\n[solver]\ntolerance = 1e-3\n"
      "max_iterations = 100\nvisibility_rays = 4\n";
  const std::string box = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\ng floor\nf 1 4 3 2\n";
  const std::string tri_ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 1\nproperty list uchar int vertex_index\n"
                              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  test::GltfParts lit;
  lit.nodes = R"([{"name":"root","translation":[0,2,0],"rotation":[0,0,0,1],"children":[1,2]},)"
              R"({"mesh":0,"scale":[2,2,2]},{"name":"lamp","matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0.5,1,0.5,1],)"
              R"("extensions":{"KHR_lights_punctual":{"light":0}}}])";
  lit.materials = R"([{"name":"m","pbrMetallicRoughness":{"baseColorFactor":[0.5,0.25,0.125,1]},)"
                  R"("emissiveFactor":[1,0.5,0],"extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":2}}}])";
  lit.extra = R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"point","color":[1,0.5,0.25],"intensity":5}]}},)";
  test::GltfParts strip;
  strip.mode = "5";
  const std::string ascii_stl =
      "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\n"
      "endfacet\nendsolid s\n";
  const std::vector<std::vector<float>> tris = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}};

  const std::string ies =
      "IESNA:LM-63-2002\n[TEST] fuzz\n[LUMINAIRE] seed\nTILT=NONE\n1 1000 2.0 3 3 1 2 0.1 0.1 0\n"
      "0.9 1.0 20\n0 45 90\n0 90 180\n100 80 20\n50 40 10\n30 20 0\n";
  const std::string ies_full =
      "IESNA:LM-63-1995\nTILT=INCLUDE\n1\n3\n0 45 90\n1 0.9 0.7\n1 -1 1 2 4 1 2 0 0 0\n1 1 0\n0 90\n0, 90, 180, 270\n100 0\n200 0\n300 0\n400 0\n";
  auto ldt_text = [](int isym, int rows) {
    std::string t = "fuzz\n1\n" + std::to_string(isym) + "\n4\n90\n3\n45\nr\nseed\nL\nf.ldt\nd\n";
    for (int k = 0; k < 9; ++k) t += "10\n";
    t += "100\n75\n1.0\n0\n1\n1\nLED\n2000\n4000K\n80\n20\n";
    for (int k = 0; k < 10; ++k) t += "0.5\n";
    t += "0\n90\n180\n270\n0\n45\n90\n";
    for (int k = 0; k < rows * 3; ++k) t += std::to_string(100 - 5 * k) + "\n";
    return t;
  };
  const std::string lum_toml = "[[mesh]]\nfile = \"box.obj\"\n[[luminaire]]\nfile = \"l.ies\"\n"
                               "position = [0.5, 2, 0.5]\naim = [0, -1, 0.2]\nrotate_deg = 30\n"
                               "tilt_deg = 10\nmultiplier = 2\ncolor = [1, 0.9, 0.8]\n"
                               "[[light]]\nposition = [0, 1, 0]\nlumens = 500\n"
                               "[[light]]\nposition = [0, 1, 0]\ncandela = 50\nspot_direction = [0, -1, 0]\n"
                               "spot_outer_deg = 30\n";
  auto scene_loader = [](const fs::path& p) { validate_scene(load_scene(p)); };
  auto luminaire_loader = [](const fs::path& p) { check_distribution(read_luminaire(p)); };
  auto ply = mesh_loader([](const fs::path& p, Scene& s) { load_ply(p, s, nullptr, grey(), ""); });
  auto stl = mesh_loader([](const fs::path& p, Scene& s) { load_stl(p, s, nullptr, grey(), ""); });
  return {
      {"OBJ", "m.obj", {obj, obj2}, {{"m.mtl", mtl}}, scene_loader},
      {"MTL", "m.mtl", {mtl}, {{"m.obj", obj}},
       [](const fs::path& p) { validate_scene(load_scene(p.parent_path() / "m.obj")); }},
      {"TOML", "s.toml", {toml}, {{"box.obj", box}, {"t.ply", tri_ply}}, scene_loader},
      {"glTF", "m.gltf", {test::gltf_embedded(lit), test::gltf_embedded(strip)}, {}, scene_loader},
      {"GLB", "m.glb", {test::glb_file(lit), test::glb_file()}, {}, scene_loader, true},
      {"PLY ascii", "m.ply",
       {tri_ply, "ply\nformat ascii 1.0\n" + kPlyHead + "0 0 0 1\n0 0 1 2\n1 0 1 3\n1 0 0 4\n4 0 1 2 3\n3 0 2 1\n"},
       {}, ply},
      {"PLY binary", "m.ply", {binary_ply(false), binary_ply(true)}, {}, ply, true},
      {"STL ascii", "m.stl", {ascii_stl}, {}, stl},
      {"STL binary", "m.stl", {test::binary_stl(tris), test::binary_stl(tris, "solid in a binary header")}, {}, stl, true},
      {"IES", "l.ies", {ies, ies_full}, {}, luminaire_loader},
      {"EULUMDAT", "l.ldt", {ldt_text(4, 2), ldt_text(3, 3), ldt_text(0, 4)}, {}, luminaire_loader},
      {"TOML luminaire", "s.toml", {lum_toml}, {{"box.obj", box}, {"l.ies", ies}}, scene_loader},
      {"IES in a scene", "l.ies", {ies}, {{"box.obj", box}, {"s.toml", lum_toml}},
       [](const fs::path& p) { validate_scene(load_scene(p.parent_path() / "s.toml")); }},
      {"probe CSV", "p.csv", {"x,y,z,nx,ny,nz\n0,0,0,0,1,0\n# c\n\n 1 , 2 , 3 , 0 , 0 , -1\n"}, {},
       [](const fs::path& p) { read_probe_points(p); }},
  };
}

/// The mutations of one seed, each with a description for the failure message.
std::vector<std::pair<std::string, std::string>> mutations(const std::string& seed, bool binary,
                                                           uint32_t rng_seed) {
  std::mt19937 rng(rng_seed);
  auto pick = [&](size_t n) { return n == 0 ? size_t(0) : size_t(rng() % n); };
  std::vector<std::pair<std::string, std::string>> out;
  const size_t n = seed.size();
  for (int i = 0; i < 40; ++i) {
    const size_t len = n * i / 40 + pick(3);
    if (len < n) out.push_back({"truncated to " + std::to_string(len), seed.substr(0, len)});
  }
  for (int i = 0; i < 40; ++i) {
    std::string s = seed;
    const size_t at = pick(n);
    s[at] = char(s[at] ^ char(1 + pick(255)));
    out.push_back({"byte " + std::to_string(at) + " flipped", s});
  }
  for (int i = 0; i < 30; ++i) {
    std::string s = seed, junk;
    for (size_t k = 1 + pick(8); k > 0; --k) junk += char(pick(256));
    const size_t at = pick(n + 1);
    s.insert(at, junk);
    out.push_back({std::to_string(junk.size()) + " random bytes inserted at " + std::to_string(at), s});
  }
  for (int i = 0; i < 20; ++i) {
    std::string s = seed;
    const size_t a = pick(n), len = 1 + pick(std::min<size_t>(64, n - a));
    const size_t at = pick(n + 1);
    s.insert(at, seed.substr(a, len));
    out.push_back({"bytes " + std::to_string(a) + "+" + std::to_string(len) + " duplicated at " +
                       std::to_string(at), s});
  }
  static const char* texts[] = {"nan", "inf", "-inf", "1e400", "-0", "99999999999999999999",
                                "-2147483649", "4294967296", "0", "-1"};
  static const uint32_t words[] = {0x7fc00000u, 0x7f800000u, 0xff800000u, 0xffffffffu,
                                   0x7fffffffu, 0x80000000u, 0x00000000u, 0x80000001u};
  if (binary) {
    for (int i = 0; i < 40 && n >= 4; ++i) {
      std::string s = seed;
      const size_t at = pick(n / 4) * 4;
      const uint32_t w = words[pick(std::size(words))];
      std::memcpy(&s[at], &w, 4);
      out.push_back({"word at byte " + std::to_string(at) + " set to " + std::to_string(w), s});
    }
  }
  // Numbers in the text (also in a binary file's header or a glTF's JSON).
  std::vector<std::pair<size_t, size_t>> numbers;
  for (size_t i = 0; i < n;) {
    if (std::isdigit(static_cast<unsigned char>(seed[i]))) {
      size_t j = i;
      while (j < n && (std::isdigit(static_cast<unsigned char>(seed[j])) || seed[j] == '.')) ++j;
      numbers.push_back({i, j - i});
      i = j;
    } else {
      ++i;
    }
  }
  for (int i = 0; i < 40 && !numbers.empty(); ++i) {
    const auto [at, len] = numbers[pick(numbers.size())];
    const char* t = texts[pick(std::size(texts))];
    std::string s = seed;
    s.replace(at, len, t);
    out.push_back({"number at " + std::to_string(at) + " replaced by " + t, s});
  }
  return out;
}

TEST(ReaderFuzz, EveryCaseLoadsOrThrowsInputErrorNamingTheFile) {
  const auto start = std::chrono::steady_clock::now();
  uint32_t rng_seed = 20261217;
  for (const Reader& reader : readers()) {
    ScratchDir dir;
    for (const auto& [name, text] : reader.companions) dir.write(name, text);
    int cases = 0, loaded = 0;
    for (size_t k = 0; k < reader.seeds.size(); ++k) {
      // The seed itself must load: otherwise its mutations test nothing.
      const fs::path seed_path = dir.write(reader.file, reader.seeds[k]);
      EXPECT_NO_THROW(reader.load(seed_path)) << reader.name << " seed " << k;
      for (const auto& [what, text] : mutations(reader.seeds[k], reader.binary, rng_seed++)) {
        const fs::path path = dir.write(reader.file, text);
        ++cases;
        try {
          reader.load(path);
          ++loaded;
        } catch (const InputError& e) {
          // The message names one of this case's files (the mutated one or a companion).
          const std::string message = e.what();
          EXPECT_NE(message.find(dir.path().string()), std::string::npos)
              << reader.name << " seed " << k << ", " << what << ": " << message;
        } catch (const std::exception& e) {
          ADD_FAILURE() << reader.name << " seed " << k << ", " << what
                        << ": not an InputError: " << e.what();
        }
      }
    }
    // A few hundred cases per reader, and mutations that do not all fail the same way.
    EXPECT_GE(cases, 150) << reader.name;
    EXPECT_LT(loaded, cases) << reader.name;
    std::printf("%-11s %4d cases, %4d loaded, %.2f s so far\n", reader.name.c_str(), cases, loaded,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Measured 0.7 s alone and 8 s on a loaded machine (release), 6 s under ASan+UBSan:
  // a minute means a reader went quadratic or nearly hangs, not a slow machine.
  std::printf("fuzz set: %.2f s\n", seconds);
  EXPECT_LT(seconds, 60.0);
}

}  // namespace
}  // namespace rad::meshing
