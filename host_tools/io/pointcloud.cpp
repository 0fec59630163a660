// host_tools/io/pointcloud.cpp — PCD, XYZ and vertex-only PLY readers (see pointcloud.hpp).
#include "io/pointcloud.hpp"

#include <algorithm>
#include <map>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "io/ascii_case.hpp"
#include "io/decimal.hpp"
#include "io/shown.hpp"

namespace slicegrasp {
namespace hostio {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path, "cannot be opened for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream s(line);
  for (std::string w; s >> w;) t.push_back(w);
  return t;
}

bool to_count(const std::string& t, std::size_t* v) {
  if (t.empty() || !std::isdigit(static_cast<unsigned char>(t[0]))) return false;
  char* end = nullptr;
  errno = 0;
  *v = static_cast<std::size_t>(std::strtoull(t.c_str(), &end, 10));
  return errno == 0 && end == t.c_str() + t.size();
}

// One scalar of a binary record: type 'F' (float), 'I' (signed) or 'U'
// (unsigned) of `size` bytes, stored little- or big-endian.
double decode(const unsigned char* p, char type, int size, bool big_endian) {
  unsigned char b[8];
  for (int i = 0; i < size; ++i) b[i] = big_endian ? p[size - 1 - i] : p[i];
  if (type == 'F') {
    if (size == 4) {
      float f;
      std::memcpy(&f, b, 4);
      return static_cast<double>(f);
    }
    double d;
    std::memcpy(&d, b, 8);
    return d;
  }
  std::uint64_t u = 0;
  for (int i = size - 1; i >= 0; --i) u = (u << 8) | b[i];
  if (type == 'U') return static_cast<double>(u);
  const int bits = 8 * size;
  if (bits < 64 && (u >> (bits - 1)) != 0) u |= ~std::uint64_t{0} << bits;  // sign-extend
  return static_cast<double>(static_cast<std::int64_t>(u));
}

bool valid_scalar(char type, int size) {
  if (type == 'F') return size == 4 || size == 8;
  if (type == 'I' || type == 'U') return size == 1 || size == 2 || size == 4 || size == 8;
  return false;
}

// Appends a point scaled to metres (and its normal, when `n` is not null).
void push_point(const LoadOptions& o, const double* p, const double* n, LoadedPoints& out) {
  for (int k = 0; k < 3; ++k) out.xyz.push_back(p[k] * o.scale);
  if (n != nullptr) {
    for (int k = 0; k < 3; ++k) out.normals.push_back(n[k]);
  }
}

// Normalises the normals; drops all of them (with a note) when one is not
// finite or zero. Then merges equal points and sets count.
void finish(const std::string& path, LoadedPoints& out) {
  if (out.xyz.empty()) throw LoadError(path, "no points (every point was invalid or the file holds none)");
  for (double v : out.xyz) {
    if (!std::isfinite(v)) throw LoadError(path, "a coordinate is not finite after the scale");
  }
  if (!out.normals.empty()) {
    std::size_t bad = 0;
    for (std::size_t i = 0; i + 2 < out.normals.size(); i += 3) {
      double* n = &out.normals[i];
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!std::isfinite(len) || len < 1e-12) {
        ++bad;
        continue;
      }
      for (int k = 0; k < 3; ++k) n[k] /= len;
    }
    if (bad > 0) {
      out.notes.push_back(std::to_string(bad) +
                          " points have a non-finite or zero normal: the file's normals are "
                          "ignored and estimated instead");
      out.normals.clear();
    }
  }
  out.raw_vertices = out.xyz.size() / 3;
  out.count = deduplicate(out.xyz, out.normals.empty() ? nullptr : &out.normals);
  out.meshes = 1;
  out.faces = 0;
  out.point_cloud = true;
}

std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

bool all_zero(const unsigned char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] != 0) return false;
  return true;
}

// A byte count computed in double (it may pass 2^64 for a corrupt header), as a whole number.
std::string bytes_text(double bytes) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << bytes;
  return s.str();
}

}  // namespace

