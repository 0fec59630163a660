// obj_text.hpp — meshes with known geometry as Wavefront OBJ text, for the
// tests that plan or load files.
#pragma once

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

namespace sgtest {

/// A rod along z, radius r, length len, as an OBJ: rings of n vertices every
/// dz, each side quad split in two triangles, and (with caps) a fan about a
/// centre vertex at each end. Wound outward, or all inward; `flip`: the index
/// of one side triangle wound the other way.
inline std::string rod_obj(double r, double len, int n, double dz, bool caps, bool inward, int flip = -1) {
  const int rings = static_cast<int>(std::lround(len / dz)) + 1;
  std::ostringstream s;
  s.precision(17);
  for (int k = 0; k < rings; ++k) {
    for (int j = 0; j < n; ++j) {
      const double a = 2 * 3.14159265358979323846 * j / n;
      s << "v " << r * std::cos(a) << " " << r * std::sin(a) << " " << -len / 2 + k * dz << "\n";
    }
  }
  if (caps) s << "v 0 0 " << -len / 2 << "\nv 0 0 " << len / 2 << "\n";
  const int c0 = rings * n + 1, c1 = c0 + 1;
  const auto face = [&](int a, int b, int c, bool swap) {
    if (inward != swap) std::swap(b, c);
    s << "f " << a << " " << b << " " << c << "\n";
  };
  int t = 0;
  for (int k = 0; k + 1 < rings; ++k) {
    for (int j = 0; j < n; ++j) {
      const int a = 1 + k * n + j, b = 1 + k * n + (j + 1) % n;
      face(a, b, b + n, t++ == flip);
      face(a, b + n, a + n, t++ == flip);
    }
  }
  if (caps) {
    for (int j = 0; j < n; ++j) {
      const int a = 1 + j, b = 1 + (j + 1) % n;
      face(c0, b, a, false);
      face(c1, a + (rings - 1) * n, b + (rings - 1) * n, false);
    }
  }
  return s.str();
}

/// The outward normal of rod_obj()'s rod at a vertex (x, y, z): radial on
/// the side, +-z at a cap's centre (on the axis).
inline std::array<double, 3> rod_normal(double x, double y, double z) {
  const double h = std::hypot(x, y);
  return h > 0 ? std::array<double, 3>{x / h, y / h, 0.0} : std::array<double, 3>{0.0, 0.0, z > 0 ? 1.0 : -1.0};
}

/// OBJ text with a vertex normal for every vertex: a "vn" line of
/// normal(x, y, z) after each "v x y z" line, and each face's vertex
/// references "a" as "a//a".
template <class Normal>
std::string with_vertex_normals(const std::string& obj, Normal normal) {
  std::istringstream in(obj);
  std::ostringstream out;
  out.precision(17);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string word;
    w >> word;
    if (word == "v") {
      double x = 0, y = 0, z = 0;
      w >> x >> y >> z;
      const auto n = normal(x, y, z);
      out << line << "\nvn " << n[0] << " " << n[1] << " " << n[2] << "\n";
    } else if (word == "f") {
      out << "f";
      while (w >> word) out << " " << word << "//" << word;
      out << "\n";
    } else {
      out << line << "\n";
    }
  }
  return out.str();
}

/// The vertices of OBJ text (its "v x y z" lines) as an XYZ point cloud.
inline std::string obj_vertices(const std::string& obj) {
  std::istringstream in(obj);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) out += line.substr(2) + "\n";
  }
  return out;
}

}  // namespace sgtest
