// test_mesh_io.cpp — host_tools' loader (slicegrasp::hostio::load_points) on the
// bundled objects, on assimp's sample models (meshes and point clouds in OBJ,
// PLY, OFF, STL), on every file of assimp's invalid/ directory, and on small
// broken files written here. Every failure must be a LoadError whose message
// names the file; nothing may crash or hang.
//
// SLICEGRASP_SOURCE_DIR (compile definition) is the repository; the assimp
// models are those of Debian's assimp-testmodels package, under
// /usr/share/assimp/models (cases skip with a message when it is absent).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "io/pointcloud.hpp"
#include "mesh_io.hpp"
#include "support/temp_dir.hpp"

#ifndef SLICEGRASP_SOURCE_DIR
#error "SLICEGRASP_SOURCE_DIR must name the repository"
#endif

namespace fs = std::filesystem;
using slicegrasp::hostio::LoadedPoints;
using slicegrasp::hostio::LoadError;
using slicegrasp::hostio::LoadOptions;
using slicegrasp::hostio::load_points;

namespace {

const std::string kSource = SLICEGRASP_SOURCE_DIR;
const std::string kModels = "/usr/share/assimp/models";

bool have_models() {
  if (fs::is_directory(kModels)) return true;
  MESSAGE("skipped: " << kModels << " is missing (Debian package assimp-testmodels)");
  return false;
}

// The distinct points of `L`, as a set (for order-independent comparisons).
std::set<std::vector<double>> point_set(const LoadedPoints& L) {
  std::set<std::vector<double>> s;
  for (std::size_t i = 0; i < L.count; ++i) {
    s.insert({L.xyz[3 * i], L.xyz[3 * i + 1], L.xyz[3 * i + 2]});
  }
  return s;
}

// Invariants of every successful load.
void check_loaded(const LoadedPoints& L, const std::string& path) {
  INFO(path);
  CHECK(L.path == path);
  REQUIRE(L.count > 0);
  REQUIRE(L.xyz.size() == 3 * L.count);
  CHECK(L.count <= L.raw_vertices);
  for (double v : L.xyz) REQUIRE(std::isfinite(v));
  CHECK(point_set(L).size() == L.count);  // distinct
  for (double v : L.xyz) {
    if (v == 0.0) CHECK_FALSE(std::signbit(v));  // -0 stored as +0
  }
}

// Loads `path` expecting a LoadError; returns its message (checks that it
// names the file and says something after it).
std::string load_error(const std::string& path, const LoadOptions& opt = {}) {
  INFO(path);
  try {
    const LoadedPoints L = load_points(path, opt);
    FAIL("loaded " << L.count << " points, expected an error");
  } catch (const LoadError& e) {
    const std::string what = e.what();
    CHECK(e.path() == path);
    CHECK(what.rfind(path + ": ", 0) == 0);   // "FILE: problem"
    CHECK(e.problem().size() >= 8);            // a real sentence, not an empty code
    CHECK(what == path + ": " + e.problem());
    return what;
  }
  return std::string();
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

struct TempDir : sgtest::TempDir {
  TempDir() : sgtest::TempDir("slicegrasp_mesh_io") {}
};

// For each (tail, message): the file `name` holding head + tail is refused,
// and the message contains `message`.
template <std::size_t N>
void check_refused_tails(TempDir& t, const char* name, const std::string& head,
                         const std::pair<const char*, const char*> (&cases)[N]) {
  for (const auto& [tail, want] : cases) {
    INFO(tail);
    const std::string e = load_error(t.write(name, head + tail));
    CHECK_MESSAGE(contains(e, want), e);
  }
}

}  // namespace

TEST_SUITE("host.mesh_io") {

TEST_CASE("bundled objects: vertex counts, finite distinct points, extents") {
  {
    const std::string p = kSource + "/data/bottle.obj";
    const LoadedPoints L = load_points(p);
    check_loaded(L, p);
    CHECK(L.count == 9746);
    CHECK(L.meshes == 1);
    CHECK_FALSE(L.point_cloud);
    CHECK(contains(L.format, "Wavefront"));
  }
  {
    const std::string p = kSource + "/data/apple.ply";
    const LoadedPoints L = load_points(p);
    check_loaded(L, p);
    CHECK(L.count == 8098);
    CHECK_FALSE(L.point_cloud);
    CHECK(contains(L.format, "PLY"));
  }
}

TEST_CASE("scale multiplies every coordinate; --units names") {
  const std::string p = kSource + "/data/apple.ply";
  const LoadedPoints m = load_points(p);
  LoadOptions opt;
  opt.scale = 1000.0;
  const LoadedPoints mm = load_points(p, opt);
  REQUIRE(mm.count == m.count);
  for (std::size_t i = 0; i < m.xyz.size(); ++i) {
    REQUIRE(mm.xyz[i] == doctest::Approx(m.xyz[i] * 1000.0).epsilon(1e-12));
  }
  CHECK(slicegrasp::hostio::unit_scale("mm") == 0.001);
  CHECK(slicegrasp::hostio::unit_scale("cm") == 0.01);
  CHECK(slicegrasp::hostio::unit_scale("m") == 1.0);
  CHECK_THROWS_AS(slicegrasp::hostio::unit_scale("km"), std::invalid_argument);
  LoadOptions bad;
  bad.scale = 0;
  CHECK_THROWS_AS(load_points(p, bad), std::invalid_argument);
  bad.scale = std::nan("");
  CHECK_THROWS_AS(load_points(p, bad), std::invalid_argument);
}

TEST_CASE("max_points: the error names the capacity") {
  const std::string p = kSource + "/data/bottle.obj";
  LoadOptions opt;
  opt.max_points = 1000;
  opt.capacity_name = "kMaxPoints";
  const std::string e = load_error(p, opt);
  CHECK(contains(e, "9,746"));
  CHECK(contains(e, "1,000"));
  CHECK(contains(e, "kMaxPoints"));
}

TEST_CASE("assimp sample models: meshes in four formats agree, point clouds load") {
  if (!have_models()) return;
  struct Expect {
    const char* file;
    std::size_t count;
    bool point_cloud;
  };
  const Expect cases[] = {
      {"OBJ/box.obj", 8, false},           {"PLY/cube.ply", 8, false},
      {"PLY/cube_binary.ply", 8, false},   {"OFF/Cube.off", 8, false},
      {"PLY/points.ply", 4, true},         {"OBJ/point_cloud.obj", 3, true},
      {"OBJ/testpoints.obj", 8, true},     {"PLY/Wuson.ply", 2117, false},
      {"OFF/Wuson.off", 2117, false},      {"STL/Wuson.stl", 2117, false},
      {"STL/Spider_ascii.stl", 722, false}, {"STL/Spider_binary.stl", 722, false},
      {"OBJ/spider.obj", 722, false},      {"PLY/issue623.ply", 8, true},
  };
  for (const Expect& c : cases) {
    const std::string p = kModels + "/" + c.file;
    INFO(p);
    if (!fs::exists(p)) {
      MESSAGE("skipped: " << p << " is missing");
      continue;
    }
    const LoadedPoints L = load_points(p);
    check_loaded(L, p);
    CHECK(L.count == c.count);
    CHECK(L.point_cloud == c.point_cloud);
  }
  // PLY/points.ply is the point cloud of the task: four vertices, no faces.
  const LoadedPoints pc = load_points(kModels + "/PLY/points.ply");
  CHECK(pc.faces == 0);
  const std::set<std::vector<double>> want = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 1, 1}};
  CHECK(point_set(pc) == want);
  // The same model in three formats: the same points (float precision).
  if (fs::exists(kModels + "/OFF/Wuson.off") && fs::exists(kModels + "/STL/Wuson.stl")) {
    std::vector<std::vector<double>> a, b;
    for (const auto& v : point_set(load_points(kModels + "/OFF/Wuson.off"))) a.push_back(v);
    for (const auto& v : point_set(load_points(kModels + "/STL/Wuson.stl"))) b.push_back(v);
    REQUIRE(a.size() == b.size());
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(a[i][static_cast<std::size_t>(k)] - b[i][static_cast<std::size_t>(k)]));
    }
    CHECK(worst < 1e-5);
  }
}