std::vector<unsigned char> lzf_decompress(const unsigned char* in, std::size_t in_size,
                                          std::size_t out_size) {
  std::vector<unsigned char> out;
  out.reserve(out_size);
  std::size_t ip = 0;
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error("LZF stream corrupt at byte " + std::to_string(ip) + " of " +
                             std::to_string(in_size) + ": " + why);
  };
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1u;
      if (ip + len > in_size) fail("a literal run goes past the end");
      if (out.size() + len > out_size) fail("more data than the declared size");
      out.insert(out.end(), in + ip, in + ip + len);
      ip += len;
    } else {  // back reference: length (ctrl >> 5) + 2, offset 13 bits + 1
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) fail("a back reference is cut short");
        len += in[ip++];
      }
      len += 2;
      if (ip >= in_size) fail("a back reference is cut short");
      const std::size_t back = ((ctrl & 0x1fu) << 8) + in[ip++] + 1;
      if (back > out.size()) fail("a back reference points before the start");
      if (out.size() + len > out_size) fail("more data than the declared size");
      std::size_t from = out.size() - back;
      for (std::size_t k = 0; k < len; ++k) out.push_back(out[from++]);
    }
  }
  if (out.size() != out_size) {
    throw std::runtime_error("LZF stream decodes to " + std::to_string(out.size()) +
                             " bytes, the header declares " + std::to_string(out_size));
  }
  return out;
}

