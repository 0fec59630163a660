// test_inputs.cpp — issue #7's inputs: the point-cloud readers (PCD ascii /
// binary / binary_compressed, XYZ, vertex-only PLY), the preparation step
// (voxel down-sampling, sparse-mesh up-sampling, normals toward a viewpoint,
// unit warnings), and the command line on Debian's assimp-testmodels and on a
// table of bad inputs (each a clear error and exit 2, or a documented repair
// with exit 0; never a crash or a hang).
//
// Expected values are written here independently of the readers: the test
// writes files of known coordinates and compares what comes back.
//
// Suites (one CTest entry each, see tests/CMakeLists.txt):
//   host.inputs.readers      PCD / XYZ / PLY readers, LZF, exact values and errors
//   host.inputs.prepare      voxel grid, up-sampling, viewpoint normals, unit warnings
//   host.inputs.testmodels   the CLI on every OBJ/PLY/STL/OFF model and every invalid/ file
//   host.inputs.bad_table    the CLI on the bad-input table
//   host.inputs.ten_million  the CLI on 10,000,000 points (down-sampled, exit 0)
//   host.inputs.mutated      the CLI on seeded random mutations of small files of
//                            every format: exit 0, or exit 2 with a message
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/pointcloud.hpp"
#include "mesh_io.hpp"
#include "prepare.hpp"
#include "slicegrasp/octree.hpp"
#include "support/cli_run.hpp"
#include "support/obj_text.hpp"
#include "support/seed.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
namespace hio = slicegrasp::hostio;
using slicegrasp_test::CliRun;
using slicegrasp_test::run_cli;
using sgtest::rod_obj;

namespace {

const std::string kCli = SLICEGRASP_CLI;
const std::string kSource = SLICEGRASP_SOURCE_DIR;
const std::string kModels = "/usr/share/assimp/models";

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

struct TempDir : sgtest::TempDir {
  TempDir() : sgtest::TempDir("slicegrasp_inputs") {}
};

std::string load_error(const std::string& path) {
  INFO(path);
  try {
    const hio::LoadedPoints L = hio::load_object(path);
    FAIL("loaded " << L.count << " points, expected an error");
  } catch (const hio::LoadError& e) {
    CHECK(std::string(e.what()).rfind(path + ": ", 0) == 0);
    return e.what();
  }
  return std::string();
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

template <typename T>
void put_be(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

// Five known points (exact in float) and their unit normals.
const double kP[5][3] = {{0, 0, 0}, {0.5, 0, 0}, {0, 0.25, 0}, {0, 0, 0.125}, {-1, 2, 3}};
const double kN[5][3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, -1, 0}};

void check_known(const hio::LoadedPoints& L, bool normals, double scale = 1.0) {
  REQUIRE(L.count == 5);
  REQUIRE(L.xyz.size() == 15);
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) {
      CHECK(L.xyz[static_cast<std::size_t>(3 * i + k)] == doctest::Approx(kP[i][k] * scale).epsilon(1e-12));
    }
  }
  if (!normals) {
    CHECK(L.normals.empty());
    return;
  }
  REQUIRE(L.normals.size() == 15);
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) CHECK(L.normals[static_cast<std::size_t>(3 * i + k)] == doctest::Approx(kN[i][k]));
  }
}

std::string pcd_header(const std::string& fields, const std::string& size, const std::string& type,
                       const std::string& count, std::size_t n, const std::string& kind) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields << "\nSIZE "
    << size << "\nTYPE " << type << "\nCOUNT " << count << "\nWIDTH " << n
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA " << kind << "\n";
  return h.str();
}

// LZF that uses literal runs only (valid liblzf output, if not a compact one).
std::string lzf_literals(const std::string& raw) {
  std::string z;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    z.push_back(static_cast<char>(n - 1));
    z.append(raw, i, n);
  }
  return z;
}

// A sphere of radius r centred at c: n points on a Fibonacci spiral.
std::vector<double> sphere(std::size_t n, double r, double cx = 0, double cy = 0, double cz = 0) {
  std::vector<double> p;
  p.reserve(3 * n);
  const double ga = 3.14159265358979323846 * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    const double ph = ga * static_cast<double>(i);
    p.push_back(cx + r * s * std::cos(ph));
    p.push_back(cy + r * s * std::sin(ph));
    p.push_back(cz + r * z);
  }
  return p;
}

std::string xyz_text(const std::vector<double>& p) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i + 2 < p.size(); i += 3) s << p[i] << " " << p[i + 1] << " " << p[i + 2] << "\n";
  return s.str();
}

// The 8-vertex, 12-triangle cube of side `a` centred at the origin, as ASCII
// STL; `inward` reverses the winding.
// A cube of edge a centred on the origin, its 12 triangles wound outward (or
// all inward); `flip`: the index of one triangle wound the other way.
std::string cube_stl(double a, bool inward, int flip = -1) {
  const double h = a / 2;
  const int quads[6][4][3] = {{{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}},
                              {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},
                              {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
                              {{-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}},
                              {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},
                              {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}}};
  std::ostringstream s;
  s << "solid cube\n";
  int t = 0;
  for (const auto& q : quads) {
    for (const int tri : {0, 1}) {
      int idx[3] = {0, tri == 0 ? 1 : 2, tri == 0 ? 2 : 3};
      if (inward != (t++ == flip)) std::swap(idx[1], idx[2]);
      s << " facet normal 0 0 0\n  outer loop\n";
      for (int v : idx) {
        s << "   vertex " << q[v][0] * h << " " << q[v][1] * h << " " << q[v][2] * h << "\n";
      }
      s << "  endloop\n endfacet\n";
    }
  }
  s << "endsolid cube\n";
  return s.str();
}

// A Moebius strip of radius R and width w, n quads: an open, non-orientable
// surface (its boundary is one loop of 2n edges).
std::string moebius_obj(double R, double w, int n) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * 3.14159265358979323846 * i / n;
    for (const double v : {-w / 2, w / 2}) {
      const double rr = R + v * std::cos(t / 2);
      s << "v " << rr * std::cos(t) << " " << rr * std::sin(t) << " " << v * std::sin(t / 2) << "\n";
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 1 + 2 * i, b = a + 1;
    // one turn round the strip swaps its two edges
    const int a1 = i + 1 < n ? a + 2 : 2, b1 = i + 1 < n ? b + 2 : 1;
    s << "f " << a << " " << a1 << " " << b1 << "\nf " << a << " " << b1 << " " << b << "\n";
  }
  return s.str();
}
// A Klein bottle, in the figure-8 immersion of radius R and tube size a, as nu x nv quads
// (two triangles each): closed (every edge has two faces) and non-orientable.
// Going once round u turns v into -v, so the last column of quads joins the
// first one reversed. nv odd keeps the grid off v = pi, where the figure 8
// crosses itself at v = 0's points (two vertices would coincide).
std::string klein_obj(double R, double a, int nu, int nv) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * 3.14159265358979323846 * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * 3.14159265358979323846 * j / nv;
      const double w = R + a * (std::cos(u / 2) * std::sin(v) - std::sin(u / 2) * std::sin(2 * v));
      s << "v " << w * std::cos(u) << " " << w * std::sin(u) << " "
        << a * (std::sin(u / 2) * std::sin(v) + std::cos(u / 2) * std::sin(2 * v)) << "\n";
    }
  }
  const auto id = [&](int i, int j) {
    if (i == nu) return 1 + ((nv - j) % nv);  // across the seam: v -> -v
    return 1 + i * nv + j % nv;
  };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int p = id(i, j), q = id(i + 1, j), r = id(i + 1, j + 1), o = id(i, j + 1);
      s << "f " << p << " " << q << " " << r << "\nf " << p << " " << r << " " << o << "\n";
    }
  }
  return s.str();
}

// Largest angle, degrees, between a rod vertex's normal and the rod's true
// normal there: radial on the side, +-z at a cap's centre; for the rod whose
// axis is at x = x0. Vertices on a cap's rim (a 90-degree edge) are skipped.
double worst_rod_normal(const hio::LoadedPoints& L, double r, double len, double x0 = 0) {
  REQUIRE(L.normals.size() == 3 * L.count);
  double worst = 0;
  for (std::size_t i = 0; i < L.count; ++i) {
    const double p[3] = {L.xyz[3 * i] - x0, L.xyz[3 * i + 1], L.xyz[3 * i + 2]};
    const double* n = &L.normals[3 * i];
    const double rho = std::hypot(p[0], p[1]);
    if (rho > 2 * r) continue;  // another rod's point
    double want[3] = {0, 0, 0};
    if (rho < 1e-12) {
      want[2] = p[2] > 0 ? 1 : -1;
    } else if (std::abs(std::abs(p[2]) - len / 2) < 1e-6 && std::abs(rho - r) < 1e-6) {  // float files
      continue;
    } else {
      want[0] = p[0] / rho;
      want[1] = p[1] / rho;
    }
    const double c = n[0] * want[0] + n[1] * want[1] + n[2] * want[2];
    const double deg = std::acos(std::min(1.0, c)) * 180 / 3.14159265358979323846;
    worst = std::max(worst, deg);
  }
  return worst;
}

}  // namespace

TEST_SUITE("host.inputs.readers") {

TEST_CASE("LZF: literal runs, back references, overlapping copies; corrupt streams refused") {
  const unsigned char a[] = {0x03, 'a', 'b', 'c', 'd', 0x40, 0x03, 0x60, 0x00};
  // "abcd", then 4 bytes from 4 back ("abcd"), then 5 bytes from 1 back ("ddddd").
  const std::vector<unsigned char> out = hio::lzf_decompress(a, sizeof a, 13);
  CHECK(std::string(out.begin(), out.end()) == "abcdabcdddddd");
  CHECK_THROWS_WITH_AS(hio::lzf_decompress(a, sizeof a, 12), doctest::Contains("more data"), std::runtime_error);
  const unsigned char before_start[] = {0x00, 'a', 0x40, 0x05};
  CHECK_THROWS_WITH_AS(hio::lzf_decompress(before_start, sizeof before_start, 5),
                       doctest::Contains("before the start"), std::runtime_error);
  const unsigned char cut[] = {0x05, 'a', 'b'};
  CHECK_THROWS_WITH_AS(hio::lzf_decompress(cut, sizeof cut, 6), doctest::Contains("past the end"),
                       std::runtime_error);
}

TEST_CASE("PCD ascii, binary and binary_compressed give the written points and normals") {
  TempDir t;
  std::string ascii = pcd_header("x y z normal_x normal_y normal_z curvature", "4 4 4 4 4 4 4",
                                 "F F F F F F F", "1 1 1 1 1 1 1", 5, "ascii");
  for (int i = 0; i < 5; ++i) {
    std::ostringstream l;
    l << kP[i][0] << " " << kP[i][1] << " " << kP[i][2] << " " << kN[i][0] << " " << kN[i][1]
      << " " << kN[i][2] << " 0.5\n";
    ascii += l.str();
  }
  check_known(hio::load_object(t.write("a.pcd", ascii)), true);
  // Older PCL wrote "VERSION .7"; the version is otherwise not read.
  std::string old_version = ascii;
  old_version.replace(old_version.find("VERSION 0.7"), 11, "VERSION .7");
  check_known(hio::load_object(t.write("a7.pcd", old_version)), true);

  // Binary with an rgb field between, xyz as double, a uint8 pad field of COUNT 3.
  std::string bin = pcd_header("x y z rgb pad normal_x normal_y normal_z", "8 8 8 4 1 4 4 4",
                               "F F F U U F F F", "1 1 1 1 3 1 1 1", 5, "binary");
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) put<double>(bin, kP[i][k]);
    put<std::uint32_t>(bin, 0xffffffu);
    bin.append(3, '\x7f');
    for (int k = 0; k < 3; ++k) put<float>(bin, static_cast<float>(kN[i][k]));
  }
  const hio::LoadedPoints B = hio::load_object(t.write("b.pcd", bin));
  check_known(B, true);
  CHECK(B.format == "PCD (binary)");

  // binary_compressed: field after field, LZF.
  std::string raw;
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 5; ++i) put<float>(raw, static_cast<float>(kP[i][k]));
  }
  std::string cmp = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 5, "binary_compressed");
  const std::string z = lzf_literals(raw);
  put<std::uint32_t>(cmp, static_cast<std::uint32_t>(z.size()));
  put<std::uint32_t>(cmp, static_cast<std::uint32_t>(raw.size()));
  cmp += z;
  check_known(hio::load_object(t.write("c.pcd", cmp)), false);

  // --scale applies to the coordinates, not to the normals.
  hio::LoadOptions mm;
  mm.scale = 0.001;
  check_known(hio::load_object(t.write("a_mm.pcd", ascii), mm), true, 0.001);
}