TEST_CASE("duplicates removed keep file order; multi-mesh scenes collect every mesh") {
  if (!have_models()) return;
  const std::string p = kModels + "/PLY/Wuson.ply";
  const LoadedPoints L = load_points(p);
  CHECK(L.raw_vertices == 11152);  // per-face vertices of the PLY
  CHECK(L.count == 2117);
  const LoadedPoints s = load_points(kModels + "/OBJ/spider.obj");
  CHECK(s.meshes == 19);
  CHECK(s.raw_vertices > s.count);
}

TEST_CASE("deduplicate keeps the first of equal points in file order, -0 == +0, normals follow") {
  // Points on a coarse lattice (many repeats, some written -0), checked
  // against a brute-force keep-the-first pass.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(-3, 3);
  const std::size_t n = 3000;
  std::vector<double> xyz(3 * n), normals(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const int c = cell(rng);
    xyz[i] = c == 0 && (rng() & 1u) ? -0.0 : 0.25 * c;
    normals[i] = static_cast<double>(i);  // tells which point each kept normal came from
  }
  std::vector<double> want_xyz, want_normals;
  for (std::size_t i = 0; i < n; ++i) {
    bool seen = false;
    for (std::size_t j = 0; j < want_xyz.size() / 3 && !seen; ++j) {
      seen = want_xyz[3 * j] == xyz[3 * i] && want_xyz[3 * j + 1] == xyz[3 * i + 1] &&
             want_xyz[3 * j + 2] == xyz[3 * i + 2];  // -0 == +0 here
    }
    if (seen) continue;
    for (int k = 0; k < 3; ++k) {
      want_xyz.push_back(xyz[3 * i + static_cast<std::size_t>(k)] == 0.0 ? 0.0 : xyz[3 * i + static_cast<std::size_t>(k)]);
      want_normals.push_back(normals[3 * i + static_cast<std::size_t>(k)]);
    }
  }
  const std::size_t kept = slicegrasp::hostio::deduplicate(xyz, &normals);
  REQUIRE(kept == want_xyz.size() / 3);
  CHECK(kept < n);  // the lattice repeats points
  CHECK(kept > 100);
  CHECK(xyz == want_xyz);
  CHECK(normals == want_normals);
  for (const double v : xyz) CHECK_FALSE((std::signbit(v) && v == 0.0));  // no -0 left
  std::vector<double> none;
  CHECK(slicegrasp::hostio::deduplicate(none) == 0);
}