LoadedPoints read_pcd(const std::string& path, const LoadOptions& options) {
  check_readable(path, "point cloud file");
  const std::string data = read_all(path);
  LoadedPoints out;
  out.path = path;
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::size_t width = 0, height = 1, points = 0;
  bool have_points = false, have_width = false;
  std::string kind;
  std::size_t pos = 0, line_no = 0;
  std::size_t fields_line = 0;
  std::map<std::string, std::size_t> key_line;  // keyword -> the line it was on
  while (kind.empty()) {
    if (pos >= data.size()) {
      throw LoadError(path, "PCD header ends (line " + std::to_string(line_no) +
                                ") before its DATA line");
    }
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (line_no > 1000) throw LoadError(path, "PCD header: no DATA line in the first 1000 lines");
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> t = split_ws(line);
    if (t.empty()) continue;
    const std::string& key = t[0];
    const std::string at = line_prefix(line_no);
    // A keyword given twice: one of the two is wrong, and which is not ours to guess.
    if (!key_line.emplace(key, line_no).second) {
      throw LoadError(path, at + key + " is given again (first on line " + std::to_string(key_line[key]) + ")");
    }
    const auto need_ints = [&](std::vector<int>& v, const char* what) {
      v.clear();
      for (std::size_t i = 1; i < t.size(); ++i) {
        std::size_t n = 0;
        if (!to_count(t[i], &n) || n == 0 || n > 1u << 20) {
          throw LoadError(path, at + what + " entry " + std::to_string(i) + " '" + shown_token(t[i]) +
                                    "' is not a positive integer");
        }
        v.push_back(static_cast<int>(n));
      }
    };
    if (key == "VERSION") {  // PCL writes 0.7 (older files .7 or 0.6) and reads any
      double version = 0;
      if (t.size() != 2 || !parse_decimal(t[1], &version) || !(version > 0) || !std::isfinite(version)) {
        std::string found;
        for (std::size_t i = 1; i < t.size(); ++i) found += (i > 1 ? " " : "") + shown_token(t[i]);
        throw LoadError(path, at + "VERSION needs one positive number (as 0.7 or .7), found '" + found + "'");
      }
    } else if (key == "FIELDS") {
      fields.assign(t.begin() + 1, t.end());
      fields_line = line_no;
      for (std::size_t i = 0; i < fields.size(); ++i) {  // "_" is PCL's padding, repeated by design
        if (fields[i] != "_" && std::find(fields.begin(), fields.begin() + static_cast<std::ptrdiff_t>(i),
                                          fields[i]) != fields.begin() + static_cast<std::ptrdiff_t>(i)) {
          throw LoadError(path, at + "FIELDS names '" + shown_token(fields[i]) + "' twice");
        }
      }
    } else if (key == "SIZE") {
      need_ints(sizes, "SIZE");
    } else if (key == "COUNT") {
      need_ints(counts, "COUNT");
    } else if (key == "TYPE") {
      types.clear();
      for (std::size_t i = 1; i < t.size(); ++i) {
        if (t[i].size() != 1 || std::string("FIU").find(t[i][0]) == std::string::npos) {
          throw LoadError(path, at + "TYPE entry " + std::to_string(i) + " '" + shown_token(t[i]) +
                                    "' is not F, I or U");
        }
        types.push_back(t[i][0]);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t n = 0;
      if (t.size() != 2 || !to_count(t[1], &n)) {
        throw LoadError(path, at + key + " needs one non-negative integer, got '" +
                                  line.substr(line.find(key) + key.size()) + "'");
      }
      if (key == "WIDTH") {
        width = n;
        have_width = true;
      } else if (key == "HEIGHT") {
        height = n;
      } else {
        points = n;
        have_points = true;
      }
    } else if (key == "VIEWPOINT") {
      double v = 0;
      bool numbers = t.size() == 8;
      for (std::size_t i = 1; i < t.size() && numbers; ++i) numbers = parse_decimal(t[i], &v) && std::isfinite(v);
      if (!numbers) throw LoadError(path, at + "VIEWPOINT needs 7 finite numbers (tx ty tz qw qx qy qz)");
    } else if (key == "DATA") {
      if (t.size() != 2) throw LoadError(path, at + "DATA needs one word (ascii, binary, binary_compressed)");
      kind = t[1];
      if (kind != "ascii" && kind != "binary" && kind != "binary_compressed") {
        throw LoadError(path, at + "DATA '" + kind +
                                  "' is not supported (ascii, binary, binary_compressed are)");
      }
    } else {
      throw LoadError(path, at + "unknown PCD header keyword '" + key + "' (not a PCD file?)");
    }
  }
  const std::string hdr = "PCD header: ";
  if (fields.empty()) throw LoadError(path, hdr + "no FIELDS line");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size()) {
    throw LoadError(path, hdr + "FIELDS (line " + std::to_string(fields_line) + ") names " +
                              std::to_string(fields.size()) + " fields but SIZE has " +
                              std::to_string(sizes.size()) + ", TYPE " + std::to_string(types.size()) +
                              ", COUNT " + std::to_string(counts.size()));
  }
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if (!valid_scalar(types[f], sizes[f])) {
      throw LoadError(path, hdr + "field '" + fields[f] + "': TYPE " + types[f] + " with SIZE " +
                                std::to_string(sizes[f]) +
                                " is not a scalar type (F: 4, 8; I, U: 1, 2, 4, 8)");
    }
  }
  if (!have_width) throw LoadError(path, hdr + "no WIDTH line");
  // WIDTH * HEIGHT in size_t wraps round (WIDTH 2^63 + 1, HEIGHT 2 gave 2);
  // HEIGHT 0 is no image at all (PCL writes 1 for an unorganized cloud).
  if (height == 0) throw LoadError(path, hdr + "HEIGHT is 0 (an unorganized cloud has HEIGHT 1)");
  if (width > std::numeric_limits<std::size_t>::max() / height) {
    throw LoadError(path, hdr + "WIDTH * HEIGHT = " + std::to_string(width) + " * " + std::to_string(height) +
                              " overflows");
  }
  if (!have_points) points = width * height;
  if (width * height != points) {
    throw LoadError(path, hdr + "WIDTH * HEIGHT = " + std::to_string(width * height) +
                              " but POINTS = " + std::to_string(points));
  }
  const auto find_field = [&](const char* name) -> int {
    for (std::size_t f = 0; f < fields.size(); ++f) {
      if (fields[f] == name) return static_cast<int>(f);
    }
    return -1;
  };
  const int fx = find_field("x"), fy = find_field("y"), fz = find_field("z");
  if (fx < 0 || fy < 0 || fz < 0) throw LoadError(path, hdr + "FIELDS must include x, y and z");
  const int fn[3] = {find_field("normal_x"), find_field("normal_y"), find_field("normal_z")};
  const bool with_normals = fn[0] >= 0 && fn[1] >= 0 && fn[2] >= 0;
  const int want[6] = {fx, fy, fz, fn[0], fn[1], fn[2]};
  // Byte offset of each field within a point, and the point's size.
  std::vector<std::size_t> offset(fields.size());
  std::size_t point_size = 0, values_per_point = 0;
  std::vector<std::size_t> value_index(fields.size());
  for (std::size_t f = 0; f < fields.size(); ++f) {
    offset[f] = point_size;
    value_index[f] = values_per_point;
    point_size += static_cast<std::size_t>(sizes[f]) * static_cast<std::size_t>(counts[f]);
    values_per_point += static_cast<std::size_t>(counts[f]);
  }
  const std::size_t remaining = data.size() - std::min(pos, data.size());
  out.format = "PCD (" + kind + ")";
  if (points == 0) throw LoadError(path, hdr + "POINTS is 0: no points");
  std::size_t dropped = 0, index = 0;
  // Organized: an image of rows and columns (a single column, WIDTH 1, is a
  // list written the other way round, every point on its "border").
  const bool organized = height > 1 && width > 1;
  if (organized) out.image_width = width, out.image_height = height;
  double p[3], n[3];
  const auto take = [&](const double* v6) {
    const std::size_t pixel = index++;
    for (int k = 0; k < 3; ++k) p[k] = v6[k];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      ++dropped;
      return;
    }
    if (organized && on_image_border(pixel, width, height)) ++out.image_border_points;
    for (int k = 0; k < 3; ++k) n[k] = v6[3 + k];
    push_point(options, p, with_normals ? n : nullptr, out);
  };
  double v6[6] = {0, 0, 0, 0, 0, 0};
  if (kind == "ascii") {
    // One point a line, values_per_point numbers.
    if (points > remaining) {
      throw LoadError(path, hdr + "POINTS = " + std::to_string(points) + " cannot fit in the " +
                                std::to_string(remaining) + " bytes after the header");
    }
    out.xyz.reserve(3 * points);
    std::size_t got = 0;
    std::vector<double> vals;
    while (got < points) {
      if (pos >= data.size()) {
        throw LoadError(path, "PCD data: the header declares " + std::to_string(points) +
                                  " points, the file ends after " + std::to_string(got) +
                                  " (line " + std::to_string(line_no) + "; truncated file?)");
      }
      std::size_t eol = data.find('\n', pos);
      if (eol == std::string::npos) eol = data.size();
      const std::string line = data.substr(pos, eol - pos);
      pos = eol + 1;
      ++line_no;
      const std::vector<std::string> t = split_ws(line);
      if (t.empty()) continue;
      if (t.size() != values_per_point) {
        throw LoadError(path, line_prefix(line_no) + "expected " + std::to_string(values_per_point) +
                                  " values (FIELDS), found " + std::to_string(t.size()));
      }
      vals.resize(t.size());
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (!parse_decimal(t[i], &vals[i])) {
          throw LoadError(path, line_prefix(line_no) + "value " + std::to_string(i + 1) + " '" +
                                    shown_token(t[i]) + "' is not a number");
        }
      }
      for (int k = 0; k < 6; ++k) v6[k] = want[k] >= 0 ? vals[value_index[static_cast<std::size_t>(want[k])]] : 0.0;
      take(v6);
      ++got;
    }
    // More data than POINTS says: a wrong header, whose extra points would be lost without a word.
    if (data.find_first_not_of(" \t\r\n", std::min(pos, data.size())) != std::string::npos) {
      throw LoadError(path, "PCD data: the header declares " + std::to_string(points) +
                                " points, but more data follows them (line " + std::to_string(line_no + 1) + ")");
    }
  } else {
    const unsigned char* base = reinterpret_cast<const unsigned char*>(data.data()) + pos;
    std::vector<unsigned char> soa;
    const double need = static_cast<double>(points) * static_cast<double>(point_size);
    if (kind == "binary") {
      if (need > static_cast<double>(remaining)) {
        throw LoadError(path, "PCD binary data: the header declares " + std::to_string(points) +
                                  " points of " + std::to_string(point_size) + " bytes, but only " +
                                  std::to_string(remaining) +
                                  " bytes follow the header (truncated file?)");
      }
      // As in ASCII, points that would be lost without a word are refused;
      // zero bytes are not points: PCL before 1.9 grew its binary files by
      // a page (seek past the end, write one byte), leaving zeros after the data.
      const std::size_t used = static_cast<std::size_t>(need);
      if (used < remaining && !all_zero(base + used, remaining - used)) {
        throw LoadError(path, "PCD binary data: the header declares " + std::to_string(points) + " points of " +
                                  std::to_string(point_size) + " bytes (" + bytes_text(need) + " bytes), but " +
                                  std::to_string(remaining) +
                                  " bytes follow the header, not all of the rest zero (more data than declared?)");
      }
    } else {
      if (remaining < 8) throw LoadError(path, "PCD binary_compressed data: no size words after the header");
      std::uint32_t csize = 0, usize = 0;
      std::memcpy(&csize, base, 4);
      std::memcpy(&usize, base + 4, 4);
      if (static_cast<double>(usize) != need) {
        throw LoadError(path, "PCD binary_compressed data: uncompressed size " + std::to_string(usize) +
                                  " bytes, but POINTS * point size = " + bytes_text(need));
      }
      if (csize > remaining - 8) {
        throw LoadError(path, "PCD binary_compressed data: compressed size " + std::to_string(csize) +
                                  " bytes, only " + std::to_string(remaining - 8) +
                                  " follow (truncated file?)");
      }
      if (csize < remaining - 8 && !all_zero(base + 8 + csize, remaining - 8 - csize)) {  // PCL's page padding: zeros
        throw LoadError(path, "PCD binary_compressed data: compressed size " + std::to_string(csize) + " bytes, but " +
                                  std::to_string(remaining - 8) +
                                  " follow the size words, not all of the rest zero (more data than declared?)");
      }
      try {
        soa = lzf_decompress(base + 8, csize, usize);
      } catch (const std::runtime_error& e) {
        throw LoadError(path, std::string("PCD binary_compressed data: ") + e.what());
      }
    }
    out.xyz.reserve(3 * points);
    if (with_normals) out.normals.reserve(3 * points);
    for (std::size_t i = 0; i < points; ++i) {
      for (int k = 0; k < 6; ++k) {
        const int f = want[k];
        if (f < 0) {
          v6[k] = 0;
          continue;
        }
        const std::size_t uf = static_cast<std::size_t>(f);
        const std::size_t sz = static_cast<std::size_t>(sizes[uf]);
        const unsigned char* q = nullptr;
        if (kind == "binary") {
          q = base + i * point_size + offset[uf];
        } else {  // field after field: field f's block starts at points * offset[f]
          q = soa.data() + points * offset[uf] + i * sz * static_cast<std::size_t>(counts[uf]);
        }
        v6[k] = decode(q, types[uf], sizes[uf], false);
      }
      take(v6);
    }
  }
  if (dropped > 0) {
    out.notes.push_back(std::to_string(dropped) + " of " + std::to_string(points) +
                        " PCD points have a non-finite x, y or z (no sensor return) and were dropped");
  }
  finish(path, out);
  return out;
}