TEST_CASE("PCD: non-finite points are dropped (sensor 'no return'), and said so") {
  TempDir t;
  std::string s = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 7, "ascii");
  for (int i = 0; i < 5; ++i) {
    std::ostringstream l;
    l << kP[i][0] << " " << kP[i][1] << " " << kP[i][2] << "\n";
    s += l.str();
    if (i == 2) s += "nan nan nan\n0 inf 0\n";
  }
  const hio::LoadedPoints L = hio::load_object(t.write("nan.pcd", s));
  check_known(L, false);
  REQUIRE(L.notes.size() == 1);
  CHECK(contains(L.notes[0], "2 of 7 PCD points have a non-finite"));
}

TEST_CASE("PCD: malformed headers and truncated data name the line or the field") {
  TempDir t;
  const std::string body = "0 0 0\n1 0 0\n";
  struct Bad {
    std::string name, text, says;
  };
  const std::vector<Bad> bad = {
      {"no_data.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\n", "before its DATA line"},
      {"size_count.pcd", pcd_header("x y z", "4 4", "F F F", "1 1 1", 2, "ascii") + body, "SIZE has 2"},
      {"bad_type.pcd", pcd_header("x y z", "4 4 4", "F Q F", "1 1 1", 2, "ascii") + body, "line 5: TYPE entry 2 'Q'"},
      {"bad_size.pcd", pcd_header("x y z", "4 3 4", "F F F", "1 1 1", 2, "ascii") + body, "field 'y': TYPE F with SIZE 3"},
      {"neg_size.pcd", pcd_header("x y z", "4 -4 4", "F F F", "1 1 1", 2, "ascii") + body, "line 4: SIZE entry 2 '-4'"},
      {"no_z.pcd", pcd_header("x y w", "4 4 4", "F F F", "1 1 1", 2, "ascii") + body, "must include x, y and z"},
      {"lzf4.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_lzf4") + body, "DATA 'binary_lzf4' is not supported"},
      {"keyword.pcd", "VERSION 0.7\nFIELDZ x y z\n", "line 2: unknown PCD header keyword 'FIELDZ'"},
      {"wh.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n" + body, "WIDTH * HEIGHT = 3 but POINTS = 2"},
      {"width.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH two\nDATA ascii\n" + body, "line 5: WIDTH needs one non-negative integer"},
      {"short_line.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "0 0 0\n1 0\n", "line 13: expected 3 values"},
      {"word.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "0 0 0\n1 zero 0\n", "line 13: value 2 'zero' is not a number"},
      {"few_lines.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, "ascii") + body + "\n\n\n\n", "file ends after 2"},
      {"short_bin.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 100, "binary") + std::string(120, '\0'), "only 120 bytes follow the header"},
      {"zero.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 0, "ascii"), "POINTS is 0"},
      // WIDTH * HEIGHT wrapped round to 2 in size_t; HEIGHT 0 switched the check off
      {"wrap.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9223372036854775809\nHEIGHT 2\nDATA ascii\n" + body,
       "WIDTH * HEIGHT = 9223372036854775809 * 2 overflows"},
      {"h0.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 7\nHEIGHT 0\nPOINTS 500\nDATA ascii\n" + body,
       "HEIGHT is 0"},
      // a keyword twice, a field twice, a VIEWPOINT of words: the last one won, or the first field
      {"two_widths.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nWIDTH 3\nDATA ascii\n" + body,
       "line 6: WIDTH is given again (first on line 5)"},
      {"two_x.pcd", pcd_header("x y z x", "4 4 4 4", "F F F F", "1 1 1 1", 2, "ascii") + "0 0 0 1\n1 0 0 1\n",
       "FIELDS names 'x' twice"},
      {"viewpoint.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nVIEWPOINT a b c d e f g\nDATA ascii\n" + body,
       "line 6: VIEWPOINT needs 7 finite numbers"},
      // a VERSION that is not a number, or none, or two; a hexadecimal value (strtod reads "0x1p3" as 8)
      {"banana.pcd", "VERSION banana\nFIELDS x y z\n", "line 1: VERSION needs one positive number (as 0.7 or .7), found 'banana'"},
      {"no_version.pcd", "VERSION\nFIELDS x y z\n", "line 1: VERSION needs one positive number (as 0.7 or .7), found ''"},
      {"two_versions.pcd", "VERSION 0.7 0.6\nFIELDS x y z\n", "found '0.7 0.6'"},
      {"hex.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "0 0 0\n0x1p3 0 0\n", "line 13: value 1 '0x1p3' is not a number"},
      {"neg_hex.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + "0 0 0\n1 -0X1 0\n", "line 13: value 2 '-0X1' is not a number"},
      // more lines than POINTS: the extra points were dropped without a word
      {"extra.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "ascii") + body + "0 1 0\n",
       "declares 2 points, but more data follows them (line 14)"},
  };
  for (const Bad& b : bad) {
    INFO(b.name);
    const std::string e = load_error(t.write(b.name, b.text));
    CHECK_MESSAGE(contains(e, b.says), e);
  }
  // binary_compressed: sizes that do not add up, a stream cut short.
  std::string raw(24, '\0');
  const std::string z = lzf_literals(raw);
  std::string c1 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  put<std::uint32_t>(c1, static_cast<std::uint32_t>(z.size()));
  put<std::uint32_t>(c1, 30);
  c1 += z;
  CHECK(contains(load_error(t.write("c1.pcd", c1)), "uncompressed size 30 bytes"));
  std::string c2 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  put<std::uint32_t>(c2, 1000);
  put<std::uint32_t>(c2, 24);
  c2 += z;
  CHECK(contains(load_error(t.write("c2.pcd", c2)), "compressed size 1000 bytes"));
  std::string c3 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  put<std::uint32_t>(c3, static_cast<std::uint32_t>(z.size() - 3));
  put<std::uint32_t>(c3, 24);
  c3 += z.substr(0, z.size() - 3);
  CHECK(contains(load_error(t.write("c3.pcd", c3)), "LZF stream"));
  // PCL pads with fields named "_", which may repeat.
  CHECK(hio::load_object(t.write("pad.pcd", pcd_header("x _ y _ z", "4 4 4 4 4", "F F F F F", "1 1 1 1 1", 2, "ascii") +
                                                "0 9 0 9 0\n1 9 0 9 0\n"))
            .count == 2);
  // More data than declared, as the ascii case above: the points were dropped without a word.
  std::string extra(36, '\0');
  extra[30] = 1;
  std::string e = load_error(t.write("extra_bin.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary") + extra));
  CHECK_MESSAGE(contains(e, "the header declares 2 points of 12 bytes (24 bytes), but 36 bytes follow the header, not all"), e);
  // PCL before 1.9 grew binary files by a page: zeros after the data load.
  const std::string paged = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary");
  std::string page = paged;
  for (float v : {0.f, 0.f, 0.f, 0.05f, 0.f, 0.f}) put<float>(page, v);
  page += std::string(4096 - paged.size(), '\0');
  CHECK(hio::load_object(t.write("paged.pcd", page)).count == 2);
  std::string c4 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  put<std::uint32_t>(c4, static_cast<std::uint32_t>(z.size()));
  put<std::uint32_t>(c4, 24);
  c4 += z + "junk";
  e = load_error(t.write("c4.pcd", c4));
  CHECK_MESSAGE(contains(e, "compressed size " + std::to_string(z.size()) + " bytes, but " +
                                std::to_string(z.size() + 4) + " follow the size words, not all"), e);
  std::string c6 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, "binary_compressed");
  put<std::uint32_t>(c6, static_cast<std::uint32_t>(z.size()));
  put<std::uint32_t>(c6, 24);
  c6 += z + std::string(3000, '\0');  // PCL's page padding
  CHECK(hio::load_object(t.write("c6.pcd", c6)).count >= 1);
  // POINTS * point size past 2^64 was shown wrapped (as 0).
  std::string c5 = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", std::size_t{1} << 62, "binary_compressed");
  put<std::uint32_t>(c5, static_cast<std::uint32_t>(z.size()));
  put<std::uint32_t>(c5, 24);
  c5 += z;
  e = load_error(t.write("c5.pcd", c5));
  CHECK_MESSAGE(contains(e, "uncompressed size 24 bytes, but POINTS * point size = 55340232221128654848"), e);
}

TEST_CASE("XYZ: blanks or commas, 3 or 6 columns, comments; errors name line and field") {
  TempDir t;
  std::string three = "# x y z\n", six;
  for (int i = 0; i < 5; ++i) {
    std::ostringstream a, b;
    a << kP[i][0] << ", " << kP[i][1] << ", " << kP[i][2] << "\n\n";
    b << kP[i][0] << " " << kP[i][1] << "\t" << kP[i][2] << " " << kN[i][0] << " " << kN[i][1]
      << " " << kN[i][2] << "  # point " << i << "\n";
    three += a.str();
    six += b.str();
  }
  check_known(hio::load_object(t.write("a.xyz", three)), false);
  check_known(hio::load_object(t.write("b.xyz", six)), true);
  CHECK(contains(load_error(t.write("c.xyz", "0 0 0\n1 2\n")), "line 2: expected 3 (x y z) or 6"));
  CHECK(contains(load_error(t.write("d.xyz", "0 0 0\n1 abc 0\n")), "line 2: field y 'abc' is not a number"));
  // strtod reads hexadecimal; a point file of it is damaged or not one
  CHECK(contains(load_error(t.write("hex1.xyz", "0 0 0\n0x10 0 0\n")), "line 2: field x '0x10' is not a number"));
  CHECK(contains(load_error(t.write("hex2.xyz", "0 0 0\n1 +0x1p-3 0\n")), "line 2: field y '+0x1p-3' is not a number"));
  CHECK(contains(load_error(t.write("e.xyz", "0 0 0\n\n1 0 nan\n")), "line 3: field z is not finite"));
  CHECK(contains(load_error(t.write("f.xyz", "0 0 0\n1 0 0 0 0 1\n")), "line 2: 6 numbers, but line 1 has 3"));
  CHECK(contains(load_error(t.write("g.xyz", "# nothing\n\n")), "no points"));
  // An empty comma-separated field made the next one take its place.
  std::string e = load_error(t.write("h.xyz", "0,0,0\n0.01,,0.02,0.03\n"));
  CHECK_MESSAGE(contains(e, "line 2: comma-separated field 2 is empty"), e);
  e = load_error(t.write("i.xyz", "0,0,0\n,0.01, 0.02 ,0.03\r\n"));
  CHECK_MESSAGE(contains(e, "line 2: comma-separated field 1 is empty"), e);
  // A trailing comma moves no field: it loads.
  CHECK(hio::load_object(t.write("trail.xyz", "0,0,0,\n0.01, 0.02 ,0.03, \r\n0,0.01,0,\n")).count == 3);
  // Control bytes in a token are shown escaped: a NUL cut the message short,
  // an escape sequence acted on the terminal.
  e = load_error(t.write("j.xyz", std::string("0 0 1\0abc\n", 10)));
  CHECK_MESSAGE(contains(e, "line 1: field z '1\\x00abc' is not a number"), e);
  e = load_error(t.write("k.xyz", "0 0 \x1b[2J\n"));
  CHECK_MESSAGE(contains(e, "field z '\\x1b[2J' is not a number"), e);
  // UTF-16 text is converted for .xyzn as for .xyz.
  const auto utf16le = [](const std::string& a) {
    std::string u = "\xff\xfe";
    for (char c : a) u += std::string(1, c) + '\0';
    return u;
  };
  for (const char* name : {"u16.xyz", "u16.xyzn"}) {
    INFO(name);
    const hio::LoadedPoints L = hio::load_object(t.write(name, utf16le(three)));
    check_known(L, false);
    CHECK(std::find(L.notes.begin(), L.notes.end(), "UTF-16 text converted to UTF-8 before reading") != L.notes.end());
  }
}

TEST_CASE("vertex-only PLY: ascii and binary of both byte orders, normals kept") {
  TempDir t;
  const std::string props =
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property float nx\nproperty float ny\nproperty float nz\n";
  std::string a = "ply\nformat ascii 1.0\ncomment made by test_inputs\nelement vertex 5\n" + props +
                  "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
  std::string le = "ply\nformat binary_little_endian 1.0\nelement vertex 5\n" + props + "end_header\n";
  std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 5\n" + props + "end_header\n";
  for (int i = 0; i < 5; ++i) {
    std::ostringstream l;
    l << kP[i][0] << " " << kP[i][1] << " " << kP[i][2] << " 200 " << kN[i][0] << " " << kN[i][1]
      << " " << kN[i][2] << "\n";
    a += l.str();
    for (int k = 0; k < 3; ++k) put<float>(le, static_cast<float>(kP[i][k]));
    le.push_back('\x01');
    for (int k = 0; k < 3; ++k) put<float>(le, static_cast<float>(kN[i][k]));
    for (int k = 0; k < 3; ++k) put_be<float>(be, static_cast<float>(kP[i][k]));
    be.push_back('\x01');
    for (int k = 0; k < 3; ++k) put_be<float>(be, static_cast<float>(kN[i][k]));
  }
  check_known(hio::load_object(t.write("a.ply", a)), true);
  const hio::LoadedPoints L = hio::load_object(t.write("le.ply", le));
  check_known(L, true);
  CHECK(L.point_cloud);
  check_known(hio::load_object(t.write("be.ply", be)), true);
  // Truncated binary: a clear error, not zeros.
  CHECK(contains(load_error(t.write("cut.ply", le.substr(0, le.size() - 10))), "truncated"));
  // NaN in ASCII names the line and the property.
  std::string n = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n0 0 0\n0 nan 0\n";
  CHECK(contains(load_error(t.write("nan.ply", n)), "line 9: non-finite coordinate at vertex 1 (property y)"));
}

TEST_CASE("truncated binary STL: the declared triangle count against the size") {
  TempDir t;
  std::string stl(80, ' ');
  put<std::uint32_t>(stl, 2);
  for (int f = 0; f < 2; ++f) {
    for (int k = 0; k < 12; ++k) put<float>(stl, static_cast<float>(k * (f + 1)) * 0.01f);
    stl.append(2, '\0');
  }
  const hio::LoadedPoints L = hio::load_object(t.write("ok.stl", stl));
  CHECK(L.faces == 2);
  CHECK(contains(load_error(t.write("cut.stl", stl.substr(0, stl.size() - 7))),
                 "declares 2 triangles (84 + 50 * 2 = 184 bytes), the file has 177 bytes"));
  CHECK(contains(load_error(t.write("tiny.stl", stl.substr(0, 40))), "shorter than the 84-byte header"));
  // Longer than declared: not "truncated"; and with a header that starts
  // with "solid", assimp read it as ASCII ("no vertices").
  std::string e = load_error(t.write("long.stl", stl + "x"));
  CHECK_MESSAGE(contains(e, "declares 2 triangles (84 + 50 * 2 = 184 bytes), the file has 185 bytes (1 more than that"), e);
  const std::string solid = "solid binary" + stl.substr(12);
  CHECK(hio::load_object(t.write("solid.stl", solid)).faces == 2);
  e = load_error(t.write("solid_long.stl", solid + std::string(50, '\0')));
  CHECK_MESSAGE(contains(e, "the file has 234 bytes (50 more than that"), e);
  e = load_error(t.write("solid_tiny.stl", solid.substr(0, 83)));
  CHECK_MESSAGE(contains(e, "(and not ASCII: it holds control bytes)"), e);
}

TEST_CASE("ASCII STL: 'solid' after spaces loads; other first lines name what they found") {
  TempDir t;
  std::string body;
  const char* facets[4][3] = {{"0 0 0", "0.05 0 0", "0 0.05 0"}, {"0 0 0", "0.05 0 0", "0 0 0.05"},
                              {"0 0 0", "0 0.05 0", "0 0 0.05"}, {"0.05 0 0", "0 0.05 0", "0 0 0.05"}};
  for (const auto& f : facets) {
    body += "facet normal 0 0 0\nouter loop\n";
    for (const char* v : f) body += std::string("vertex ") + v + "\n";
    body += "endloop\nendfacet\n";
  }
  body += "endsolid tet\n";
  CHECK(hio::load_object(t.write("tet.STL", "solid tet\n" + body)).count == 4);
  // assimp skips spaces and tabs before the keyword; the size check once
  // refused this file as a binary STL of the wrong size.
  CHECK(hio::load_object(t.write("lead.stl", " \t solid tet\n" + body)).count == 4);
  CHECK(hio::load_object(t.write("bom.stl", "\xEF\xBB\xBFsolid tet\n" + body)).count == 4);
  std::string e = load_error(t.write("upper.stl", "SOLID tet\n" + body));
  CHECK_MESSAGE(contains(e, "ASCII STL: the keyword 'SOLID' must be written 'solid', in lower case"), e);
  e = load_error(t.write("blank.stl", "\nsolid tet\n" + body));
  CHECK_MESSAGE(contains(e, "ASCII STL: the first line must start with 'solid', found an empty line"), e);
  e = load_error(t.write("name.stl", "tet\n" + body));
  CHECK_MESSAGE(contains(e, "ASCII STL: the first line must start with 'solid', found 'tet' (nor is it a binary STL: "), e);
}

}  // TEST_SUITE

TEST_SUITE("host.inputs.prepare") {

TEST_CASE("voxel grid: cell centroids, file order, normals averaged") {
  hio::LoadedPoints L;
  // Two cells of 1 m: four points in [0,1)^3 and two in [2,3)x[0,1)^2.
  L.xyz = {0.1, 0.1, 0.1, 0.3, 0.1, 0.1, 2.5, 0.5, 0.5, 0.1, 0.3, 0.1, 0.1, 0.1, 0.3, 2.7, 0.5, 0.5};
  L.normals = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  L.count = 6;
  REQUIRE(hio::voxel_downsample(L, 1.0) == 2);
  CHECK(L.xyz[0] == doctest::Approx(0.15));
  CHECK(L.xyz[1] == doctest::Approx(0.15));
  CHECK(L.xyz[2] == doctest::Approx(0.15));
  CHECK(L.xyz[3] == doctest::Approx(2.6));
  CHECK(L.normals[0] == doctest::Approx(std::sqrt(0.5)));
  CHECK(L.normals[1] == doctest::Approx(std::sqrt(0.5)));
  CHECK(L.normals[5] == doctest::Approx(1.0));
}

TEST_CASE("capacity: a cloud over it is down-sampled to fit, and the note says so") {
  hio::LoadedPoints L;
  L.xyz = sphere(50000, 0.04);
  L.count = 50000;
  hio::PrepareOptions o;
  o.capacity = 5000;
  const hio::PrepareReport r = hio::prepare(L, o);
  CHECK(L.count <= 5000);
  CHECK(L.count > 2500);  // the voxel is grown gently, not halving the cloud again and again
  CHECK(r.downsampled_from == 50000);
  REQUIRE(!L.notes.empty());
  CHECK(contains(L.notes.back(), "50000 points exceed the planner's capacity of 5000"));
  for (std::size_t i = 0; i < L.count; ++i) {  // centroids of sphere patches stay near it
    const double rr = std::sqrt(L.xyz[3 * i] * L.xyz[3 * i] + L.xyz[3 * i + 1] * L.xyz[3 * i + 1] +
                                L.xyz[3 * i + 2] * L.xyz[3 * i + 2]);
    REQUIRE(std::abs(rr - 0.04) < 0.5 * r.voxel_m + 1e-9);
  }
}

TEST_CASE("sparse mesh: area-uniform samples on the faces with outward face normals") {
  TempDir t;
  for (const bool inward : {false, true}) {
    INFO("inward winding " << inward);
    const std::string p = t.write(inward ? "cube_in.stl" : "cube.stl", cube_stl(0.1, inward));
    hio::LoadedPoints L = hio::load_object(p);
    REQUIRE(L.count == 8);
    REQUIRE(L.triangles.size() == 12 * 9);
    hio::PrepareOptions o;
    o.finger_width = 0.02;  // the cube's 100 mm edges are coarser: auto up-samples
    const hio::PrepareReport r = hio::prepare(L, o);
    CHECK(r.vertex_spacing_m == doctest::Approx(std::sqrt(2.0) * 0.1));
    CHECK(r.upsample_spacing_m == doctest::Approx(0.005));
    // Expected 0.06 m^2 / (5 mm)^2 = 2400 samples (each triangle rounds randomly).
    CHECK(r.upsampled_added > 2300);
    CHECK(r.upsampled_added < 2500);
    REQUIRE(L.normals.size() == L.xyz.size());
    std::size_t on_face = 0;
    for (std::size_t i = 0; i < L.count; ++i) {
      const double* q = &L.xyz[3 * i];
      const double* n = &L.normals[3 * i];
      const double m = std::max({std::abs(q[0]), std::abs(q[1]), std::abs(q[2])});
      REQUIRE(m == doctest::Approx(0.05).epsilon(1e-9));  // every point on the surface
      CHECK(n[0] * q[0] + n[1] * q[1] + n[2] * q[2] > 0);   // outward
      // A sample inside a face: its normal is that face's axis.
      int axis = -1, at_max = 0;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::abs(q[k]) - m) < 1e-12) {
          axis = k;
          ++at_max;
        }
      }
      if (at_max == 1) {
        ++on_face;
        CHECK(std::abs(n[axis]) == doctest::Approx(1.0));
      }
    }
    CHECK(on_face > 2000);
    REQUIRE(!L.notes.empty());
    CHECK(contains(L.notes.back(), "sparse mesh"));
  }
  // Dense enough (bottle.obj: 2.5 mm rings): auto leaves it alone.
  hio::LoadedPoints B = hio::load_object(kSource + "/data/bottle.obj");
  const std::size_t n = B.count;
  const hio::PrepareReport rb = hio::prepare(B, hio::PrepareOptions{});
  CHECK(rb.upsampled_added == 0);
  CHECK(rb.vertex_spacing_m < 0.02);
  CHECK(B.count == n);
}

TEST_CASE("mesh normals: a vertex takes its faces' normal, turned outward, on fine and uneven meshes") {
  // A 10 mm rod with 0.5 mm between a ring's vertices and 5 mm between rings:
  // a vertex's 12 nearest lie on its own ring, nearly on a line, so their PCA
  // normal is ill-defined; the faces give the radial normal exactly.
  TempDir t;
  const double r = 0.005, len = 0.2;
  const int n = 63;
  for (const bool inward : {false, true}) {
    for (const bool caps : {true, false}) {
      INFO("inward " << inward << ", caps " << caps);
      const std::string p = t.write("rod.obj", rod_obj(r, len, n, 0.005, caps, inward));
      hio::LoadedPoints L = hio::load_object(p);
      const auto count = static_cast<std::size_t>(41 * n + (caps ? 2 : 0));
      REQUIRE(L.count == count);
      REQUIRE(L.normals.empty());
      const hio::PrepareReport rep = hio::prepare(L, hio::PrepareOptions{});
      CHECK(rep.upsampled_added == 0);  // 5 mm edges: finer than the 20 mm finger
      CHECK(rep.faces == static_cast<std::size_t>(2 * 40 * n + (caps ? 2 * n : 0)));
      CHECK(rep.surfaces == 1);
      CHECK(rep.faces_turned == (inward ? rep.faces : 0u));
      CHECK(rep.conflicts == 0);
      CHECK(rep.copies == 0);
      CHECK(rep.open_edges == (caps ? 0u : static_cast<std::size_t>(2 * n)));  // the two rims
      CHECK(L.count == count);
      REQUIRE(!L.notes.empty());
      if (caps) {
        CHECK(rep.face_normals);
        CHECK(rep.inward_surfaces == (inward ? 1u : 0u));
        // by symmetry the area-weighted mean on a side vertex is radial (to the
        // rounding of the importer's float coordinates: ~1e-5 degrees)
        CHECK(worst_rod_normal(L, r, len) < 0.01);
        CHECK(rep.unclosed_edges == 0);
        CHECK(contains(L.notes.back(), std::string("normals from the mesh's faces (area-weighted at each of its 2585 "
                                                   "vertices; 1 closed surface, ") +
                                           (inward ? "5166" : "0") + " of 5166 faces turned"));
        CHECK(contains(L.notes.back(), "(1 surface wound inward)") == inward);
      } else {
        // open: which side is outside is unknown, so the core orients its own estimates
        CHECK_FALSE(rep.face_normals);
        CHECK(L.normals.empty());
        CHECK(contains(L.notes.back(), "carry no normals (the mesh is open (126 edges of one face only)"));
      }
      // --mesh-normals estimate: none (the core estimates them at the contacts)
      hio::LoadedPoints E = hio::load_object(p);
      hio::PrepareOptions est;
      est.mesh_normals = hio::MeshNormals::kEstimate;
      const hio::PrepareReport re = hio::prepare(E, est);
      CHECK(E.normals.empty());
      CHECK_FALSE(re.face_normals);
      CHECK(re.faces == 0);  // not even looked at
      CHECK(E.notes.empty());  // as asked: nothing to say
    }
  }
}

TEST_CASE("mesh normals: faces against their neighbours and shells wound inward are turned; the rest is named") {
  TempDir t;
  const double r = 0.005, len = 0.2;
  // One side triangle of the closed rod flipped: turned back, every normal radial.
  hio::LoadedPoints L = hio::load_object(t.write("flip.obj", rod_obj(r, len, 63, 0.005, true, false, 100)));
  hio::PrepareReport rep = hio::prepare(L, hio::PrepareOptions{});
  CHECK(rep.face_normals);
  CHECK(rep.faces_turned == 1);
  CHECK(rep.inward_surfaces == 0);
  CHECK(worst_rod_normal(L, r, len) < 0.01);
  CHECK(contains(L.notes.back(), "1 closed surface, 1 of 5166 faces turned;"));
  // Up-sampled (a 100 mm cube, one of its 12 triangles flipped): every point's normal outward.
  for (const int flip : {-1, 5}) {
    INFO("flipped triangle " << flip);
    hio::LoadedPoints C = hio::load_object(t.write("cube.stl", cube_stl(0.1, false, flip)));
    const hio::PrepareReport rc = hio::prepare(C, hio::PrepareOptions{});
    CHECK(rc.upsampled_added > 2300);
    CHECK(rc.faces_turned == (flip < 0 ? 0u : 1u));
    REQUIRE(rc.face_normals);
    REQUIRE(C.normals.size() == C.xyz.size());
    std::size_t outward = 0;
    for (std::size_t i = 0; i < C.count; ++i) {
      const double* q = &C.xyz[3 * i];
      const double* nn = &C.normals[3 * i];
      if (nn[0] * q[0] + nn[1] * q[1] + nn[2] * q[2] > 0) ++outward;
    }
    CHECK(outward == C.count);
  }
  // Two closed rods in one mesh, 50 mm apart, the second wound inward: each
  // surface is turned on its own.
  {
    hio::LoadedPoints A = hio::load_object(t.write("a.obj", rod_obj(r, len, 63, 0.005, true, false)));
    const hio::LoadedPoints B = hio::load_object(t.write("b.obj", rod_obj(r, len, 63, 0.005, true, true)));
    for (std::size_t i = 0; i < B.count; ++i) {
      A.xyz.insert(A.xyz.end(), {B.xyz[3 * i] + 0.05, B.xyz[3 * i + 1], B.xyz[3 * i + 2]});
    }
    for (std::size_t i = 0; i < B.triangles.size(); ++i) {
      A.triangles.push_back(B.triangles[i] + (i % 3 == 0 ? 0.05 : 0.0));
    }
    A.count += B.count;
    const hio::PrepareReport ra = hio::prepare(A, hio::PrepareOptions{});
    CHECK(ra.surfaces == 2);
    CHECK(ra.inward_surfaces == 1);
    CHECK(ra.faces_turned == 5166);  // every face of the second
    REQUIRE(ra.face_normals);
    CHECK(worst_rod_normal(A, r, len, 0.0) < 0.01);
    CHECK(worst_rod_normal(A, r, len, 0.05) < 0.01);
  }
  // A duplicated triangle: the copy is left out (else its three edges would
  // have three faces), and the rod is one closed surface again.
  {
    std::string text = rod_obj(r, len, 63, 0.005, true, false);
    const std::size_t f = text.find("\nf ") + 1;
    text += text.substr(f, text.find('\n', f) + 1 - f);
    hio::LoadedPoints D = hio::load_object(t.write("dup.obj", text));
    const hio::PrepareReport rd = hio::prepare(D, hio::PrepareOptions{});
    CHECK(rd.copies == 1);
    CHECK(rd.shared_edges == 0);
    CHECK(rd.surfaces == 1);
    REQUIRE(rd.face_normals);
    CHECK(worst_rod_normal(D, r, len) < 0.01);
    CHECK(contains(D.notes.back(), "1 closed surface, 0 of 5166 faces turned, 1 copy of a face left out"));
  }
  // An open tube stored twice, the copy wound the other way: with the copies
  // left out it is open again, not a closed two-sided sheet.
  {
    std::string one = rod_obj(r, len, 63, 0.005, false, false), two = one;
    for (std::size_t f = two.find("\nf "); f != std::string::npos; f = two.find("\nf ", f + 1)) {
      // "f a b c" -> "f a c b"
      const std::size_t e = two.find('\n', f + 1);
      std::istringstream in(two.substr(f + 3, e - f - 3));
      int a = 0, b = 0, c = 0;
      in >> a >> b >> c;
      one += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
    }
    hio::LoadedPoints S = hio::load_object(t.write("sheet2.obj", one));
    const hio::PrepareReport rs = hio::prepare(S, hio::PrepareOptions{});
    CHECK(rs.copies == static_cast<std::size_t>(2 * 40 * 63));
    CHECK(rs.open_edges == 126);
    CHECK_FALSE(rs.face_normals);
    CHECK(contains(S.notes.back(), "the mesh is open (126 edges of one face only)"));
  }
  // A fin: one triangle on an edge of the closed rod, out to a point of its
  // own. That edge has three faces, which the oriented faces cannot traverse
  // equally both ways, and the fin's two other edges are open.
  {
    std::string text = rod_obj(r, len, 63, 0.005, true, false);
    const std::size_t nv = 41 * 63 + 2;
    text = "v 0.02 0 0\n" + text;  // vertex 1; every other index moves up by one
    std::string shifted;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("f ", 0) == 0) {
        std::istringstream f(line.substr(2));
        int a = 0, b = 0, c = 0;
        f >> a >> b >> c;
        line = "f " + std::to_string(a + 1) + " " + std::to_string(b + 1) + " " + std::to_string(c + 1);
      }
      shifted += line + "\n";
    }
    shifted += "f 1 2 3\n";  // the rod's first two vertices, (r, 0, -len/2) and its ring neighbour
    hio::LoadedPoints X = hio::load_object(t.write("fin.obj", shifted));
    REQUIRE(X.count == nv + 1);
    const hio::PrepareReport rx = hio::prepare(X, hio::PrepareOptions{});
    CHECK(rx.shared_edges == 1);
    CHECK(rx.open_edges == 2);
    CHECK(rx.unclosed_edges == 3);
    CHECK_FALSE(rx.face_normals);
  }
  // Up-sampled but open (a cube without its first face): the samples carry no normals.
  {
    std::string cube = cube_stl(0.1, false);
    for (int k = 0; k < 2; ++k) {
      const std::size_t f = cube.find(" facet"), e = cube.find("endfacet\n", f) + 9;
      cube.erase(f, e - f);
    }
    hio::LoadedPoints C = hio::load_object(t.write("open_cube.stl", cube));
    const hio::PrepareReport rc = hio::prepare(C, hio::PrepareOptions{});
    CHECK(rc.upsampled_added > 1900);
    CHECK_FALSE(rc.face_normals);
    CHECK(C.normals.empty());
    CHECK(contains(C.notes.back(), "without normals (the mesh is open (4 edges of one face only)"));
  }
  // A Moebius strip: open, and its faces cannot all agree (one pair closes the twist).
  hio::LoadedPoints M = hio::load_object(t.write("moebius.obj", moebius_obj(0.05, 0.02, 40)));
  rep = hio::prepare(M, hio::PrepareOptions{});
  CHECK(rep.conflicts == 1);
  CHECK(rep.open_edges == 80);
  CHECK(rep.surfaces == 1);
  CHECK_FALSE(rep.face_normals);
  CHECK(M.normals.empty());
  CHECK(contains(M.notes.back(), "the mesh is open (80 edges of one face only)"));
  // A Klein bottle: closed, but its faces cannot all agree.
  hio::LoadedPoints K = hio::load_object(t.write("klein.obj", klein_obj(0.05, 0.015, 40, 21)));
  REQUIRE(K.count == 40 * 21u);
  rep = hio::prepare(K, hio::PrepareOptions{});
  CHECK(rep.faces == 2 * 40 * 21u);
  CHECK(rep.open_edges == 0);
  CHECK(rep.shared_edges == 0);
  CHECK(rep.surfaces == 1);
  CHECK(rep.conflicts >= 1);
  CHECK_FALSE(rep.face_normals);
  CHECK(K.normals.empty());
  INFO(K.notes.back());
  CHECK(contains(K.notes.back(), "carry no normals (its faces cannot all be wound alike ("));
  CHECK(contains(K.notes.back(), "(a non-orientable surface: wound from one face, "));
  // A point on no face (a cloud's point beside the mesh): no face normal for it, so none at all.
  hio::LoadedPoints P = hio::load_object(t.write("rod.obj", rod_obj(r, len, 63, 0.005, true, false)));
  P.xyz.insert(P.xyz.end(), {0.03, 0.0, 0.0});
  ++P.count;
  rep = hio::prepare(P, hio::PrepareOptions{});
  CHECK(rep.bare_points == 1);
  CHECK_FALSE(rep.face_normals);
  CHECK(contains(P.notes.back(), "carry no normals (1 of its points is on no face)"));
  // Normals the points already have (as a file's), all +z on the closed rod:
  // at the bottom cap's centre, behind every face around it, they point into
  // the surface; at the bottom rim they are tangent to the side's faces, so
  // not behind all of them. auto takes the faces' instead; file keeps them.
  for (const auto mode : {hio::MeshNormals::kAuto, hio::MeshNormals::kFile}) {
    hio::LoadedPoints F = hio::load_object(t.write("rod.obj", rod_obj(r, len, 63, 0.005, true, false)));
    F.normals.assign(3 * F.count, 0.0);
    for (std::size_t i = 0; i < F.count; ++i) F.normals[3 * i + 2] = 1;
    hio::PrepareOptions po;
    po.mesh_normals = mode;
    const hio::PrepareReport rf = hio::prepare(F, po);
    REQUIRE(F.normals.size() == 3 * F.count);
    CHECK(rf.file_normals_inward == 1);
    const bool kept = mode == hio::MeshNormals::kFile;
    CHECK(rf.face_normals == !kept);
    if (kept) {
      for (std::size_t i = 0; i < F.count; ++i) REQUIRE(F.normals[3 * i + 2] == 1.0);
    } else {
      CHECK(worst_rod_normal(F, r, len) < 0.01);
    }
  }
}