TEST_CASE("every file of assimp's invalid/ directory: a clear error or a sound load, no crash") {
  if (!have_models()) return;
  const fs::path dir = kModels + "/invalid";
  if (!fs::is_directory(dir)) {
    MESSAGE("skipped: " << dir << " is missing");
    return;
  }
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  CHECK(files.size() >= 10);
  std::size_t errors = 0;
  for (const std::string& f : files) {
    INFO(f);
    const std::string name = fs::path(f).filename().string();
    const std::string e = load_error(f);
    ++errors;
    if (name.rfind("empty", 0) == 0 && fs::file_size(f) == 0) CHECK(contains(e, "empty"));
    if (name == "OutOfMemory.off") CHECK(contains(e, "header declares"));
    // assimp: "Invalid face index", naming no line
    if (name == "malformed.obj") CHECK(contains(e, "line 28: 'f' vertex reference 1 '0': OBJ indices count from 1"));
    if (name == "readme.txt") CHECK(contains(e, "No suitable reader"));
    // besides its missing material, an empty face statement on line 23
    if (name == "malformed2.obj") CHECK(contains(e, "line 23: face statement 'f' with 0 vertex indices"));
  }
  CHECK(errors == files.size());
}

TEST_CASE("generated broken files") {
  TempDir t;
  SUBCASE("empty file") {
    for (const char* name : {"empty.obj", "empty.ply", "empty.off", "empty.stl"}) {
      const std::string e = load_error(t.write(name, ""));
      CHECK(contains(e, "empty"));
    }
  }
  SUBCASE("whitespace only") {
    load_error(t.write("blank.obj", "\n  \n\t\n"));
  }
  SUBCASE("NaN and infinite coordinates: OFF, ASCII PLY, OBJ") {
    const std::string off = t.write("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n1 1 1\n3 0 1 2\n");
    std::string e = load_error(off);
    CHECK(contains(e, "non-finite"));
    CHECK(contains(e, "vertex 1"));
    // assimp's JoinIdenticalVertices merges a NaN vertex into a finite one; the
    // loader checks before that step, so the NaN is reported, not dropped.
    const std::string ply = t.write(
        "nan.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
    e = load_error(ply);
    CHECK(contains(e, "non-finite"));
    CHECK(contains(e, "vertex 1"));
    const std::string ply_pc = t.write(
        "nan_cloud.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n0 0 nan\n0 1 0\n");
    CHECK(contains(load_error(ply_pc), "non-finite"));
    const std::string obj = t.write("inf.obj", "v 0 0 0\nv inf 1 0\nv 0 1 0\nf 1 2 3\n");
    CHECK(contains(load_error(obj), "non-finite"));
  }
  SUBCASE("a header that declares more vertices than the file holds") {
    // Far more than the file's size allows: refused before assimp reserves memory.
    std::string e = load_error(t.write("big.off", "OFF\n1000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    CHECK(contains(e, "header declares"));
    e = load_error(t.write("big.ply",
                           "ply\nformat ascii 1.0\nelement vertex 100000\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"));
    CHECK(contains(e, "header declares"));
    // Within the size (padded with blanks), but short of numbers: assimp would
    // fill the missing vertices with zeros; the loader refuses.
    const std::string pad(64, ' ');
    e = load_error(t.write("short.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" + pad + "\n"));
    CHECK(contains(e, "truncated"));
    e = load_error(t.write("short.ply",
                           "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n" +
                               pad + "\n"));
    CHECK(contains(e, "truncated"));
    // An OFF point cloud (no faces) read by the loader's own reader.
    e = load_error(t.write("short_cloud.off", "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n" + pad + "\n"));
    CHECK((contains(e, "truncated") || contains(e, "missing")));
    // Binary PLY cut short.
    std::string bin =
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n";
    bin += std::string(24, '\0');
    CHECK(contains(load_error(t.write("short_bin.ply", bin)), "header declares"));
  }
  SUBCASE("OFF: faces and vertex lines assimp would change silently") {
    // Four vertices on lines 3-6; face 0 on line 7 is good, face 1 (line 8) varies.
    const std::string head = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n";
    const std::pair<const char*, const char*> bad[] = {
        {"3 0 1 7\n", "line 8: face 1 refers to vertex 7, but the file has 4 vertices (0 to 3)"},  // clamped to 3
        {"3 0 1 4294967296\n", "face 1 refers to vertex 4294967296"},   // wraps to 0 in 32 bits
        {"2000000000 0 1 2\n", "line 8: face 1 has 2000000000 vertex indices; assimp's OFF reader drops"},
        {"10 0 1 2 3 0 1 2 3 0 1\n", "face 1 has 10 vertex indices"},   // dropped too
        {"# c\n", "line 8: face 1 does not start with its vertex count"},  // read as 0 and dropped: one face lost
        {"3 0 1\n", "line 8: face 1 lists 2 of its 3 vertex indices"},  // the third read as 0
        {"3 0 1 # 3\n", "face 1 lists 2 of its 3 vertex indices"},
        {"3 0 -1 3\n", "line 8: face 1: vertex index 2 is negative"},
        {"", "the header declares 2 faces, but the file ends after 1"},
    };
    check_refused_tails(t, "bad_face.off", head, bad);
    // A vertex line with fewer than three numbers (a comment line among the
    // vertices is read as one), and counts without the edge count: assimp reads
    // the first vertex's leading digits as it, so "1.5 2 3" became (0.5, 2, 3).
    CHECK(contains(load_error(t.write("v.off", "OFF\n4 1 0\n0 0 0\n# c\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")),
                   "line 4: vertex 1 has 0 numbers"));
    CHECK(contains(load_error(t.write("e.off", "OFF\n3 1\n1.5 2 3\n1 0 0\n0 1 0\n3 0 1 2\n")),
                   "line 2: the counts '3 1' have no edge count"));
    CHECK(contains(load_error(t.write("e2.off", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")),
                   "line 2: the counts '3 1' have no edge count"));  // a whole "0", but the vertex's
    // The edge count on a line of its own, or each count on its own line:
    // assimp reads them (its tokens cross lines), and so does the loader.
    for (const char* counts : {"4 2\n0\n", "4\n2\n0\n"}) {
      INFO(counts);
      const LoadedPoints lp = load_points(t.write("split.off", std::string("OFF\n") + counts +
                                                                  "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n"));
      CHECK(lp.faces == 2);
    }
    // Faces of 0, 1 or 2 indices lose nothing (no surface; assimp drops the
    // first, the loader skips the others): they load.
    CHECK(load_points(t.write("short_faces.off", head + "2 0 1\n")).faces == 2);
    CHECK(load_points(t.write("zero_face.off", head + "0\n")).faces == 1);
    // Comments, blank lines, CRLF, a face colour and counts on the keyword line all load.
    const std::string ok = t.write("ok.off",
                                   "OFF 4 2 0\r\n# a comment\r\n0 0 0\r\n\r\n1 0 0 # x\r\n0 1 0\r\n0 0 1\r\n"
                                   "3 0 1 2 255 0 0\r\n3 0 1 3 # last\r\n");
    const LoadedPoints lp = load_points(ok);
    CHECK(lp.faces == 2);
    CHECK(lp.raw_vertices == 4);
  }
  SUBCASE("PLY: bad face indices, no end_header, no z, an unknown format, two vertex blocks") {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n";
    const std::string verts = "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n";
    const std::string faces = "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
    // a negative index (read as unsigned) and one past the end: assimp's
    // vertex joining read out of bounds and crashed before the check
    std::string e = load_error(t.write("neg.ply", head + faces + verts + "3 0 1 2\n3 0 1 -7\n"));
    CHECK_MESSAGE(contains(e, "face 1 of mesh 0 refers to vertex 4294967289"), e);
    CHECK(contains(e, "has 4 vertices"));
    e = load_error(t.write("past.ply", head + faces + verts + "3 0 1 2\n3 0 1 4\n"));
    CHECK_MESSAGE(contains(e, "refers to vertex 4"), e);
    // assimp looped forever on a header without end_header
    e = load_error(t.write("noend.ply", "ply\nformat ascii 1.0\n"));
    CHECK_MESSAGE(contains(e, "no end_header"), e);
    e = load_error(t.write("noend2.ply", head));
    CHECK_MESSAGE(contains(e, "no end_header"), e);
    e = load_error(t.write("noz.ply",
                           "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "end_header\n0 0\n1 0\n0 1\n"));
    CHECK_MESSAGE(contains(e, "has no property z"), e);
    e = load_error(t.write("middle.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\nproperty float x\n"
                                         "property float y\nproperty float z\nend_header\n" +
                                             std::string(12, '\0')));
    CHECK_MESSAGE(contains(e, "binary_middle_endian"), e);
    e = load_error(t.write("twice.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                        "property float z\nelement vertex 2\nproperty float x\nproperty float y\n"
                                        "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"));
    CHECK_MESSAGE(contains(e, "'element vertex' twice"), e);
  }
  SUBCASE("PLY header lines (and an OFF keyword) that assimp crashes, loops or misreads on: each names its line") {
    // Found by mutating small PLY and OFF files: assimp 5.2 crashed on the
    // first, and re-read the file for ever (a minute, then killed) on the
    // second and on the last two before the comment line.
    const std::string props = "property float x\nproperty float y\nproperty float z\n";
    std::string binary(24, '\0');
    binary[0] = '\xba';
    std::string e = load_error(t.write("count.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 400e\n" +
                                                        props + "end_header" + binary));
    CHECK_MESSAGE(contains(e, "line 3: 'element' needs a name and a whole count"), e);
    CHECK_MESSAGE(contains(e, "'vertex 400e'"), e);
    e = load_error(t.write("cut.ply", "ply\nformat binary_little_endian 1.0\nelement vertex "));
    CHECK_MESSAGE(contains(e, "line 3: 'element' needs a name and a whole count"), e);
    e = load_error(t.write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\n"
                                       "property float y\nproperty float z\nend_header\n0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 4: 'property' needs TYPE NAME"), e);
    CHECK_MESSAGE(contains(e, "'flot x'"), e);
    e = load_error(t.write("list.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + props +
                                       "element face 0\nproperty list uchar vertex_indices\nend_header\n0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 8: 'property' needs"), e);
    e = load_error(t.write("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\n" + props +
                                         "end_header\n0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 3: a property before any element"), e);
    e = load_error(t.write("version.ply", "ply\nformat ascii\nelement vertex 1\n" + props + "end_header\n0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 2: 'format' needs a type and a version"), e);
    e = load_error(t.write("magic.ply", "ply 1.0\nformat ascii 1.0\nelement vertex 1\n" + props + "end_header\n0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 1: the PLY magic line must be 'ply' alone"), e);
    e = load_error(t.write("end.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + props + "end_header 0 0 0\n"));
    CHECK_MESSAGE(contains(e, "line 7: end_header followed by '0'"), e);
    e = load_error(t.write("magic2.ply", "ply\xdc 1.0\nformat binary_big_endian 1.0\nelement verte"));
    CHECK_MESSAGE(contains(e, "line 1: a PLY file starts with the line 'ply'"), e);
    e = load_error(t.write("keyword.off", "OFF99999999999999999999\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    CHECK_MESSAGE(contains(e, "line 1: 'OFF99999999999999999999' is not an OFF keyword"), e);
    // An OBJ whose first word merely holds OFF is no OFF file.
    const LoadedPoints obj = load_points(t.write("first.obj", "#OFF-export\nv 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n"));
    CHECK(obj.faces == 1);
    // A line of no keyword is a comment, as assimp reads it (Blender 2.47
    // wrote "Created by Blender3D ..."): the file loads.
    const LoadedPoints ok = load_points(t.write("created.ply", "ply\nformat ascii 1.0\nCreated by hand\nelement vertex 4\n" +
                                                               props + "element face 1\nproperty list uchar int vertex_indices\n"
                                                               "end_header\n0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n3 0 1 2\n"));
    CHECK(ok.faces == 1);
  }
  SUBCASE("ASCII PLY: data lines that do not match the header's layout") {
    // 9 header lines; vertices on lines 10-13, face 0 on line 14 (good), face 1 on line 15.
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n3 0 1 2\n";
    const std::pair<const char*, const char*> bad[] = {
        {"3 1 2\n", "line 15: face 1 lists 2 of the 3 values of its list 'vertex_indices'"},
        {"3 1 2 3 0\n", "line 15: face 1 has 5 numbers, 1 more than its properties take"},
        {"x 1 2 3\n", "line 15: face 1: the count of list 'vertex_indices' is 'x', not a whole number"},
        {"3.0 1 2 3\n", "the count of list 'vertex_indices' is '3.0'"},  // assimp: 3, then 0 1 2
        {"+3 1 2 3\n", "the count of list 'vertex_indices' is '+3'"},    // assimp: 0
        {"3 1 2 x\n", "line 15: face 1: 'x' is not an integer (property 'vertex_indices')"},  // read as 0
        {"3 1 2 1.5\n", "'1.5' is not an integer"},
        {"3 1 2 1234567890123456789012345678901234567890x12\n",  // a word of 43 characters, shown to 40
         "'1234567890123456789012345678901234567890... (43 characters)' is not an integer"},
        // assimp skips one line end at the start of a read: a second blank
        // line is an empty face, and the last face is lost
        {"\n\n3 1 2 3\n", "line 16: face 1 is a blank line (assimp would read an empty face there"},
        {"  \n3 1 2 3\n", "line 15: face 1 is a blank line"},
    };
    check_refused_tails(t, "bad_face.ply", head, bad);
    // A vertex line with a fourth number, and one with two.
    std::string e = load_error(t.write("v4.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                 "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0 7\n0 1 0\n"));
    CHECK_MESSAGE(contains(e, "line 9: vertex 1 has 4 numbers, 1 more than its properties take"), e);
    e = load_error(t.write("v2.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                     "property float y\nproperty float z\nend_header\n0 0 0\n1 0\n0 1 0\n0\n"));
    CHECK_MESSAGE(contains(e, "line 9: vertex 1 has 2 numbers; its property 'z' is missing"), e);
    e = load_error(t.write("vw.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                     "property float y\nproperty float z\nend_header\n0 0 0\n1 abc 0\n0 1 0\n"));
    CHECK_MESSAGE(contains(e, "line 9: vertex 1: 'abc' is not a number (property 'y')"), e);
    // CRLF: a blank line is already a second line end, so an empty vertex
    e = load_error(t.write("crlf_blank.ply", "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n"
                                             "property float y\r\nproperty float z\r\nend_header\r\n"
                                             "0 0 0\r\n\r\n1 0 0\r\n0 1 0\r\n"));
    CHECK_MESSAGE(contains(e, "line 9: vertex 1 is a blank line"), e);
    // One blank line between instances (assimp skips it), a list absent from
    // a vertex line (read as empty, as in assimp-testmodels' issue623.ply), a
    // quad, a face of 2 indices (no surface: skipped), CRLF, nan, 1e-3 and
    // -.5 all load.
    const LoadedPoints crlf = load_points(t.write(
        "crlf.ply", "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n"
                    "property float z\r\nend_header\r\n0 0 0\r\n1e-3 -.5 0\r\n0 1 +2\r\n"));
    CHECK(crlf.raw_vertices == 3);
    CHECK(load_points(t.write("two.ply", head + "2 1 2\n")).faces == 2);
    const LoadedPoints lp = load_points(t.write(
        "ok.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                  "property list uchar float extra\nelement face 2\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0\n\n0.05 0 0 2 1 1\n0 0.05 0\n0 0 0.05\n3 0 1 2\n4 0 1 2 3\n"));
    CHECK(lp.faces == 2);
  }
  SUBCASE("PLY: data ending before, or going on after, what the header declares") {
    // ASCII: faces cut off, or more faces than declared (assimp read both
    // without a word: a cut apple planned as another class).
    const std::string ahead =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n";
    std::string e = load_error(t.write("cut_faces.ply", ahead + "3 0 1 3\n"));
    CHECK_MESSAGE(contains(e, "the header declares 3 face elements, but the file ends after 1 of them"), e);
    e = load_error(t.write("no_faces.ply", ahead));
    CHECK_MESSAGE(contains(e, "ends after 0 of them"), e);
    e = load_error(t.write("more_faces.ply", ahead + "3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 2 1\n"));
    CHECK_MESSAGE(contains(e, "line 17: '3' follows the last element the header declares"), e);
    CHECK(load_points(t.write("blank_tail.ply", ahead + "3 0 1 3\n3 0 3 2\n3 1 2 3\n\n  \n")).faces == 3);
    // an element with no properties at the end of the file does not hide a
    // later element's absence
    e = load_error(t.write("empty_elem.ply",
                           "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                           "property float z\nelement note 2\nelement face 3\nproperty list uchar int vertex_indices\n"
                           "end_header\n0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n"));
    CHECK_MESSAGE(contains(e, "the header declares 3 face elements, but the file ends after 0 of them"), e);

    // Binary, both byte orders: the list counts are read from the data.
    const auto binary = [](bool big, const std::vector<std::int32_t>& faces, const std::string& tail) {
      std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 3\nproperty list int int vertex_indices\nend_header\n";
      const auto put = [&](std::uint32_t u) {
        for (int b = 0; b < 4; ++b) s.push_back(static_cast<char>((u >> (big ? 24 - 8 * b : 8 * b)) & 0xff));
      };
      const float v[12] = {0, 0, 0, 0.05f, 0, 0, 0, 0.05f, 0, 0, 0, 0.05f};
      for (float f : v) {
        std::uint32_t u = 0;
        std::memcpy(&u, &f, 4);
        put(u);
      }
      for (std::int32_t i : faces) put(static_cast<std::uint32_t>(i));
      return s + tail;
    };
    const std::vector<std::int32_t> good = {3, 0, 1, 3, 3, 0, 3, 2, 3, 1, 2, 3};
    {
      // a float list count is read as a float (3.0f is not 1077936128)
      std::string fl = binary(false, {}, "");
      const std::string from = "property list int int", to = "property list float int";
      fl.replace(fl.find(from), from.size(), to);
      const auto put_le = [&](std::uint32_t u) {
        for (int b = 0; b < 4; ++b) fl.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
      };
      const auto face = [&](float count, std::int32_t a, std::int32_t b2, std::int32_t c2) {
        std::uint32_t u = 0;
        std::memcpy(&u, &count, 4);
        put_le(u);
        for (std::int32_t k : {a, b2, c2}) put_le(static_cast<std::uint32_t>(k));
      };
      const std::string head_part = fl;
      face(3.0f, 0, 1, 3);
      face(3.0f, 0, 3, 2);
      face(3.0f, 1, 2, 3);
      CHECK(load_points(t.write("float_count.ply", fl)).faces == 3);
      fl = head_part;
      face(3.0f, 0, 1, 3);
      face(2.5f, 0, 3, 2);
      face(3.0f, 1, 2, 3);
      e = load_error(t.write("float_count_bad.ply", fl));
      CHECK_MESSAGE(contains(e, "face 1 (byte"), e);
      CHECK_MESSAGE(contains(e, "list 'vertex_indices' has a count of 2.5, not a whole number"), e);
    }
    for (bool big : {false, true}) {
      INFO("big endian: " << big);
      // Offsets: the header, 48 bytes of vertices, then faces of 16 bytes.
      const std::size_t d = binary(big, {}, "").size() - 48;
      const auto at = [&](std::size_t off, const std::string& text) {
        return "(byte " + std::to_string(d + off) + ")" + text;
      };
      CHECK(load_points(t.write("good_bin.ply", binary(big, good, ""))).faces == 3);
      // A count of 2,000,000,000 took 15.6 GB and half a minute in assimp.
      std::vector<std::int32_t> f = good;
      f[4] = 2'000'000'000;
      e = load_error(t.write("huge.ply", binary(big, f, "")));
      CHECK_MESSAGE(contains(e, "face 1 " + at(64, ": list 'vertex_indices' declares 2000000000 values of 4 bytes, "
                                                   "but the file has " + std::to_string(d + 96) +
                                                   " bytes (truncated file")), e);
      f[4] = -1;  // assimp: std::bad_alloc
      e = load_error(t.write("neg.ply", binary(big, f, "")));
      CHECK_MESSAGE(contains(e, "face 1 " + at(64, ": list 'vertex_indices' has a negative count (-1)")), e);
      {
        std::string cutv = binary(big, {}, "");
        cutv.resize(d + 30);  // inside vertex 2 (12 bytes each)
        e = load_error(t.write("cut_vertex.ply", cutv));
        CHECK_MESSAGE(contains(e, "vertex 2 " + at(24, ": the header's 4 of 12 bytes each need 48 bytes from byte ") +
                                      std::to_string(d)), e);
      }
      f.assign(good.begin(), good.end() - 1);  // cut inside the last face
      e = load_error(t.write("cut.ply", binary(big, f, "")));
      CHECK_MESSAGE(contains(e, "face 2 " + at(80, ": list 'vertex_indices' declares 3 values")), e);
      f.assign(good.begin(), good.end() - 4);  // the last face gone
      e = load_error(t.write("cut2.ply", binary(big, f, "")));
      CHECK_MESSAGE(contains(e, "face 2 " + at(80, ": the count of list 'vertex_indices' is past the end, but the file has " +
                                                   std::to_string(d + 80) + " bytes")), e);
      e = load_error(t.write("extra.ply", binary(big, good, "\nx")));
      CHECK_MESSAGE(contains(e, "the data the header declares ends at byte " + std::to_string(d + 96) +
                                ", but the file has " + std::to_string(d + 98) + " bytes (2 more, not all blank"), e);
      // a writer's closing line end after the data: assimp ignores it, and so do we
      CHECK(load_points(t.write("newline.ply", binary(big, good, "\r\n"))).faces == 3);
    }
  }
  SUBCASE("OBJ: a vertex with a word or too few values names its line") {
    std::string e = load_error(t.write("word.obj", "v 0 0 0\nv a b c\nv 1 0 0\nv 0 1 0\nf 1 3 4\n"));
    CHECK_MESSAGE(contains(e, "line 2: vertex 'v' value 1 'a' is not a number"), e);
    e = load_error(t.write("two.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    CHECK_MESSAGE(contains(e, "line 1: vertex 'v' with 2 values"), e);
    // a long word is shown as its first 40 characters and its length (io/shown.hpp)
    e = load_error(t.write("long.obj", "v 0 0 0\nv " + std::string(100, 'w') + " 0 0\nv 1 0 0\nf 1 2 3\n"));
    CHECK_MESSAGE(contains(e, "value 1 '" + std::string(40, 'w') + "... (100 characters)' is not a number"), e);
    // a comment after the values is not a value (assimp reads the line)
    const std::string ok = t.write("comment.obj", "v 0 0 0 # origin\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05 #top\n"
                                                  "f 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
    CHECK(load_points(ok).count == 4);
  }
  SUBCASE("a FIFO named by the model (an OBJ's mtllib) is not opened: no hang") {
    REQUIRE(::mkfifo((t.dir / "f.mtl").c_str(), 0600) == 0);
    const std::string p = t.write("fifo_mtl.obj", "mtllib f.mtl\nv 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\n"
                                                  "f 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
    const LoadedPoints L = load_points(p);  // assimp would block reading the FIFO for ever
    check_loaded(L, p);
    CHECK(L.count == 4);
  }
  SUBCASE("an OFF point cloud (no faces) loads through the loader's own reader") {
    const std::string p = t.write("cloud.off", "OFF\n# a comment\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
    const LoadedPoints L = load_points(p);
    check_loaded(L, p);
    CHECK(L.count == 4);
    CHECK(L.point_cloud);
    // nan, inf and 1e400 are named as not finite (istream >> called them "missing").
    const std::string head = "OFF\n4 0 0\n0 0 0\n1 0 0\n";
    std::string e = load_error(t.write("nan.off", head + "nan 1 0\n0 0 1\n"));
    CHECK_MESSAGE(contains(e, "non-finite coordinate at vertex 2 of mesh 0: (nan, 1, 0)"), e);
    e = load_error(t.write("e400.off", head + "1e400 1 0\n0 0 1\n"));
    CHECK_MESSAGE(contains(e, "non-finite coordinate at vertex 2 of mesh 0: (inf, 1, 0)"), e);
    e = load_error(t.write("word.off", head + "0 1 zero\n0 0 1\n"));
    CHECK_MESSAGE(contains(e, "OFF point cloud: vertex 2 of 4 (line 5): 'zero' is not a number"), e);
    e = load_error(t.write("hex.off", head + "0x1p3 0 0\n0 0 1\n"));  // strtod alone read it as 8
    CHECK_MESSAGE(contains(e, "OFF point cloud: vertex 2 of 4 (line 5): '0x1p3' is not a number"), e);
    e = load_error(t.write("two.off", head + "0 1\n0 0 1\n"));
    CHECK_MESSAGE(contains(e, "OFF point cloud: vertex 2 of 4 (line 5) has 2 numbers (x y z needed)"), e);
    e = load_error(t.write("short.off", head + "0 1 0\n"));
    CHECK_MESSAGE(contains(e, "the header declares 4 vertices and 0 faces (at least 12 numbers), but the file holds only 9"), e);
    // Points the header does not count were dropped without a word.
    e = load_error(t.write("extra.off", head + "0 1 0\n0 0 1\n0.5 0.5 0.5\n"));
    CHECK_MESSAGE(contains(e, "the header declares 4 vertices and no faces, but more data follows them (line 7)"), e);
    CHECK(load_points(t.write("tail.off", head + "0 1 0\n0 0 1\n\n# the end\n")).count == 4);
  }
  SUBCASE("extensions in capitals read as their lower-case forms") {
    const std::string tet = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    using slicegrasp::hostio::load_object;
    LoadedPoints L = load_object(t.write("tet.OBJ", tet));
    CHECK(L.count == 4);
    CHECK_FALSE(L.point_cloud);
    L = load_object(t.write("cloud.XyZ", "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n0.05 0.05 0.05\n"));
    CHECK(L.count == 5);
    CHECK(L.point_cloud);
    L = load_object(t.write("cloud.PLY", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                         "property float y\nproperty float z\nend_header\n"
                                         "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n"));
    CHECK(L.count == 4);
    CHECK(L.point_cloud);
    // The OBJ checks run on the lower-cased extension.
    const std::string e = load_error(t.write("bad.Obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"));
    CHECK_MESSAGE(contains(e, "line 4: face statement 'f' with 2 vertex indices"), e);
  }
  SUBCASE("OBJ: vertex references that assimp refuses or misreads without naming a line") {
    const std::string tet = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nvt 0 0\nvn 0 0 1\n";
    const std::string rest = "f 1 3 4\nf 2 3 4\n";
    // These load, as assimp reads them: forward references (resolved once the
    // file is read), negative ones, empty texture or normal fields, a '/'
    // after the third index, tabs, CRLF, and a line continued with '\'.
    CHECK(load_points(t.write("fwd.obj", "f 1 2 3\nf 1 2 4\n" + rest + tet)).count == 4);
    CHECK(load_points(t.write("neg.obj", tet + "f -4 -3 -2\nf 1/ 2// 4/1/1/\n" + rest)).count == 4);
    CHECK(load_points(t.write("tabs.obj", tet + "f\t1\t2\t3\r\nf 1 2 \\\n4\r\n" + rest)).count == 4);
    const auto refused = [&](const char* name, const std::string& body, const std::string& expected) {
      const std::string e = load_error(t.write(name, body));
      CHECK_MESSAGE(contains(e, expected), e);
    };
    // assimp: "Invalid face index", naming no line
    refused("zero.obj", tet + "f 1 2 3\nf 1 2 0\n" + rest,
            "line 8: 'f' vertex reference 3 '0': OBJ indices count from 1 (or back from -1); 0 names none");
    refused("word.obj", tet + "f 1 2 3\nf 1 x/1 4\n" + rest, "line 8: 'f' vertex reference 2 'x/1' is not an index");
    refused("real.obj", tet + "f 1 2.0 3\n" + rest, "line 7: 'f' vertex reference 2 '2.0' is not an index");
    refused("vt0.obj", tet + "f 1/0 2/1 3/1\n" + rest, "line 7: 'f' vertex reference 1 '1/0' (its texture index): OBJ");
    refused("vnx.obj", tet + "f 1//x 2 3\n" + rest, "line 7: 'f' vertex reference 1 '1//x' (its normal index) is not");
    refused("comment.obj", tet + "f 1 2 3 # the base\n" + rest,
            "line 7: 'f' vertex reference 4 '#' starts a comment after the references, which assimp reads as an index");
    // assimp: read without a word as other faces than the file says
    refused("plus.obj", tet + "f +1 2 3\n" + rest, "line 7: 'f' vertex reference 1 '+1' has a '+' sign");
    refused("lead0.obj", tet + "f 01 2 3\n" + rest, "line 7: 'f' vertex reference 1 '01' has a leading 0");
    refused("novertex.obj", tet + "f 2 /1 3 4\n" + rest, "line 7: 'f' vertex reference 2 '/1' has no vertex index before its '/'");
    refused("four.obj", tet + "f 1/1/1/1 2 3\n" + rest,
            "line 7: 'f' vertex reference 1 '1/1/1/1' has more than three '/'-separated indices");
    // assimp: "vertex index out of range", naming no line
    refused("past.obj", tet + "f 1 2 3\nf 1 2 9\n" + rest,
            "line 8: 'f' vertex reference '9' is past the file's last vertex (it has 4)");
    refused("huge.obj", tet + "f 1 2 3\nf 1 2 99999999999999999999999\n" + rest,
            "line 8: 'f' vertex reference '99999999999999999999999' is past the file's last vertex");
    refused("back.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n" + tet + rest,
            "line 3: 'f' vertex reference 3 '-3' counts back past the first vertex: only 2 vertices come before");
    refused("line.obj", tet + "f 1 2 3\nl 1 7\n" + rest, "line 8: 'l' vertex reference '7' is past the file's last vertex");
    refused("point.obj", tet + "f 1 2 3\np 0\n" + rest, "line 8: 'p' vertex reference 1 '0'");
    // assimp joins a continued line to the next with nothing between: 1\ + 0 is 10.
    std::string ten = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\n";
    for (int v = 5; v <= 10; ++v) ten += "v 0." + std::to_string(v) + " 0.01 0.02\n";
    const LoadedPoints joined = load_points(t.write("join.obj", ten + "f 1 2 1\\\n0\nf 1 3 4\nf 2 3 4\n"));
    CHECK(joined.count == 5);  // vertices 1-4 and 10
    bool has_tenth = false;  // (0.1, 0.01, 0.02), as assimp's 32-bit floats hold it
    for (std::size_t i = 0; i < joined.count; ++i) {
      has_tenth = has_tenth || (std::abs(joined.xyz[3 * i] - 0.1) < 1e-6 && std::abs(joined.xyz[3 * i + 1] - 0.01) < 1e-6 &&
                                std::abs(joined.xyz[3 * i + 2] - 0.02) < 1e-6);
    }
    CHECK(has_tenth);
    refused("join2.obj", tet + "f 1 2\\\n3\n" + rest, "line 7: face statement 'f' with 2 vertex indices");
    // assimp reads a statement's keyword from the line's first byte: an
    // indented face or vertex is skipped without a word.
    refused("indent_f.obj", tet + "f 1 2 3\n  f 1 2 4\n" + rest,
            "line 8: an indented 'f' statement, which assimp skips without a word");
    refused("indent_v.obj", "v 0 0 0\n\tv 9 9 9\n" + tet + rest, "line 2: an indented 'v' statement");
    CHECK(load_points(t.write("indent_comment.obj", tet + "  # an indented comment\n" + rest)).count == 4);
    CHECK(load_points(t.write("indent_vt.obj", tet + "  vt 0 0\n" + rest)).count == 4);  // skipped; unused here
    // Old Mac files end their lines with a lone CR; the references are
    // checked line by line all the same.
    std::string cr = tet + "f 1 2 3\n" + rest;
    std::replace(cr.begin(), cr.end(), '\n', '\r');
    CHECK(load_points(t.write("cr_only.obj", cr)).count == 4);
    std::replace(cr.begin(), cr.end(), '3', '9');  // "f 1 2 9" on line 7, the 9 past the 4 vertices
    refused("cr_only_bad.obj", cr, "line 7: 'f' vertex reference '9' is past the file's last vertex");
    // A continued statement is named by its first line.
    refused("cont.obj", tet + "f 1 2 \\\n9\n" + rest, "line 7: 'f' vertex reference '9' is past the file's last vertex");
  }
  SUBCASE("garbage bytes with a mesh extension") {
    std::string junk;
    for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 131 + 7) % 256));
    for (const char* name : {"junk.obj", "junk.ply", "junk.off", "junk.stl", "junk.xyz"}) {
      const std::string p = t.write(name, junk);
      INFO(p);
      try {
        const LoadedPoints L = load_points(p);
        check_loaded(L, p);  // some readers accept anything; then it must be sound
      } catch (const LoadError& e) {
        CHECK(std::string(e.what()).rfind(p + ": ", 0) == 0);
      }
    }
  }
  SUBCASE("a directory, a nonexistent path") {
    std::string e = load_error(t.dir.string());
    CHECK(contains(e, "directory"));
    const std::string missing = (t.dir / "no_such_file.obj").string();
    e = load_error(missing);
    CHECK(contains(e, "no such file"));
    e = load_error(std::string("/nonexistent_dir_slicegrasp/x.ply"));
    CHECK(contains(e, "no such file"));
  }
}

}  // TEST_SUITE