LoadedPoints read_xyz(const std::string& path, const LoadOptions& options) {
  check_readable(path, "point cloud file");
  std::ifstream in(path, std::ios::binary);
  LoadedPoints out;
  out.path = path;
  out.format = "XYZ text";
  std::string line;
  std::size_t line_no = 0;
  std::size_t columns = 0, columns_line = 0;
  static const char* const kNames[6] = {"x", "y", "z", "nx", "ny", "nz"};
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find(',') != std::string::npos) {
      // Comma-separated: an empty field would vanish with the blanks, and the
      // fields after it would move into its place.
      std::size_t field = 1;
      for (std::size_t from = 0;; ++field) {
        const std::size_t comma = line.find(',', from);
        const std::size_t to = comma == std::string::npos ? line.size() : comma;
        // a trailing comma ("x,y,z,") moves nothing: its empty last field is allowed
        if (line.find_first_not_of(" \t\r", from) >= to && comma != std::string::npos) {
          throw LoadError(path, line_prefix(line_no) + "comma-separated field " + std::to_string(field) + " is empty");
        }
        if (comma == std::string::npos) break;
        from = comma + 1;
      }
    }
    std::replace(line.begin(), line.end(), ',', ' ');
    const std::vector<std::string> t = split_ws(line);
    if (t.empty()) continue;
    const std::string at = line_prefix(line_no);
    if (t.size() != 3 && t.size() != 6) {
      throw LoadError(path, at + "expected 3 (x y z) or 6 (x y z nx ny nz) numbers, found " +
                                std::to_string(t.size()));
    }
    if (columns == 0) {
      columns = t.size();
      columns_line = line_no;
    } else if (t.size() != columns) {
      throw LoadError(path, at + std::to_string(t.size()) + " numbers, but line " +
                                std::to_string(columns_line) + " has " + std::to_string(columns));
    }
    double v[6];
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!parse_decimal(t[i], &v[i])) {
        throw LoadError(path, at + "field " + kNames[i] + " '" + shown_token(t[i]) + "' is not a number");
      }
      if (!std::isfinite(v[i])) {
        throw LoadError(path, at + "field " + kNames[i] + " is not finite ('" + shown_token(t[i]) + "')");
      }
    }
    push_point(options, v, columns == 6 ? v + 3 : nullptr, out);
  }
  if (out.xyz.empty()) throw LoadError(path, "no points (only blank or comment lines)");
  finish(path, out);
  return out;
}