TEST_CASE("normals of a cloud: toward the viewpoint when given, else away from the centroid") {
  static slicegrasp::Octree<20000, 20000> tree;
  hio::LoadedPoints L;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      L.xyz.insert(L.xyz.end(), {i * 0.002, j * 0.002, 0.0});
    }
  }
  L.count = 1600;
  for (const double side : {1.0, -1.0}) {
    const double vp[3] = {0.04, 0.04, side * 0.5};
    hio::estimate_cloud_normals(L, tree, vp);
    REQUIRE(L.normals.size() == 3 * L.count);
    for (std::size_t i = 0; i < L.count; ++i) REQUIRE(L.normals[3 * i + 2] == doctest::Approx(side));
    CHECK(contains(L.notes.back(), "toward the viewpoint"));
  }
  hio::LoadedPoints S;
  S.xyz = sphere(3000, 0.04, 0.1, 0, 0);
  S.count = 3000;
  hio::estimate_cloud_normals(S, tree, nullptr);
  for (std::size_t i = 0; i < S.count; ++i) {
    const double d[3] = {S.xyz[3 * i] - 0.1, S.xyz[3 * i + 1], S.xyz[3 * i + 2]};
    const double c = (d[0] * S.normals[3 * i] + d[1] * S.normals[3 * i + 1] + d[2] * S.normals[3 * i + 2]) / 0.04;
    REQUIRE(c > 0.95);  // outward, close to the true normal
  }
}

namespace {

// Coaxial closed rods (rod_obj(), caps on) in one mesh, each given its
// radius, length, winding and the side its normals must face: +1 away from
// the axis, -1 toward it.
struct CoaxialRod {
  double r, len;
  bool inward;
  int faces_out;
};

hio::LoadedPoints coaxial_rods(TempDir& t, const std::vector<CoaxialRod>& rods) {
  hio::LoadedPoints A;
  for (const CoaxialRod& c : rods) {
    const hio::LoadedPoints B = hio::load_object(t.write("part.obj", rod_obj(c.r, c.len, 63, 0.005, true, c.inward)));
    A.xyz.insert(A.xyz.end(), B.xyz.begin(), B.xyz.end());
    A.triangles.insert(A.triangles.end(), B.triangles.begin(), B.triangles.end());
    A.count += B.count;
  }
  return A;
}

// The worst angle, degrees, between a point's normal and its rod's closed
// form (radial on the side, axial at a cap's centre; the rims are skipped),
// turned by the rod's faces_out.
double worst_coaxial_normal(const hio::LoadedPoints& L, const std::vector<CoaxialRod>& rods) {
  REQUIRE(L.normals.size() == 3 * L.count);
  double worst = 0;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < L.count; ++i) {
    const double* p = &L.xyz[3 * i];
    const double* n = &L.normals[3 * i];
    const double rho = std::hypot(p[0], p[1]);
    for (const CoaxialRod& c : rods) {
      double want[3] = {0, 0, 0};
      if (rho < 1e-12 && std::abs(std::abs(p[2]) - c.len / 2) < 1e-6) {
        want[2] = p[2] > 0 ? 1 : -1;
      } else if (std::abs(rho - c.r) < 1e-6 && std::abs(p[2]) < c.len / 2 - 1e-6) {
        want[0] = p[0] / rho;
        want[1] = p[1] / rho;
      } else {
        continue;
      }
      const double cs = c.faces_out * (n[0] * want[0] + n[1] * want[1] + n[2] * want[2]);
      worst = std::max(worst, std::acos(std::min(1.0, cs)) * 180 / 3.14159265358979323846);
      ++checked;
    }
  }
  CHECK(checked > L.count / 2);
  return worst;
}

}  // namespace