bool read_ply_vertices(const std::string& path, const LoadOptions& options, LoadedPoints* result) {
  check_readable(path, "mesh or point cloud file");  // most .ply inputs are meshes
  const std::string data = read_all(path);
  std::size_t pos = 0, line_no = 0;
  std::string format;
  struct Prop {
    std::string name;
    char type;
    int size;
  };
  std::vector<Prop> props;
  std::size_t vertices = 0;
  bool in_vertex = false, ended = false, saw_vertex = false;
  while (!ended) {
    if (pos >= data.size()) return false;  // not a complete PLY header: assimp words it
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (line_no > 10000) return false;
    const std::vector<std::string> t = split_ws(line);
    if (line_no == 1) {
      if (t.size() != 1 || t[0] != "ply") return false;
      continue;
    }
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() < 2) return false;
      format = t[1];
    } else if (t[0] == "element") {
      std::size_t n = 0;
      if (t.size() != 3 || !to_count(t[2], &n)) return false;
      in_vertex = t[1] == "vertex";
      if (in_vertex) {
        if (saw_vertex) return false;
        saw_vertex = true;
        vertices = n;
      } else if (n > 0) {
        return false;  // faces or other data: a mesh, for assimp
      }
    } else if (t[0] == "property") {
      if (!in_vertex) continue;
      if (t.size() != 3) return false;  // a list property
      const std::string& ty = t[1];
      char type = 'F';
      int size = 4;
      if (ty == "char" || ty == "int8") { type = 'I'; size = 1; }
      else if (ty == "uchar" || ty == "uint8") { type = 'U'; size = 1; }
      else if (ty == "short" || ty == "int16") { type = 'I'; size = 2; }
      else if (ty == "ushort" || ty == "uint16") { type = 'U'; size = 2; }
      else if (ty == "int" || ty == "int32") { type = 'I'; size = 4; }
      else if (ty == "uint" || ty == "uint32") { type = 'U'; size = 4; }
      else if (ty == "float" || ty == "float32") { type = 'F'; size = 4; }
      else if (ty == "double" || ty == "float64") { type = 'F'; size = 8; }
      else return false;
      props.push_back({t[2], type, size});
    } else if (t[0] == "end_header") {
      ended = true;
    } else {
      return false;
    }
  }
  if (!saw_vertex) return false;
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  if (!ascii && !big && format != "binary_little_endian") return false;
  const auto find = [&](const char* a, const char* b) -> int {
    for (std::size_t i = 0; i < props.size(); ++i) {
      if (props[i].name == a || props[i].name == b) return static_cast<int>(i);
    }
    return -1;
  };
  const int want[6] = {find("x", "x"), find("y", "y"), find("z", "z"),
                       find("nx", "normal_x"), find("ny", "normal_y"), find("nz", "normal_z")};
  if (want[0] < 0 || want[1] < 0 || want[2] < 0) return false;
  const bool with_normals = want[3] >= 0 && want[4] >= 0 && want[5] >= 0;
  LoadedPoints out;
  out.path = path;
  out.format = std::string("PLY point cloud (") + format + (with_normals ? ", with normals)" : ")");
  if (vertices == 0) throw LoadError(path, "PLY header: element vertex 0: no points");
  std::size_t record = 0;
  std::vector<std::size_t> off(props.size());
  for (std::size_t i = 0; i < props.size(); ++i) {
    off[i] = record;
    record += static_cast<std::size_t>(props[i].size);
  }
  const std::size_t remaining = data.size() - std::min(pos, data.size());
  if (static_cast<double>(vertices) * static_cast<double>(ascii ? 2 * props.size() : record) >
      static_cast<double>(remaining)) {
    throw LoadError(path, "the header declares " + std::to_string(vertices) + " vertices of " +
                              (ascii ? std::to_string(props.size()) + " numbers"
                                     : std::to_string(record) + " bytes") +
                              ", but only " + std::to_string(remaining) +
                              " bytes follow the header (truncated file?)");
  }
  out.xyz.reserve(3 * vertices);
  double v[6] = {0, 0, 0, 0, 0, 0};
  static const char* const kNames[6] = {"x", "y", "z", "nx", "ny", "nz"};
  std::vector<double> vals(props.size());
  for (std::size_t i = 0; i < vertices; ++i) {
    std::size_t at_line = 0;
    if (ascii) {
      std::vector<std::string> t;
      while (t.empty()) {
        if (pos >= data.size()) {
          throw LoadError(path, "the header declares " + std::to_string(vertices) +
                                    " vertices, the file ends after " + std::to_string(i) +
                                    " (truncated file?)");
        }
        std::size_t eol = data.find('\n', pos);
        if (eol == std::string::npos) eol = data.size();
        t = split_ws(data.substr(pos, eol - pos));
        pos = eol + 1;
        ++line_no;
      }
      at_line = line_no;
      if (t.size() != props.size()) {
        throw LoadError(path, line_prefix(line_no) + "vertex " + std::to_string(i) + " has " +
                                  std::to_string(t.size()) + " numbers, the header declares " +
                                  std::to_string(props.size()) + " properties");
      }
      for (std::size_t k = 0; k < t.size(); ++k) {
        if (!parse_decimal(t[k], &vals[k])) {
          throw LoadError(path, line_prefix(line_no) + "property " + props[k].name + " '" + shown_token(t[k]) +
                                    "' is not a number");
        }
      }
    } else {
      const unsigned char* rec = reinterpret_cast<const unsigned char*>(data.data()) + pos + i * record;
      for (std::size_t k = 0; k < props.size(); ++k) {
        vals[k] = decode(rec + off[k], props[k].type, props[k].size, big);
      }
    }
    for (int k = 0; k < 6; ++k) v[k] = want[k] >= 0 ? vals[static_cast<std::size_t>(want[k])] : 0.0;
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(v[k])) {
        throw LoadError(path, (ascii ? line_prefix(at_line) : std::string()) +
                                  "non-finite coordinate at vertex " + std::to_string(i) +
                                  " (property " + kNames[k] + ")");
      }
    }
    push_point(options, v, with_normals ? v + 3 : nullptr, out);
  }
  finish(path, out);
  *result = std::move(out);
  return true;
}