// The closed-form normals of coaxial_rods()'s points, as a file would give
// them: radial on a side, axial at a cap's centre, and between the two at a
// rim; each turned by its rod's faces_out.
void set_coaxial_normals(hio::LoadedPoints& L, const std::vector<CoaxialRod>& rods) {
  L.normals.assign(3 * L.count, 0.0);
  for (std::size_t i = 0; i < L.count; ++i) {
    const double* p = &L.xyz[3 * i];
    const double rho = std::hypot(p[0], p[1]);
    for (const CoaxialRod& c : rods) {
      const bool centre = rho < 1e-12 && std::abs(std::abs(p[2]) - c.len / 2) < 1e-6;
      if (!centre && std::abs(rho - c.r) > 1e-6) continue;
      double n[3] = {centre ? 0 : p[0] / rho, centre ? 0 : p[1] / rho, 0};
      if (std::abs(std::abs(p[2]) - c.len / 2) < 1e-6) n[2] = p[2] > 0 ? 1 : -1;  // a cap's centre or rim
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int k = 0; k < 3; ++k) L.normals[3 * i + static_cast<std::size_t>(k)] = c.faces_out * n[k] / l;
    }
  }
}

TEST_CASE("mesh normals: the file's normals are checked against a closed mesh's faces, surface by surface") {
  TempDir t;
  // A tube with a sealed bore: the outer rod (20 mm across, 200 mm long) and
  // the bore's wall (10 mm, 100 mm), whose outside faces the hollow. The
  // faces wind every surface as a solid, so the bore's correct normals are
  // behind all of its faces: it may be a cavity, and is not counted.
  const std::vector<CoaxialRod> tube{{0.01, 0.2, false, +1}, {0.005, 0.1, true, -1}};
  {
    hio::LoadedPoints L = coaxial_rods(t, tube);
    set_coaxial_normals(L, tube);
    const hio::PrepareReport r = hio::prepare(L, hio::PrepareOptions{});
    CHECK(r.file_normals);
    CHECK(r.file_normals_inward == 0);
    CHECK(worst_coaxial_normal(L, tube) < 1e-4);  // as given, to float rounding
  }
  // All of them turned: the outer rod encloses the most volume, so nothing is
  // around it, and its 2585 vertices all point in; auto takes the faces'.
  {
    hio::LoadedPoints L = coaxial_rods(t, tube);
    set_coaxial_normals(L, tube);
    for (double& c : L.normals) c = -c;
    const hio::PrepareReport r = hio::prepare(L, hio::PrepareOptions{});
    CHECK(r.file_normals_inward == 2585);
    CHECK(r.face_normals);
    CHECK(contains(L.notes.front(), "at 2585 of the 3910 vertices of its closed surfaces"));
  }
  // Two rods side by side, the smaller one's normals all turned: it might be
  // a cavity for all the check knows (it looks at no other surface), so only
  // a surface turned in part, or the largest, is caught.
  {
    hio::LoadedPoints L = coaxial_rods(t, {{0.01, 0.2, false, +1}});
    const std::vector<CoaxialRod> small{{0.005, 0.1, false, +1}};
    hio::LoadedPoints S = coaxial_rods(t, small);
    set_coaxial_normals(L, {{0.01, 0.2, false, +1}});
    set_coaxial_normals(S, small);
    for (std::size_t i = 0; i < S.count; ++i) {
      L.xyz.insert(L.xyz.end(), {S.xyz[3 * i] + 0.05, S.xyz[3 * i + 1], S.xyz[3 * i + 2]});
      L.normals.insert(L.normals.end(), {-S.normals[3 * i], -S.normals[3 * i + 1], -S.normals[3 * i + 2]});
    }
    for (std::size_t i = 0; i < S.triangles.size(); ++i) {
      L.triangles.push_back(S.triangles[i] + (i % 3 == 0 ? 0.05 : 0.0));
    }
    L.count += S.count;
    hio::LoadedPoints M = L;
    CHECK(hio::prepare(L, hio::PrepareOptions{}).file_normals_inward == 0);
    // the smaller rod's first vertex turned back out: it disagrees with the
    // file's own winding of that rod (1,324 of its 1,325 vertices behind)
    M.normals[3 * 2585] = -M.normals[3 * 2585];
    M.normals[3 * 2585 + 1] = -M.normals[3 * 2585 + 1];
    M.normals[3 * 2585 + 2] = -M.normals[3 * 2585 + 2];
    const hio::PrepareReport rm = hio::prepare(M, hio::PrepareOptions{});
    CHECK(rm.file_normals_inward == 1);
    CHECK(rm.face_normals);  // and auto takes the faces' for both rods
  }
  // The closed rod with its normals turned in on its y < 0 half, beside an
  // open triangle (whose side nothing tells): the rod is still checked, and
  // warned about, but the faces, open in part, would give no normals at all,
  // so auto keeps the file's, as file does. (With an open surface around, no
  // surface is known to be outermost, so a rod turned in whole would pass.)
  for (const auto mode : {hio::MeshNormals::kAuto, hio::MeshNormals::kFile}) {
    hio::LoadedPoints L = coaxial_rods(t, {{0.01, 0.2, false, +1}});
    set_coaxial_normals(L, {{0.01, 0.2, false, +1}});
    std::size_t half = 0;
    for (std::size_t i = 0; i < L.count; ++i) {
      if (!(L.xyz[3 * i + 1] < 0)) continue;
      ++half;
      for (std::size_t k = 0; k < 3; ++k) L.normals[3 * i + k] = -L.normals[3 * i + k];
    }
    REQUIRE(half == 31 * 41);
    const double tri[9] = {0.05, 0, 0, 0.06, 0, 0, 0.05, 0.01, 0};
    for (int k = 0; k < 9; ++k) {
      L.xyz.push_back(tri[k]);
      L.triangles.push_back(tri[k]);
      L.normals.push_back(k % 3 == 2 ? 1.0 : 0.0);
    }
    L.count += 3;
    hio::PrepareOptions po;
    po.mesh_normals = mode;
    const hio::PrepareReport r = hio::prepare(L, po);
    CHECK(r.file_normals_inward == half);
    CAPTURE(L.notes.front());
    CHECK(r.file_normals);
    CHECK(contains(L.notes.front(), "warning: the file's vertex normals point inward at 1271 of the 2585 vertices of "
                                    "its closed surfaces (behind every face around them); kept, as "));
    if (mode == hio::MeshNormals::kAuto) {
      CHECK(contains(L.notes.front(), "kept, as the faces do not close the whole mesh and give none"));
    }
  }
  // A 14-degree wedge (a prism 40 mm deep, 10 mm across its back, 50 mm
  // tall), each vertex given the normal of one of its own faces, as an
  // exporter may. At the knife edge's lower end (0, 0, 0) the upper side has
  // two triangles and the lower side one, so the lower side's normal is
  // more than 90 degrees from the area-weighted sum of the faces around it
  // (1e-3 - 0.97 x 2e-3 < 0, in m^2), yet on one of them: outward.
  {
    const double L = 0.05;
    const std::array<std::array<double, 3>, 6> v{{{0, 0, 0}, {-0.04, 0.005, 0}, {-0.04, -0.005, 0},
                                                  {0, 0, L}, {-0.04, 0.005, L}, {-0.04, -0.005, L}}};
    // A0 B0 C0 A1 B1 C1 = 0..5; the upper side split by A0-B1, the lower by C0-A1
    const std::vector<std::array<std::size_t, 3>> f{{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                                                    {0, 3, 2}, {2, 3, 5}, {1, 2, 5}, {1, 5, 4}};
    const auto normal = [&](const std::array<std::size_t, 3>& tri) {
      std::array<double, 3> a{}, b{}, n{};
      for (std::size_t k = 0; k < 3; ++k) {
        a[k] = v[tri[1]][k] - v[tri[0]][k];
        b[k] = v[tri[2]][k] - v[tri[0]][k];
      }
      n = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double& c : n) c /= l;
      return n;
    };
    // each vertex's normal: its face in `pick` (wound outward above)
    const std::array<std::size_t, 6> pick{4, 0, 0, 2, 1, 1};  // A0: lower side; A1: upper side; the rest a cap
    std::ostringstream obj;
    obj.precision(17);
    for (std::size_t i = 0; i < 6; ++i) {
      const std::array<double, 3> n = normal(f[pick[i]]);
      obj << "v " << v[i][0] << " " << v[i][1] << " " << v[i][2] << "\nvn " << n[0] << " " << n[1] << " " << n[2]
          << "\n";
    }
    for (const auto& tri : f) {
      obj << "f";
      for (const std::size_t k : tri) obj << " " << k + 1 << "//" << k + 1;
      obj << "\n";
    }
    hio::LoadedPoints W = hio::load_object(t.write("wedge.obj", obj.str()));
    REQUIRE(W.count == 6);
    hio::PrepareOptions po;
    po.upsample = hio::Upsample::kOff;
    const hio::PrepareReport r = hio::prepare(W, po);
    CHECK(r.file_normals);
    CHECK(r.file_normals_inward == 0);
  }
}

TEST_CASE("mesh normals: a mesh file's own vertex normals are read and used as given; --mesh-normals chooses") {
  TempDir t;
  const double r = 0.005, len = 0.2;
  const auto inward = [](double x, double y, double z) {
    std::array<double, 3> n = sgtest::rod_normal(x, y, z);
    for (double& c : n) c = -c;
    return n;
  };
  // An open rod, whose faces cannot tell its outside: the file's radial normals do.
  const std::string open = t.write("open.obj", sgtest::with_vertex_normals(rod_obj(r, len, 63, 0.005, false, false), sgtest::rod_normal));
  hio::LoadedPoints L = hio::load_object(open);
  REQUIRE(L.count == 41 * 63u);
  CHECK(worst_rod_normal(L, r, len) < 1e-4);  // the file's, to float rounding
  hio::PrepareReport rep = hio::prepare(L, hio::PrepareOptions{});  // auto: the file's
  CHECK(rep.file_normals);
  CHECK_FALSE(rep.face_normals);
  CHECK(rep.faces == 0);  // the faces are looked at (open: no check), not reported
  CHECK(worst_rod_normal(L, r, len) < 1e-4);
  CHECK(contains(L.notes.back(), "normals from the file (at each of its 2583 vertices"));
  for (const auto mode : {hio::MeshNormals::kFaces, hio::MeshNormals::kEstimate}) {
    hio::LoadedPoints M = hio::load_object(open);
    hio::PrepareOptions po;
    po.mesh_normals = mode;
    const hio::PrepareReport rm = hio::prepare(M, po);
    CHECK_FALSE(rm.file_normals);
    CHECK(M.normals.empty());  // faces: open, so none; estimate: none
    const bool faces = mode == hio::MeshNormals::kFaces;
    CHECK(contains(M.notes.front(), std::string("the file's vertex normals are not used (--mesh-normals ") +
                                        (faces ? "faces)" : "estimate)")));
    CHECK(M.notes.size() == (faces ? 2u : 1u));
    if (faces) CHECK(contains(M.notes.back(), "the mesh is open (126 edges of one face only)"));
  }
  // A closed rod whose file normals point inward: its faces tell the outside,
  // so auto takes theirs, with a note; file keeps the file's, with a warning.
  const std::string in = t.write("in.obj", sgtest::with_vertex_normals(rod_obj(r, len, 63, 0.005, true, false), inward));
  for (const auto mode : {hio::MeshNormals::kAuto, hio::MeshNormals::kFile, hio::MeshNormals::kFaces}) {
    CAPTURE(static_cast<int>(mode));
    hio::LoadedPoints M = hio::load_object(in);
    REQUIRE(M.count == 2585);
    hio::PrepareOptions po;
    po.mesh_normals = mode;
    const hio::PrepareReport rm = hio::prepare(M, po);
    const bool kept = mode == hio::MeshNormals::kFile;
    CHECK(rm.face_normals == !kept);
    CHECK(rm.file_normals == kept);
    // all but the 2 x 63 rim vertices, whose inward radial normals lie in their caps' planes
    CHECK(rm.file_normals_inward == (mode == hio::MeshNormals::kFaces ? 0u : 2459u));
    if (kept) {
      for (double& c : M.normals) c = -c;
      CHECK(contains(M.notes.front(), "warning: the file's vertex normals point inward at 2459 of the 2585 "
                                      "vertices of its closed surfaces"));
      CHECK(contains(M.notes.front(), "kept, as --mesh-normals file asks"));
    } else if (mode == hio::MeshNormals::kAuto) {
      CHECK(contains(M.notes.front(), "point inward at 2459 of the 2585 vertices of its closed surfaces (behind "
                                      "every face around them): normals from the faces instead"));
      CHECK(M.notes.size() == 2u);  // and how the faces were turned, not "not used (--mesh-normals ...)"
      CHECK(contains(M.notes.back(), "normals from the mesh's faces"));
      CHECK(rm.faces == 5166);
    }
    CHECK(worst_rod_normal(M, r, len) < 0.01);
  }
  // One vertex normal of the closed rod turned in, at (r, 0, 0): auto takes
  // the faces' at every vertex; the outward file normals are used as given.
  const auto one_in = [](double x, double y, double z) {
    std::array<double, 3> n = sgtest::rod_normal(x, y, z);
    if (x > 0 && y == 0 && std::abs(z) < 1e-9) n = {-1, 0, 0};
    return n;
  };
  for (const bool turned : {false, true}) {
    const std::string f = t.write("one.obj", sgtest::with_vertex_normals(rod_obj(r, len, 63, 0.005, true, turned),
                                                                         one_in));
    for (const auto mode : {hio::MeshNormals::kAuto, hio::MeshNormals::kFile}) {
      hio::LoadedPoints M = hio::load_object(f);
      hio::PrepareOptions po;
      po.mesh_normals = mode;
      const hio::PrepareReport rm = hio::prepare(M, po);
      CHECK(rm.file_normals_inward == 1);  // whichever way the faces are wound
      CHECK(rm.file_normals == (mode == hio::MeshNormals::kFile));
      CHECK(contains(M.notes.front(), "at 1 of the 2585 vertices"));
      if (mode == hio::MeshNormals::kAuto) CHECK(worst_rod_normal(M, r, len) < 0.01);
    }
  }
  {
    hio::LoadedPoints M = hio::load_object(t.write("out.obj", sgtest::with_vertex_normals(
                                                                  rod_obj(r, len, 63, 0.005, true, true), sgtest::rod_normal)));
    const hio::PrepareReport rm = hio::prepare(M, hio::PrepareOptions{});
    CHECK(rm.file_normals);  // outward: the faces agree, wound inward or not
    CHECK(rm.file_normals_inward == 0);
    CHECK(worst_rod_normal(M, r, len) < 1e-4);
  }
  {  // open, inward: nothing tells the outside, and the file's are used as given
    hio::LoadedPoints M = hio::load_object(t.write("open_in.obj", sgtest::with_vertex_normals(
                                                                      rod_obj(r, len, 63, 0.005, false, false), inward)));
    const hio::PrepareReport rm = hio::prepare(M, hio::PrepareOptions{});
    CHECK(rm.file_normals);
    CHECK(rm.file_normals_inward == 0);
    for (double& c : M.normals) c = -c;
    CHECK(worst_rod_normal(M, r, len) < 1e-4);
  }
  // --mesh-normals file on a mesh without normals: none, and the note says so.
  hio::LoadedPoints N = hio::load_object(t.write("plain.obj", rod_obj(r, len, 63, 0.005, true, false)));
  REQUIRE(N.normals.empty());
  hio::PrepareOptions po;
  po.mesh_normals = hio::MeshNormals::kFile;
  CHECK_FALSE(hio::prepare(N, po).file_normals);
  CHECK(N.normals.empty());
  CHECK(contains(N.notes.back(), "carry no normals (--mesh-normals file, and no usable vertex normals were read from the file)"));
}

TEST_CASE("mesh normals: a flat-shaded cube's corners take the mean of their faces'; samples follow the file's side") {
  // A 100 mm cube, every triangle wound inward, with one outward normal per
  // face (OBJ "f a//n"): at a corner three vertices of three normals merge.
  const double h = 0.05;
  std::ostringstream s;
  for (int i = 0; i < 8; ++i) s << "v " << (i & 1 ? h : -h) << " " << (i & 2 ? h : -h) << " " << (i & 4 ? h : -h) << "\n";
  s << "vn -1 0 0\nvn 1 0 0\nvn 0 -1 0\nvn 0 1 0\nvn 0 0 -1\nvn 0 0 1\n";
  // each face: its 4 corners (1-based) in outward order, and its normal
  const int quads[6][5] = {{1, 5, 7, 3, 1}, {2, 4, 8, 6, 2}, {1, 2, 6, 5, 3},
                           {3, 7, 8, 4, 4}, {1, 3, 4, 2, 5}, {5, 6, 8, 7, 6}};
  std::string text = s.str();
  const auto faces = [&] {
    std::ostringstream f;
    for (const auto& q : quads) {  // inward: the outward order reversed
      f << "f " << q[2] << "//" << q[4] << " " << q[1] << "//" << q[4] << " " << q[0] << "//" << q[4] << "\n";
      f << "f " << q[3] << "//" << q[4] << " " << q[2] << "//" << q[4] << " " << q[0] << "//" << q[4] << "\n";
    }
    return f.str();
  };
  TempDir t;
  const std::string path = t.write("cube.obj", text + faces());
  hio::LoadedPoints L = hio::load_object(path);
  REQUIRE(L.count == 8);
  REQUIRE(L.normals.size() == 24);
  for (std::size_t i = 0; i < 8; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK(L.normals[3 * i + k] == doctest::Approx((L.xyz[3 * i + k] > 0 ? 1 : -1) / std::sqrt(3.0)).epsilon(1e-12));
    }
  }
  // 100 mm edges: up-sampled; each sample takes its triangle's normal, turned
  // to where its corners' normals point (outward, against the winding).
  const hio::PrepareReport rep = hio::prepare(L, hio::PrepareOptions{});
  CHECK(rep.file_normals);
  CHECK(rep.unsampled_triangles == 0);
  REQUIRE(rep.upsampled_added > 1000);
  REQUIRE(L.normals.size() == 3 * L.count);
  CHECK(contains(L.notes.back(), "with the file's normals"));
  std::size_t on_face = 0;
  for (std::size_t i = 0; i < L.count; ++i) {
    const double* p = &L.xyz[3 * i];
    const double* n = &L.normals[3 * i];
    int axis = -1, at = 0;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(p[k]) - h) < 1e-7) {
        axis = k;
        ++at;
      }
    }
    REQUIRE(at >= 1);
    if (at > 1) continue;  // a vertex or a point on an edge
    ++on_face;
    for (int k = 0; k < 3; ++k) {
      const double want = k == axis ? (p[k] > 0 ? 1.0 : -1.0) : 0.0;
      REQUIRE(n[k] == doctest::Approx(want).epsilon(1e-12));
    }
  }
  CHECK(on_face == rep.upsampled_added);
  // A zero normal no face refers to is no vertex's; one that the +z face's
  // 4 corners refer to means the file's are not used, and the faces give them.
  hio::LoadedPoints Z = hio::load_object(t.write("zero.obj", text + "vn 0 0 0\n" + faces()));
  CHECK(Z.normals.size() == 24);
  std::string bad = text + faces();
  bad.replace(bad.find("vn 0 0 1"), 8, "vn 0 0 0");
  hio::LoadedPoints B = hio::load_object(t.write("bad.obj", bad));
  CHECK(B.normals.empty());
  CHECK(contains(B.notes.back(), "4 vertices have a zero or non-finite normal in the file: the file's normals are not used"));
  CHECK(hio::prepare(B, hio::PrepareOptions{}).face_normals);
  // STL's facet normals are not read: here all inward, against the outward winding.
  std::ostringstream stl;
  stl << "solid c\n";
  for (const auto& q : quads) {
    const int axis = (q[4] - 1) / 2, out = (q[4] - 1) % 2 == 1 ? 1 : -1;
    for (const int tri : {0, 1}) {
      const int v[3] = {q[0], q[1 + tri], q[2 + tri]};  // outward winding
      stl << "facet normal";
      for (int k = 0; k < 3; ++k) stl << " " << (k == axis ? -out : 0);
      stl << "\nouter loop\n";
      for (const int c : v) {
        const int i = c - 1;
        stl << "vertex " << (i & 1 ? h : -h) << " " << (i & 2 ? h : -h) << " " << (i & 4 ? h : -h) << "\n";
      }
      stl << "endloop\nendfacet\n";
    }
  }
  stl << "endsolid c\n";
  hio::LoadedPoints S = hio::load_object(t.write("cube.stl", stl.str()));
  CHECK(S.count == 8);
  CHECK(S.normals.empty());
  const hio::PrepareReport rs = hio::prepare(S, hio::PrepareOptions{});
  CHECK(rs.face_normals);
  CHECK(rs.faces_turned == 0);
}