namespace {

// UTF-16 text (with a byte-order mark) as UTF-8, or empty when `d` has no
// UTF-16 BOM. assimp 5.2's OBJ reader finds no vertices in such a file.
std::string utf16_to_utf8(const std::string& d) {
  if (d.size() < 2) return std::string();
  const auto b0 = static_cast<unsigned char>(d[0]), b1 = static_cast<unsigned char>(d[1]);
  const bool be = b0 == 0xFE && b1 == 0xFF, le = b0 == 0xFF && b1 == 0xFE;
  if (!be && !le) return std::string();
  std::string out;
  out.reserve(d.size() / 2);
  for (std::size_t i = 2; i + 1 < d.size(); i += 2) {
    const auto hi = static_cast<unsigned char>(d[be ? i : i + 1]);
    const auto lo = static_cast<unsigned char>(d[be ? i + 1 : i]);
    const unsigned c = (static_cast<unsigned>(hi) << 8) | lo;
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out.push_back(static_cast<char>(0xC0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    } else {  // BMP (a surrogate half becomes a replacement-free 3-byte form: text only)
      out.push_back(static_cast<char>(0xE0 | (c >> 12)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  return out;
}

// A binary STL is an 80-byte header, a uint32 triangle count and 50 bytes per
// triangle; assimp says only "Failed to determine STL storage representation"
// when the size does not match. An ASCII STL starts with "solid" (a binary
// one may too: then the size decides). assimp reads a file of exactly the
// binary size as binary, else one whose first line starts, after a UTF-8
// byte-order mark, spaces or tabs, with "solid" in lower case as ASCII; everything else it refuses with
// that message, which is replaced here by one naming what the file starts with.
void check_stl_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[512] = {};
  in.read(head, sizeof head);
  const auto got = static_cast<std::size_t>(in.gcount());
  const std::uintmax_t size = std::filesystem::file_size(path);
  std::uint32_t n = 0;
  if (got >= 84) std::memcpy(&n, head + 80, 4);
  const double need = 84.0 + 50.0 * n;
  const bool fits = got >= 84 && need == static_cast<double>(size);
  // ASCII STL is text, so a control byte in the first 512 bytes means binary.
  bool text = true;
  for (std::size_t i = 0; i < got && text; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    text = c >= 0x20 || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
  }
  std::size_t lead = 0;
  if (got >= 3 && std::memcmp(head, "\xEF\xBB\xBF", 3) == 0) lead = 3;  // a UTF-8 BOM, which assimp skips
  while (lead < got && (head[lead] == ' ' || head[lead] == '\t')) ++lead;
  const std::string start(head + lead, std::min<std::size_t>(got - lead, 5));
  if (start == "solid" && text) return;
  // Binary exporters often begin the 80-byte header with "solid" too; then
  // the declared triangles must be there (assimp said only 'no vertices').
  if (fits) return;
  const bool solid_any_case = ascii_lower(start) == "solid";
  if (text && got >= 84 && !solid_any_case) {
    std::size_t end = lead;
    while (end < got && end < lead + 40 && head[end] != '\n' && head[end] != '\r') ++end;
    const std::string found =
        end == lead ? std::string("an empty line") : "'" + shown_token(std::string(head + lead, end - lead)) + "'";
    throw LoadError(path, "ASCII STL: the first line must start with 'solid', found " + found +
                              " (nor is it a binary STL: " + std::to_string(size) + " bytes)");
  }
  if (text && solid_any_case) {
    throw LoadError(path, "ASCII STL: the keyword '" + shown_token(start) +
                              "' must be written 'solid', in lower case (assimp reads no other spelling)");
  }
  if (got < 84) {
    throw LoadError(path, "binary STL: " + std::to_string(size) +
                              " bytes, shorter than the 84-byte header and triangle count (and not ASCII: " +
                              (solid_any_case ? "it holds control bytes)" : "it does not start with 'solid')"));
  }
  const std::uint64_t want = 84 + 50 * static_cast<std::uint64_t>(n);
  throw LoadError(path, "binary STL: the header declares " + std::to_string(n) + " triangles (84 + 50 * " +
                            std::to_string(n) + " = " + std::to_string(want) + " bytes), the file has " +
                            std::to_string(size) + " bytes " +
                            (size < want ? std::string("(truncated file?)")
                                         : "(" + std::to_string(size - want) +
                                               " more than that: a wrong count, or data after the triangles)"));
}

}  // namespace

LoadedPoints load_object(const std::string& path, const LoadOptions& options) {
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw std::invalid_argument("scale must be positive and finite");
  }
  const std::string ext = lower_extension(path);
  const bool xyz = ext == ".xyz" || ext == ".xyzn";
  if (ext == ".obj" || ext == ".off" || ext == ".stl" || xyz) {
    check_readable(path, "mesh or point cloud file");
    std::string head(2, '\0');
    {
      std::ifstream in(path, std::ios::binary);
      in.read(&head[0], 2);
    }
    const auto h0 = static_cast<unsigned char>(head[0]), h1 = static_cast<unsigned char>(head[1]);
    if ((h0 == 0xFE && h1 == 0xFF) || (h0 == 0xFF && h1 == 0xFE)) {
      // Through a UTF-8 copy in a private directory of its own (mkdtemp: a
      // fresh name, mode 0700), so runs in parallel never share the copy and
      // no link planted in /tmp can redirect the write.
      namespace fs = std::filesystem;
      std::string dir_name = (fs::temp_directory_path() / "slicegrasp_utf8_XXXXXX").string();
      if (::mkdtemp(&dir_name[0]) == nullptr) {
        throw LoadError(path, std::string("UTF-16 text: cannot create a directory for its UTF-8 copy: ") +
                                  std::strerror(errno));
      }
      struct RemoveDir {
        fs::path dir;
        ~RemoveDir() {
          std::error_code ec;
          fs::remove_all(dir, ec);
        }
      } cleanup{dir_name};
      const fs::path tmp = fs::path(dir_name) / fs::path(path).filename();
      {
        std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
        o << utf16_to_utf8(read_all(path));
        if (!o) throw LoadError(path, "UTF-16 text: cannot write its UTF-8 copy to " + tmp.string());
      }
      LoadOptions o = options;
      o.max_points = 0;
      o.triangles = true;
      LoadedPoints out;
      try {
        out = xyz ? read_xyz(tmp.string(), o) : load_points(tmp.string(), o);
      } catch (const LoadError& e) {
        throw LoadError(path, "(UTF-16 text, read as UTF-8) " + e.problem());
      }
      out.path = path;
      out.notes.push_back("UTF-16 text converted to UTF-8 before reading");
      return out;
    }
  }
  if (ext == ".stl") {
    check_readable(path, "mesh or point cloud file");
    check_stl_size(path);
  }
  if (ext == ".pcd") return read_pcd(path, options);
  if (xyz) return read_xyz(path, options);
  if (ext == ".ply") {
    LoadedPoints out;
    if (read_ply_vertices(path, options, &out)) return out;
  }
  LoadOptions o = options;
  o.max_points = 0;
  o.triangles = true;
  return load_points(path, o);
}

}  // namespace hostio
}  // namespace slicegrasp