TEST_CASE("mesh normals: a glTF's normals follow its node transforms by the inverse transpose") {
  // One triangle, (0,0,0) (0.1,-0.1,0) (0,0,0.1), with the file normal
  // (1,1,0)/sqrt2 at each corner, placed three times: scaled by (2,1,1), where
  // its normal becomes (1,2,0)/sqrt5 (the scaled triangle's own; scaling the
  // normal itself would give (2,1,0)/sqrt5); mirrored in x and moved 1 m along
  // x, where it becomes (-1,1,0)/sqrt2; and scaled by (3,1,1), turned 30
  // degrees about z and moved 2 m along y, where it becomes R(30) (1/3,1,0),
  // normalised (the inverse of R S, transposed, is R S^-1; without the
  // transpose it would be 120 degrees off).
  const float data[18] = {0, 0, 0, 0.1f, -0.1f, 0, 0, 0, 0.1f, 0.70710678f, 0.70710678f, 0,
                          0.70710678f, 0.70710678f, 0, 0.70710678f, 0.70710678f, 0};
  unsigned char bytes[sizeof data];
  std::memcpy(bytes, data, sizeof data);
  static const char* const kB64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (std::size_t i = 0; i < sizeof bytes; i += 3) {  // 72 bytes: no padding
    const unsigned v = static_cast<unsigned>(bytes[i]) << 16 | static_cast<unsigned>(bytes[i + 1]) << 8 | bytes[i + 2];
    for (int k = 3; k >= 0; --k) b64 += kB64[(v >> (6 * k)) & 63u];
  }
  const double c30 = std::sqrt(3.0) / 2, s30 = 0.5;
  std::ostringstream turned;  // glTF matrices are column-major
  turned.precision(17);
  turned << 3 * c30 << "," << 3 * s30 << ",0,0," << -s30 << "," << c30 << ",0,0,0,0,1,0,0,2,0,1";
  const auto gltf = [&](const std::string& third) {
    return
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1,2]}],)"
      R"("nodes":[{"mesh":0,"matrix":[2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]},)"
      R"({"mesh":0,"matrix":[-1,0,0,0,0,1,0,0,0,0,1,0,1,0,0,1]},)"
      R"({"mesh":0,"matrix":[)" + third + R"(]}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1}}]}],)"
      R"("buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,)" + b64 + R"("}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,-0.1,0],"max":[0.1,0,0.1]},)"
      R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"}]})";
  };
  // which instance a point or a triangle's first corner is on
  const auto instance = [](const double* p) { return p[1] > 1 ? 2 : p[0] > 0.5 ? 1 : 0; };
  const double t3 = std::hypot(c30 / 3 - s30, s30 / 3 + c30);
  const double want[3][3] = {{1 / std::sqrt(5.0), 2 / std::sqrt(5.0), 0},
                             {-1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 0},
                             {(c30 / 3 - s30) / t3, (s30 / 3 + c30) / t3, 0}};
  TempDir t;
  const hio::LoadedPoints L = hio::load_object(t.write("three.gltf", gltf(turned.str())));
  REQUIRE(L.count == 9);
  REQUIRE(L.normals.size() == 27);
  std::size_t on[3] = {0, 0, 0};
  for (std::size_t i = 0; i < 9; ++i) {
    const double* n = &L.normals[3 * i];
    const int k = instance(&L.xyz[3 * i]);
    for (int c = 0; c < 3; ++c) CHECK(n[c] == doctest::Approx(want[k][c]).epsilon(1e-6));
    ++on[k];
  }
  CHECK(on[0] == 3);
  CHECK(on[1] == 3);
  CHECK(on[2] == 3);
  // and each stays perpendicular to its transformed triangle
  REQUIRE(L.triangles.size() == 27);
  for (std::size_t tri = 0; tri < 3; ++tri) {
    const double* a = &L.triangles[9 * tri];
    const double u[3] = {a[3] - a[0], a[4] - a[1], a[5] - a[2]}, v[3] = {a[6] - a[0], a[7] - a[1], a[8] - a[2]};
    const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const double* n = want[instance(a)];
    CHECK(std::abs(c[0] * n[0] + c[1] * n[1] + c[2] * n[2]) / len == doctest::Approx(1.0).epsilon(1e-6));
  }
  // A node that scales z by 0 has no inverse: the normals cannot follow it, and none are used.
  const hio::LoadedPoints Z = hio::load_object(t.write("flat.gltf", gltf("1,0,0,0,0,1,0,0,0,0,0,0,0,2,0,1")));
  CHECK(Z.normals.empty());
  REQUIRE_FALSE(Z.notes.empty());
  CHECK(contains(Z.notes.back(), "1 instance of a mesh is placed by a singular node transform (a scale of 0)"));
}

TEST_CASE("mesh normals: a mesh without normals beside one with them, and normals that cancel at a point") {
  TempDir t;
  // two objects, the second without vn: the file's normals are not used
  const hio::LoadedPoints M = hio::load_object(t.write(
      "mixed.obj", "o a\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"
                   "o b\nv 0 0 0.1\nv 0.1 0 0.1\nv 0 0.1 0.1\nf 4 5 6\n"));
  CHECK(M.count == 6);
  CHECK(M.normals.empty());
  REQUIRE_FALSE(M.notes.empty());
  CHECK(contains(M.notes.back(), "1 mesh of the file has no normals: the file's normals are not used"));
  // one triangle stored twice with opposite normals: at each corner they
  // cancel, and the first one's is kept
  const hio::LoadedPoints D = hio::load_object(t.write(
      "sheet.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nvn 0 0 1\nvn 0 0 -1\nf 1//1 2//1 3//1\nf 1//2 3//2 2//2\n"));
  REQUIRE(D.count == 3);
  REQUIRE(D.normals.size() == 9);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(D.normals[3 * i] == 0);
    CHECK(D.normals[3 * i + 1] == 0);
    CHECK(D.normals[3 * i + 2] == 1);
  }
}

TEST_CASE("units: an object metres long or sub-millimetre gets a warning naming --units") {
  hio::LoadedPoints big = hio::load_object(kSource + "/data/bottle.obj", hio::LoadOptions{1000.0});
  const hio::PrepareReport r = hio::prepare(big, hio::PrepareOptions{});
  CHECK(r.unit_warning);
  CHECK(r.longest_extent_m == doctest::Approx(220.0).epsilon(1e-6));
  CHECK(contains(big.notes.front(), "use --units mm"));
  hio::LoadedPoints ok = hio::load_object(kSource + "/data/bottle.obj");
  CHECK_FALSE(hio::prepare(ok, hio::PrepareOptions{}).unit_warning);
  hio::LoadedPoints tiny = hio::load_object(kSource + "/data/bottle.obj", hio::LoadOptions{0.001});
  hio::PrepareOptions given;
  given.units_given = true;
  CHECK(hio::prepare(tiny, given).unit_warning);
  CHECK(contains(tiny.notes.front(), "only 0.22 mm across"));
  // wider than kMaxExtent (a stray point at 1e160 m): refused, naming the span
  hio::LoadedPoints stray = hio::load_object(kSource + "/data/bottle.obj");
  stray.xyz[0] = 1e160;
  try {
    hio::prepare(stray, hio::PrepareOptions{});
    FAIL("no error");
  } catch (const hio::LoadError& e) {
    CHECK_MESSAGE(contains(e.what(), "the points span 1e+160 m, more than 1e+06 m"), e.what());
  }
}

}  // TEST_SUITE

TEST_SUITE("host.inputs.testmodels") {

TEST_CASE("the CLI plans every OBJ, PLY, STL and OFF model of assimp-testmodels") {
  if (!fs::is_directory(kModels)) {
    MESSAGE("skipped: " << kModels << " is missing (Debian package assimp-testmodels)");
    return;
  }
  std::vector<std::string> files;
  for (const char* sub : {"OBJ", "PLY", "STL", "OFF"}) {
    for (const auto& e : fs::directory_iterator(kModels + "/" + sub)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".off") files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  CHECK(files.size() >= 35);
  // Files that are broken on purpose or by accident, and what the tool must say.
  const std::vector<std::pair<std::string, std::string>> refused = {
      // "3 4" without an edge count, then faces of 0 and 220 indices (assimp drops both)
      {"OFF/invalid.off", "line 2: the counts '3 4' have no edge count"},
      {"PLY/pond.0.ply", "truncated file"},  // 70051 vertices declared, 70048.8 present
  };
  std::size_t planned = 0;
  for (const std::string& f : files) {
    INFO(f);
    const CliRun r = run_cli(kCli, {"plan", f, "--best", "1"}, "timeout 120 ");
    const std::string rel = f.substr(kModels.size() + 1);
    const auto it = std::find_if(refused.begin(), refused.end(), [&](const auto& p) { return p.first == rel; });
    if (it != refused.end()) {
      CHECK(r.code == 2);
      CHECK_MESSAGE(contains(r.err, f + ": " ), r.err);
      CHECK_MESSAGE(contains(r.err, it->second), r.err);
      continue;
    }
    CHECK_MESSAGE(r.code == 0, r.err);
    CHECK(contains(r.out, "tested "));
    ++planned;
  }
  CHECK(planned + refused.size() == files.size());
}

TEST_CASE("every file of invalid/: a clear message naming it and exit 2") {
  if (!fs::is_directory(kModels + "/invalid")) {
    MESSAGE("skipped: no " << kModels << "/invalid");
    return;
  }
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(kModels + "/invalid")) {
    const std::string f = e.path().string();
    INFO(f);
    ++n;
    const CliRun r = run_cli(kCli, {"plan", f}, "timeout 120 ");
    CHECK(r.code == 2);
    CHECK_MESSAGE(contains(r.err, "slicegrasp plan: error: " + f + ": "), r.err);
    CHECK(r.out.empty());
  }
  CHECK(n >= 15);
}

}  // TEST_SUITE

TEST_SUITE("host.inputs.bad_table") {

TEST_CASE("bad inputs: each a clear error and exit 2, or a documented repair and exit 0") {
  TempDir t;
  struct Case {
    std::string what;
    std::vector<std::string> args;
    int code;
    std::vector<std::string> says;
  };
  const std::string pcd_ok = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 0, "ascii");
  std::string identical, plane;
  for (int i = 0; i < 100; ++i) identical += "0.01 0.02 0.03\n";
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) plane += std::to_string(i * 0.002) + " " + std::to_string(j * 0.002) + " 0\n";
  }
  const std::string fifo = (t.dir / "fifo.xyz").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string nan_pcd = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 4001, "ascii") + "nan nan nan\n";
  nan_pcd += xyz_text(sphere(4000, 0.04));
  std::string stl(80, ' ');
  put<std::uint32_t>(stl, 1000);
  stl += std::string(500, '\0');
  std::string ply_bin = "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n" + std::string(600, '\0');
  const std::vector<Case> cases = {
      {"empty file", {t.write("empty.xyz", "")}, 2, {"empty.xyz: the file is empty (0 bytes)"}},
      {"NaN coordinate (XYZ)", {t.write("nan.xyz", "0 0 0\n1 nan 0\n")}, 2, {"nan.xyz: line 2: field y is not finite"}},
      {"inf coordinate (OBJ)", {t.write("inf.obj", "v 0 0 0\nv inf 1 0\nv 0 1 0\nf 1 2 3\n")}, 2, {"inf.obj: non-finite coordinate at vertex 1"}},
      {"coordinate beyond float range (OBJ)", {t.write("big.obj", "v 0 0 0\nv 1 1e39 0\nv 0 1 0\nf 1 2 3\n")}, 2,
       {"big.obj: non-finite coordinate at vertex 1", "beyond +-3.4e38, or one written with an exponent above 38"}},
      {"exponent above 38 (OBJ)", {t.write("e40.obj", "v 0 0 0\nv 1 0.001e40 0\nv 0 1 0\nf 1 2 3\n")}, 2,
       {"e40.obj: non-finite coordinate at vertex 1", "(such as 0.001e40), reads as infinite"}},
      {"NaN coordinate (OBJ): no float-range hint", {t.write("nan.obj", "v 0 0 0\nv nan 1 0\nv 0 1 0\nf 1 2 3\n")}, 2,
       {"nan.obj: non-finite coordinate at vertex 1 of mesh 0: (nan, 1, 0)\n"}},
      {"NaN points in a PCD: dropped", {t.write("nan.pcd", nan_pcd)}, 0, {"1 of 4001 PCD points have a non-finite x, y or z"}},
      {"all points identical", {t.write("same.xyz", identical)}, 2, {"same.xyz: classification: degenerate object (its 1 point has no extent)"}},
      {"one point", {t.write("one.xyz", "0.1 0.2 0.3\n")}, 2, {"one.xyz: classification: degenerate object"}},
      {"a single plane: planned as a 2-D object", {t.write("plane.xyz", plane)}, 0, {"class       2-D"}},
      {"wrong units (mm read as m)", {"plan", kSource + "/data/bottle.obj", "--scale", "1000"}, 2, {"warning: the object is 220 m across", "use --units mm", "grasp pool"}},
      {"wrong units (m read as mm)", {"plan", kSource + "/data/bottle.obj", "--units", "mm"}, 0, {"warning: the object is only 0.22 mm across"}},
      {"missing path", {(t.dir / "none.ply").string()}, 2, {"none.ply: no such file"}},
      {"a directory", {t.dir.string()}, 2, {"is a directory"}},
      {"a FIFO (would block)", {fifo}, 2, {"fifo.xyz: is not a regular file"}},
      {"malformed PCD header", {t.write("bad.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0\n")}, 2, {"bad.pcd: PCD header: FIELDS (line 2) names 3 fields but SIZE has 3, TYPE 2"}},
      {"PCD with no points", {t.write("zero.pcd", pcd_ok)}, 2, {"zero.pcd: PCD header: POINTS is 0"}},
      {"truncated binary PLY", {t.write("cut.ply", ply_bin)}, 2, {"cut.ply: the header declares 1000 vertex elements, more than a file of 718 bytes can hold"}},
      {"truncated binary STL", {t.write("cut.stl", stl)}, 2, {"cut.stl: binary STL: the header declares 1000 triangles", "truncated"}},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    std::vector<std::string> args = c.args;
    if (args.front() != "plan") args.insert(args.begin(), "plan");
    const CliRun r = run_cli(kCli, args, "timeout 120 ");
    CHECK_MESSAGE(r.code == c.code, r.err);
    const std::string all = r.out + r.err;
    for (const std::string& s : c.says) CHECK_MESSAGE(contains(all, s), all);
    if (c.code == 2) CHECK(r.out.empty());
  }
}

}  // TEST_SUITE

TEST_SUITE("host.inputs.ten_million") {

TEST_CASE("10,000,000 points: down-sampled to the capacity, planned, exit 0") {
  TempDir t;
  const std::size_t n = 10'000'000;
  const std::string path = (t.dir / "ten_million.pcd").string();
  {
    std::ofstream f(path, std::ios::binary);
    f << pcd_header("x y z", "4 4 4", "F F F", "1 1 1", n, "binary");
    // A 40 mm sphere (Fibonacci spiral), written in blocks.
    const double ga = 3.14159265358979323846 * (3 - std::sqrt(5.0));
    std::vector<float> block;
    block.reserve(3 * 100000);
    for (std::size_t i = 0; i < n; ++i) {
      const double z = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
      const double s = std::sqrt(std::max(0.0, 1 - z * z));
      const double ph = ga * static_cast<double>(i);
      block.push_back(static_cast<float>(0.04 * s * std::cos(ph)));
      block.push_back(static_cast<float>(0.04 * s * std::sin(ph)));
      block.push_back(static_cast<float>(0.04 * z));
      if (block.size() == block.capacity() || i + 1 == n) {
        f.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size() * sizeof(float)));
        block.clear();
      }
    }
  }
  REQUIRE(fs::file_size(path) > 120'000'000u);
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run_cli(kCli, {"plan", path, "--best", "1"}, "timeout 300 ");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("10,000,000-point PCD planned in " << secs << " s");
  CHECK_MESSAGE(r.code == 0, r.err);
  CHECK(contains(r.err, "points exceed the planner's capacity of 2000000: down-sampled with a"));
  CHECK(contains(r.out, "tested "));
  CHECK(secs < 240);
}

}  // TEST_SUITE

TEST_SUITE("host.inputs.mutated") {

// Small valid files of every format the planner reads: a 30 mm sphere of
// Fibonacci points (clouds) or of latitude-longitude triangles (meshes).
std::vector<std::pair<std::string, std::string>> mutation_seeds() {
  const double pi = 3.14159265358979323846;
  std::vector<std::array<double, 3>> pts;
  for (int i = 0; i < 300; ++i) {
    const double z = 1 - (2 * i + 1) / 300.0, r = std::sqrt(1 - z * z), a = pi * (3 - std::sqrt(5.0)) * i;
    pts.push_back({r * std::cos(a), r * std::sin(a), z});
  }
  std::ostringstream xyz, ply_text;
  std::string pcd_bin = pcd_header("x y z normal_x normal_y normal_z", "4 4 4 4 4 4", "F F F F F F",
                                   "1 1 1 1 1 1", pts.size(), "binary");
  std::string ply_le = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(pts.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const auto& q : pts) {
    xyz << 0.015 * q[0] << " " << 0.015 * q[1] << " " << 0.015 * q[2] << " " << q[0] << " " << q[1] << " " << q[2] << "\n";
    for (int k = 0; k < 6; ++k) put(pcd_bin, static_cast<float>(k < 3 ? 0.015 * q[static_cast<std::size_t>(k)] : q[static_cast<std::size_t>(k - 3)]));
    for (int k = 0; k < 3; ++k) put(ply_le, static_cast<float>(0.015 * q[static_cast<std::size_t>(k)]));
  }
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
  const int rings = 8, around = 12;
  for (int i = 0; i <= rings; ++i) {
    for (int j = 0; j < around; ++j) {
      const double th = pi * i / rings, ph = 2 * pi * j / around;
      v.push_back({0.015 * std::sin(th) * std::cos(ph), 0.015 * std::sin(th) * std::sin(ph), 0.015 * std::cos(th)});
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < around; ++j) {
      const int a = i * around + j, b = i * around + (j + 1) % around;
      f.push_back({a, b, b + around});
      f.push_back({a, b + around, a + around});
    }
  }
  std::ostringstream obj, off, plym;
  off << "OFF\n" << v.size() << " " << f.size() << " 0\n";
  plym << "ply\nformat ascii 1.0\nelement vertex " << v.size()
       << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << f.size()
       << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string stl(80, ' ');
  put(stl, static_cast<std::uint32_t>(f.size()));
  for (const auto& p : v) {
    obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    off << p[0] << " " << p[1] << " " << p[2] << "\n";
    plym << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  for (const auto& t : f) {
    obj << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    off << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    plym << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    for (int k = 0; k < 3; ++k) put(stl, 0.0f);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) put(stl, static_cast<float>(v[static_cast<std::size_t>(t[static_cast<std::size_t>(c)])][static_cast<std::size_t>(k)]));
    put(stl, static_cast<std::uint16_t>(0));
  }
  return {{"cloud.xyz", xyz.str()}, {"cloud.pcd", pcd_bin}, {"cloud.ply", ply_le}, {"mesh.obj", obj.str()},
          {"mesh.off", off.str()},  {"mesh.ply", plym.str()}, {"mesh.stl", stl}};
}

TEST_CASE("mutated files of every format: exit 0, or exit 2 naming the file; never a crash or a hang") {
  // Byte changes, inserted tokens, cuts and copied spans, mostly in the
  // header. Mutating such files by hand found four inputs assimp crashed or
  // looped for ever on (test_mesh_io.cpp keeps them); this keeps the search
  // going at every seed. SLICEGRASP_MUTATIONS sets the count (default 240).
  TempDir t;
  const auto seeds = mutation_seeds();
  for (const auto& s : seeds) {  // the unmutated files plan
    const CliRun r = run_cli(kCli, {"plan", t.write(s.first, s.second), "--best", "1", "--no-refine"}, "timeout 60 ");
    CHECK_MESSAGE(r.code == 0, s.first << ": " << r.err);
  }
  const char* env = std::getenv("SLICEGRASP_MUTATIONS");
  const int runs = env != nullptr ? std::atoi(env) : 240;
  static const char* const kTokens[] = {"nan", "inf", "-1", "0", "1e400", "99999999999999999999", "\n", " ",
                                        "#", "-0", "4294967296", ".", "e", "element", "property", "end_header",
                                        "DATA", "POINTS", "f", "v", "OFF", "solid", "facet"};
  std::mt19937_64 rng(sgtest::g_seed + 17);
  const auto below = [&rng](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  int accepted = 0, refused = 0;
  for (int i = 0; i < runs; ++i) {
    const auto& seed = seeds[below(seeds.size())];
    std::string d = seed.second;
    const std::size_t edits = 1 + below(6);
    for (std::size_t e = 0; e < edits; ++e) {
      if (d.empty()) d = "x";
      const std::size_t at = below(rng() % 10 < 6 ? std::min<std::size_t>(d.size(), 400) : d.size());
      switch (below(5)) {
        case 0: d[at] = static_cast<char>(below(256)); break;
        case 1: d.insert(at, kTokens[below(sizeof kTokens / sizeof kTokens[0])]); break;
        case 2: d.erase(at, 1 + below(20)); break;
        case 3: d.resize(at); break;
        default: {
          const std::size_t from = below(d.size());
          d.insert(at, d.substr(from, 1 + below(40)));
        }
      }
    }
    const std::string name = "m" + std::to_string(i) + "_" + seed.first;
    const std::string path = t.write(name, d);
    const CliRun r = run_cli(kCli, {"plan", path, "--best", "1", "--no-refine"}, "timeout 60 ");
    CAPTURE(name);
    CHECK_MESSAGE((r.code == 0 || r.code == 2), "exit " << r.code << " (124: a hang, -1: a signal): " << r.err);
    if (r.code == 2) CHECK_MESSAGE(contains(r.err, "error: " + path), r.err);
    accepted += r.code == 0 ? 1 : 0;
    refused += r.code == 2 ? 1 : 0;
    if (r.code != 0 && r.code != 2) {
      const std::string keep = (fs::temp_directory_path() / ("slicegrasp_mutated_" + name)).string();
      std::ofstream(keep, std::ios::binary) << d;
      MESSAGE("kept as " << keep);
    }
    fs::remove(path);
  }
  MESSAGE(runs << " mutated files: " << accepted << " planned, " << refused << " refused with a message");
}

}  // TEST_SUITE
