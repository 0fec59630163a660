// host_tools/mesh_io.cpp — assimp-based loader of host_tools/mesh_io.hpp.
#include "mesh_io.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include <sys/stat.h>

#include "io/ascii_case.hpp"
#include "io/decimal.hpp"
#include "io/plural.hpp"
#include "io/same_file.hpp"
#include "io/shown.hpp"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/importerdesc.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace slicegrasp {
namespace hostio {
namespace {

std::string describe(double v) {
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

std::string with_thousands(std::size_t n) {
  std::string s = std::to_string(n);
  for (std::size_t i = s.size(); i > 3; i -= 3) s.insert(i - 3, ",");
  return s;
}

void check_declared_counts(const std::string& path, std::uintmax_t size);

}  // namespace

// Checks the file itself before assimp sees it, for errors assimp words poorly.
void check_readable(const std::string& path, const char* kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory) {
      throw LoadError(path, "cannot access the file: " + ec.message());
    }
    throw LoadError(path, "no such file");
  }
  if (fs::is_directory(st)) throw LoadError(path, std::string("is a directory, not a ") + kind);
  // A FIFO or a device would block or never end; assimp needs a real file anyway.
  if (!fs::is_regular_file(st)) throw LoadError(path, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int e = errno;
    throw LoadError(path, std::string("cannot be opened for reading: ") +
                              (e != 0 ? std::strerror(e) : "unknown error"));
  }
  char c = 0;
  if (!in.get(c)) throw LoadError(path, "the file is empty (0 bytes)");
  in.close();
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec) check_declared_counts(path, size);
}

namespace {

// The bytes of `path`, read whole; empty when it cannot be read or is empty
// (the line checks then leave the file to assimp and the other checks).
std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = in.tellg();
  if (size <= 0) return std::string();
  std::string buf(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(&buf[0], static_cast<std::streamsize>(size));
  buf.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return buf;
}

// Whitespace-separated tokens of `path` from byte `offset` on, after skipping
// the first `skip` of them; stops counting at `needed`. With `comments`, '#'
// starts a comment that runs to the end of the line (OFF).
std::uintmax_t count_tokens(const std::string& path, std::uintmax_t offset, std::uintmax_t skip,
                            std::uintmax_t needed, bool comments) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::vector<char> buf(1 << 16);
  std::uintmax_t tokens = 0;
  bool in_token = false;
  bool in_comment = false;
  while (in && tokens < skip + needed) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    for (std::size_t i = 0; i < got; ++i) {
      const char c = buf[i];
      if (in_comment) {
        if (c == '\n' || c == '\r') in_comment = false;
        continue;
      }
      if (comments && c == '#') {
        in_comment = true;
        in_token = false;
        continue;
      }
      const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
      if (!space && !in_token) ++tokens;
      in_token = !space;
    }
    if (got == 0) break;
  }
  return tokens > skip ? tokens - skip : 0;
}

// An ASCII OFF's vertex and face lines, read the way assimp's OFF reader
// reads them, for what it would change silently: it clamps a face index past
// the vertices to the last vertex, drops faces that declare more than 9
// indices, reads a missing index, count or coordinate as 0, and takes a
// missing edge count from the first vertex. Throws LoadError naming the line; files
// it cannot follow (no OFF keyword, "4OFF", "nOFF", BINARY, no faces) are left
// to assimp and the other checks.
void check_off_lines(const std::string& path) {
  const std::string buf = file_bytes(path);
  if (buf.empty()) return;
  std::size_t c = 0, line = 1;
  const std::size_t end = buf.size();
  const auto at = [&](std::size_t i) { return i < end ? buf[i] : '\0'; };
  const auto line_end = [](char ch) { return ch == '\r' || ch == '\n' || ch == '\0' || ch == '\f'; };
  const auto step = [&]() {  // a line ends at '\n', or at a '\r' that no '\n' follows (old Mac files)
    if (buf[c] == '\n' || (buf[c] == '\r' && at(c + 1) != '\n')) ++line;
    ++c;
  };
  // assimp's NextToken(): blanks, line ends and '#' comment lines.
  const auto next_token = [&]() {
    for (;;) {
      while (c < end && (buf[c] == ' ' || buf[c] == '\t' || buf[c] == '\r' || buf[c] == '\n' || buf[c] == '\f')) step();
      if (c >= end || buf[c] != '#') return;
      while (c < end && buf[c] != '\n' && buf[c] != '\r') step();
    }
  };
  const auto digits = [&](std::uint64_t* v) {  // strtoul10(), saturating; false when no digit
    const std::size_t from = c;
    *v = 0;
    while (c < end && buf[c] >= '0' && buf[c] <= '9') {
      *v = *v > (UINT64_MAX - 9) / 10 ? UINT64_MAX : *v * 10 + static_cast<std::uint64_t>(buf[c] - '0');
      ++c;
    }
    return c > from;
  };
  next_token();
  std::size_t k = c;
  while (k < end && (buf[k] == 'S' || buf[k] == 'T' || buf[k] == 'C' || buf[k] == 'N')) ++k;
  if (buf.compare(k, 3, "OFF") != 0) return;
  c = k + 3;
  next_token();
  std::uint64_t nv = 0, nf = 0, ne = 0;
  if (!digits(&nv)) return;
  next_token();
  if (!digits(&nf)) return;
  const std::size_t counts_line = line;
  next_token();
  if (nv == 0 || nf == 0) return;
  // assimp takes the next number it finds as the edge count, on this line or
  // a later one. A file without one gives it the first vertex's leading
  // digits ("1.5 2 3" becomes the vertex (0.5, 2, 3)): an edge count that is
  // not a whole token, or that shares a later line with more numbers, is that.
  const std::size_t edge_line = line;
  const bool edge_digits = digits(&ne);
  const char next = at(c);
  bool whole = edge_digits && (next == ' ' || next == '\t' || line_end(next) || next == '#');
  if (whole && edge_line != counts_line) {
    std::size_t k2 = c;
    while (k2 < end && (buf[k2] == ' ' || buf[k2] == '\t')) ++k2;
    whole = line_end(at(k2)) || at(k2) == '#';  // nothing else on the edge count's own line
  }
  if (!whole) {
    throw LoadError(path, "line " + std::to_string(counts_line) + ": the counts '" + std::to_string(nv) + " " +
                              std::to_string(nf) + "' have no edge count; assimp would read the first vertex's "
                              "leading digits as it (write '" + std::to_string(nv) + " " + std::to_string(nf) +
                              " 0')");
  }
  next_token();
  // assimp's GetNextLine(): the text up to a line end; empty lines are skipped.
  std::size_t from = 0, upto = 0, lineno = 0;
  const auto next_line = [&]() {
    if (c >= end || buf[c] == '\0') return false;
    from = c;
    lineno = line;
    while (!line_end(at(c))) ++c;
    upto = c;
    while (c < end && line_end(buf[c]) && buf[c] != '\0') step();
    return true;
  };
  const auto where = [&]() { return "line " + std::to_string(lineno) + ": "; };
  for (std::uint64_t v = 0; v < nv; ++v) {
    if (!next_line()) return;  // fewer vertex lines than declared: check_declared_counts and assimp say so
    const std::string text = buf.substr(from, upto - from);
    const std::size_t hash = text.find('#');
    std::istringstream ls(hash == std::string::npos ? text : text.substr(0, hash));
    int numbers = 0;
    for (std::string tok; numbers < 3 && ls >> tok; ++numbers) {
      char* stop = nullptr;
      std::strtod(tok.c_str(), &stop);
      if (stop == tok.c_str()) break;
    }
    if (numbers < 3) {
      throw LoadError(path, where() + "vertex " + std::to_string(v) + " has " + std::to_string(numbers) +
                                " numbers before anything else, x y z needed (assimp would read the rest as 0)");
    }
  }
  for (std::uint64_t f = 0; f < nf; ++f) {
    if (!next_line()) {
      throw LoadError(path, "the header declares " + std::to_string(nf) + " faces, but the file ends after " +
                                std::to_string(f));
    }
    const std::string face = "face " + std::to_string(f);
    const std::size_t after = c;  // the next line (next_line() counted its line ends)
    c = from;
    const auto blanks = [&]() {
      while (c < upto && (buf[c] == ' ' || buf[c] == '\t')) ++c;
    };
    blanks();
    std::uint64_t n = 0;
    if (!digits(&n)) {
      throw LoadError(path, where() + face + " does not start with its vertex count (assimp would read 0 and drop it)");
    }
    // A face of 0 indices (assimp drops it) or of 1 or 2 (no surface; the
    // loader skips it) loses nothing: only what would change is refused.
    if (n > 9) {
      throw LoadError(path, where() + face + " has " + std::to_string(n) +
                                " vertex indices; assimp's OFF reader drops faces of more than 9 (triangulate the file)");
    }
    for (std::uint64_t m = 0; m < n; ++m) {
      blanks();
      std::uint64_t idx = 0;
      if (at(c) == '-') {
        throw LoadError(path, where() + face + ": vertex index " + std::to_string(m + 1) + " is negative");
      }
      if (c >= upto || !digits(&idx)) {
        throw LoadError(path, where() + face + " lists " + std::to_string(m) + " of its " + std::to_string(n) +
                                  " vertex indices");
      }
      if (idx >= nv) {
        throw LoadError(path, where() + face + " refers to vertex " + std::to_string(idx) + ", but the file has " +
                                  std::to_string(nv) + " vertices (0 to " + std::to_string(nv - 1) + ")");
      }
    }
    c = after;
  }
}

// An ASCII PLY's layout: its elements in header order, each with its count
// and its properties (a list or a scalar, its name, and whether its values
// are integers: char, uchar, short, ushort, int, uint and the sized names).
struct PlyProperty {
  bool list;
  std::string name;
  bool integer;
  int size = 4;                 // bytes of a value (binary)
  int count_size = 0;           // a list: bytes of its count (binary)
  bool count_signed = false;    // a list: its count type is signed
  bool count_float = false;     // a list: its count type is float or double
};
struct PlyElement {
  std::string name;
  double count;
  std::vector<PlyProperty> props;
};

bool ply_integer_type(const std::string& t) {
  static const char* const kInts[] = {"char",  "uchar", "short", "ushort", "int",    "uint",
                                      "int8",  "uint8", "int16", "uint16", "int32",  "uint32"};
  for (const char* k : kInts)
    if (t == k) return true;
  return false;
}

// Whole tokens as assimp's PLY reader reads them whole: an unsigned count
// (digits only: "+3" reads as 0, "3.0" as 3 then 0), a signed integer, or a
// real number ([+-]digits[.digits][e[+-]digits], or nan / inf).
bool ply_digits(const std::string& s, std::size_t from, std::size_t len) {
  if (len == 0) return false;
  for (std::size_t i = from; i < from + len; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}
bool ply_integer(const std::string& s, std::size_t from, std::size_t len) {
  const bool sign = len > 0 && (s[from] == '-' || s[from] == '+');
  return ply_digits(s, from + (sign ? 1 : 0), len - (sign ? 1 : 0));
}
bool ply_real(const std::string& s, std::size_t from, std::size_t len) {
  std::size_t i = from;
  const std::size_t e = from + len;
  if (i < e && (s[i] == '-' || s[i] == '+')) ++i;
  if (i < e && (s[i] == 'n' || s[i] == 'N' || s[i] == 'i' || s[i] == 'I')) {
    const std::string word = ascii_lower(s.substr(i, e - i));
    return word == "nan" || word == "inf" || word == "infinity";
  }
  std::size_t mantissa = 0;
  while (i < e && s[i] >= '0' && s[i] <= '9') ++i, ++mantissa;
  if (i < e && s[i] == '.') {
    ++i;
    while (i < e && s[i] >= '0' && s[i] <= '9') ++i, ++mantissa;
  }
  if (mantissa == 0) return false;
  if (i < e && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < e && (s[i] == '-' || s[i] == '+')) ++i;
    const std::size_t exp_from = i;
    while (i < e && s[i] >= '0' && s[i] <= '9') ++i;
    if (i == exp_from) return false;
  }
  return i == e;
}

// An ASCII PLY's data lines against the header's layout, read the way
// assimp's PLY reader reads them (IOStreamBuffer::getNextLine: a line end
// at the start of a read is skipped once; a second blank line, or a blank
// CRLF line, is an empty instance). assimp reads a face list shorter than its
// count on from the next line, takes an empty line for an instance (then
// loses the last), and reads a word as 0. Every instance must hold exactly
// its properties' numbers (a list's count, then that many values), each a
// number of its type; a list the line lacks altogether is read as empty by
// assimp and allowed (models/PLY/issue623.ply). Faces of fewer than 3
// indices carry no surface and are allowed (the loader skips them). The
// file must hold every declared instance and nothing but blank lines after
// the last (assimp reads a file cut short, or one with more data than its
// header declares, without a word). Throws
// LoadError naming the line; `data` is the offset of the first data byte,
// `data_line` its line number.
void check_ply_lines(const std::string& path, std::uintmax_t data, std::size_t data_line,
                     const std::vector<PlyElement>& layout) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(data));
  std::streambuf* sb = in.rdbuf();
  using Traits = std::char_traits<char>;
  const int eof = Traits::eof();
  const auto line_end = [](int ch) { return ch == '\r' || ch == '\n' || ch == '\0' || ch == '\f'; };
  std::string line;
  std::size_t phys = data_line, lineno = data_line;
  std::vector<std::pair<std::size_t, std::size_t>> tok;  // the line's tokens as (start, length): no copies
  std::size_t ntok = 0;
  const auto next_line = [&]() {
    int ch = sb->sgetc();
    if (ch == eof) return false;
    if (line_end(ch)) {  // skip to after the next '\n', once
      while (ch != eof && ch != '\n') ch = sb->snextc();
      if (ch == eof) return false;
      ++phys;
      ch = sb->snextc();
      if (ch == eof) return false;
    }
    lineno = phys;
    line.clear();
    while (ch != eof && !line_end(ch)) {
      line.push_back(Traits::to_char_type(ch));
      ch = sb->snextc();
    }
    if (ch == '\n') ++phys;
    if (ch != eof) sb->sbumpc();  // one line-end character
    ntok = 0;
    for (std::size_t c = 0; c < line.size();) {
      while (c < line.size() && (line[c] == ' ' || line[c] == '\t')) ++c;
      const std::size_t from = c;
      while (c < line.size() && line[c] != ' ' && line[c] != '\t') ++c;
      if (c == from) break;
      if (ntok == tok.size()) tok.emplace_back();
      tok[ntok++] = {from, c - from};
    }
    return true;
  };
  const auto word = [&](std::size_t k) {
    return shown_token(std::string_view(line).substr(tok[k].first, tok[k].second));
  };
  for (const PlyElement& e : layout) {
    for (double i = 0; i < e.count; ++i) {
      if (!next_line()) {
        if (e.props.empty()) break;  // nothing to read; the next element says if it is missing
        std::ostringstream w;
        w << std::fixed << std::setprecision(0) << "the header declares " << e.count << " " << e.name
          << " elements, but the file ends after " << i << " of them (line " << phys << "; truncated file?)";
        throw LoadError(path, w.str());
      }
      const auto what = [&]() {  // built only for a message
        std::ostringstream w;
        w << std::fixed << std::setprecision(0) << "line " << lineno << ": " << e.name << " " << i;
        return w.str();
      };
      if (ntok == 0 && !e.props.empty()) {
        throw LoadError(path, what() + " is a blank line (assimp would read an empty " + e.name +
                                  " there and lose the last one)");
      }
      const auto bad_value = [&](std::size_t k, const PlyProperty& p) {
        return LoadError(path, what() + ": '" + word(k) + "' is not " + (p.integer ? "an integer" : "a number") +
                                   " (property '" + p.name + "')");
      };
      std::size_t k = 0;
      for (const PlyProperty& p : e.props) {
        if (p.list && k == ntok) continue;  // absent: read as empty
        if (k >= ntok) {
          throw LoadError(path, what() + " has " + std::to_string(ntok) + " numbers; its property '" +
                                    p.name + "' is missing");
        }
        if (!p.list) {
          if (!(p.integer ? ply_integer(line, tok[k].first, tok[k].second) : ply_real(line, tok[k].first, tok[k].second)))
            throw bad_value(k, p);
          ++k;
          continue;
        }
        if (!ply_digits(line, tok[k].first, tok[k].second) || tok[k].second > 9) {
          throw LoadError(path, what() + ": the count of list '" + p.name + "' is '" + word(k) +
                                    "', not a whole number");
        }
        const std::size_t n = static_cast<std::size_t>(std::stoul(line.substr(tok[k].first, tok[k].second)));
        if (n > ntok - k - 1) {
          throw LoadError(path, what() + " lists " + std::to_string(ntok - k - 1) + " of the " + std::to_string(n) +
                                    " values of its list '" + p.name + "'");
        }
        for (std::size_t v = k + 1; v <= k + n; ++v) {
          if (!(p.integer ? ply_integer(line, tok[v].first, tok[v].second) : ply_real(line, tok[v].first, tok[v].second)))
            throw bad_value(v, p);
        }
        k += 1 + n;
      }
      if (k < ntok) {
        throw LoadError(path, what() + " has " + std::to_string(ntok) + " numbers, " +
                                  std::to_string(ntok - k) + " more than its properties take");
      }
    }
  }
  // What follows the last declared element would be lost without a word.
  while (next_line()) {
    if (ntok > 0) {
      throw LoadError(path, "line " + std::to_string(lineno) + ": '" + word(0) +
                                "' follows the last element the header declares (more data than declared?)");
    }
  }
}

// A binary PLY's data against the header's layout, walked the way assimp
// reads it: every list's count is read (in the file's byte order) and must be
// 0 or more and fit, with its values, in what is left of the file, and the
// data must end where the file ends. assimp trusts a list's count and
// reserves memory for it first (a 279-byte file with a count of 2,000,000,000
// took 15.6 GB and half a minute before "File corrupted"), and reads a file
// cut short, or one with more data than declared, without a word. Throws
// LoadError naming the element, its index and the byte offset.
void check_ply_binary(const std::string& path, std::uintmax_t data, std::uintmax_t size, bool big_endian,
                      const std::vector<PlyElement>& layout) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(data));
  std::streambuf* sb = in.rdbuf();
  std::uintmax_t pos = data;
  std::uintmax_t at = data;  // where the value being read starts
  const auto where = [&](const PlyElement& e, double i) {
    std::ostringstream w;
    w << std::fixed << std::setprecision(0) << e.name << " " << i << " (byte " << at << ")";
    return w.str();
  };
  const auto cut_short = [&](const PlyElement& e, double i, const std::string& what) {
    std::ostringstream w;
    w << std::fixed << std::setprecision(0) << where(e, i) << ": " << what << ", but the file has " << size
      << " bytes (truncated file, or a wrong count in the header?)";
    return LoadError(path, w.str());
  };
  for (const PlyElement& e : layout) {
    bool has_list = false;
    std::uintmax_t fixed = 0;  // bytes of an instance without lists
    for (const PlyProperty& p : e.props) {
      has_list = has_list || p.list;
      if (!p.list) fixed += static_cast<std::uintmax_t>(p.size);
    }
    if (!has_list) {  // one step: instances of the same size
      const double bytes = e.count * static_cast<double>(fixed);
      if (static_cast<double>(pos) + bytes > static_cast<double>(size)) {
        // the first instance the file does not hold whole
        const double first = fixed > 0 ? std::floor(static_cast<double>(size - pos) / static_cast<double>(fixed)) : 0;
        at = pos + static_cast<std::uintmax_t>(first) * fixed;
        std::ostringstream w;
        w << std::fixed << std::setprecision(0) << "the header's " << e.count << " of " << fixed
          << " bytes each need " << bytes << " bytes from byte " << pos;
        throw cut_short(e, first, w.str());
      }
      pos += static_cast<std::uintmax_t>(bytes);
      sb->pubseekpos(static_cast<std::streamoff>(pos));
      continue;
    }
    for (double i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.props) {
        at = pos;
        if (!p.list) {
          if (pos + static_cast<std::uintmax_t>(p.size) > size) throw cut_short(e, i, "property '" + p.name + "' is past the end");
          for (int b = 0; b < p.size; ++b) sb->sbumpc();
          pos += static_cast<std::uintmax_t>(p.size);
          continue;
        }
        if (pos + static_cast<std::uintmax_t>(p.count_size) > size)
          throw cut_short(e, i, "the count of list '" + p.name + "' is past the end");
        unsigned char raw[8] = {};
        for (int b = 0; b < p.count_size; ++b) raw[b] = static_cast<unsigned char>(sb->sbumpc());
        std::uint64_t u = 0;
        for (int b = 0; b < p.count_size; ++b) {
          const int k = big_endian ? b : p.count_size - 1 - b;
          u = (u << 8) | raw[k];
        }
        double n = static_cast<double>(u);
        if (p.count_float) {  // a float or double count, read as its type
          if (p.count_size == 4) {
            float f = 0;
            const auto u32 = static_cast<std::uint32_t>(u);
            std::memcpy(&f, &u32, 4);
            n = static_cast<double>(f);
          } else {
            std::memcpy(&n, &u, 8);
          }
          if (!(n == std::floor(n))) {
            std::ostringstream w;
            w << where(e, i) << ": list '" << p.name << "' has a count of " << n << ", not a whole number";
            throw LoadError(path, w.str());
          }
        } else if (p.count_signed && p.count_size < 8 && (u >> (8 * p.count_size - 1)) != 0) {
          n -= std::ldexp(1.0, 8 * p.count_size);  // two's complement
        }
        pos += static_cast<std::uintmax_t>(p.count_size);
        if (n < 0) {
          std::ostringstream w;
          w << std::fixed << std::setprecision(0) << where(e, i) << ": list '" << p.name << "' has a negative count ("
            << n << ")";
          throw LoadError(path, w.str());
        }
        const double bytes = n * p.size;
        if (static_cast<double>(pos) + bytes > static_cast<double>(size)) {
          std::ostringstream w;
          w << std::fixed << std::setprecision(0) << "list '" << p.name << "' declares " << n << " values of " << p.size
            << " bytes";
          throw cut_short(e, i, w.str());
        }
        pos += static_cast<std::uintmax_t>(bytes);
        for (double b = 0; b < bytes; ++b) sb->sbumpc();
      }
    }
  }
  // After the data, blank space (a writer's closing line end, which assimp
  // ignores) is allowed, as blank lines are after ASCII data.
  for (std::uintmax_t at_end = pos; at_end < size; ++at_end) {
    const int ch = sb->sbumpc();
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') continue;
    std::ostringstream w;
    w << "the data the header declares ends at byte " << pos << ", but the file has " << size << " bytes ("
      << size - pos << " more, not all blank; a wrong count in the header?)";
    throw LoadError(path, w.str());
  }
}

// Element counts that a file's header declares must fit in the file: assimp's
// OFF and PLY readers trust them and reserve (and touch) memory for them first,
// so a corrupt count (invalid/OutOfMemory.off declares 353,535,235,358
// vertices) costs tens of GB and a minute before they give up. Only OFF and PLY
// headers are checked. A PLY header is checked whole (a malformed format,
// element or property line is an error naming it); an OFF header whose
// counts cannot be parsed is left to assimp.
void check_declared_counts(const std::string& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  std::string head(65536, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::istringstream hs(head);
  std::string first;
  if (!(hs >> first)) return;
  const auto too_big = [&](const std::string& what) {
    throw LoadError(path, "the header declares " + what + ", more than a file of " +
                              std::to_string(size) + " bytes can hold (corrupt header?)");
  };

  // A first word that names OFF or PLY, but not exactly: assimp picks its
  // reader by the file's extension and the start of its first line, and
  // re-read for ever a file starting "OFF99999999999999999999" and one
  // starting "ply\xdc 1.0".
  const std::string ext = lower_extension(path);
  {
    // A word that starts as an OFF keyword does (or holds OFF in a .off
    // file) must be one; "#OFF..." atop an OBJ is left alone.
    std::size_t k = first.compare(0, 2, "ST") == 0 ? 2 : 0;
    for (const char c : {'C', 'N', '4', 'n'}) k += k < first.size() && first[k] == c ? std::size_t{1} : std::size_t{0};
    const bool names_off = first.compare(k, 3, "OFF") == 0 || (ext == ".off" && first.find("OFF") != std::string::npos);
    if (names_off && first.compare(k, std::string::npos, "OFF") != 0) {
      throw LoadError(path, "line 1: '" + shown_token(first) + "' is not an OFF keyword ([ST][C][N][4][n]OFF)");
    }
  }
  if ((ext == ".ply" || first.compare(0, 3, "ply") == 0) && first != "ply") {
    throw LoadError(path, "line 1: a PLY file starts with the line 'ply', found '" + shown_token(first) + "'");
  }

  // OFF: [ST][C][N][4][n]OFF, then (comments allowed) "vertices faces edges".
  const std::size_t off = first.rfind("OFF");
  if (off != std::string::npos && off + 3 == first.size() && first.size() <= 8) {
    std::string line;
    std::getline(hs, line);  // the rest of the keyword line (may hold the counts)
    std::string rest = line;
    if (rest.find("BINARY") != std::string::npos) return;
    double counts[2] = {-1, -1};
    int got = 0;
    for (int guard = 0; guard < 1000 && got < 2; ++guard) {
      const std::size_t hash = rest.find('#');
      std::istringstream ls(hash == std::string::npos ? rest : rest.substr(0, hash));
      double v = 0;
      while (got < 2 && ls >> v) counts[got++] = v;
      if (got < 2 && !std::getline(hs, rest)) break;
    }
    if (got < 2) return;
    if (counts[0] < 0 || counts[1] < 0) {
      throw LoadError(path, "the header declares a negative vertex or face count");
    }
    // Each ASCII vertex takes at least 6 bytes ("0 0 0\n"), each face 2.
    if (6.0 * counts[0] + 2.0 * counts[1] > static_cast<double>(size)) {
      std::ostringstream w;
      w << std::fixed << std::setprecision(0) << counts[0] << " vertices and " << counts[1]
        << " faces";
      too_big(w.str());
    }
    // The size check passes a file padded with blank space; assimp then fills
    // the missing vertices with zeros. An ASCII OFF needs at least 3 numbers per
    // vertex and 1 per face after the keyword and the three counts ("nOFF",
    // which has a dimension first, is left to assimp).
    if (first.find('n') != std::string::npos) return;
    const double need_d = 3.0 * counts[0] + counts[1];
    const auto need = static_cast<std::uintmax_t>(need_d);
    // A file that omits the edge count has one count fewer: allow one token.
    const std::uintmax_t have = count_tokens(path, 0, 4, need, true);
    if (have + 1 < need) {
      std::ostringstream w;
      w << std::fixed << std::setprecision(0) << "the header declares " << counts[0]
        << " vertices and " << counts[1] << " faces (at least " << need_d
        << " numbers), but the file holds only " << have << " numbers after it (truncated file?)";
      throw LoadError(path, w.str());
    }
    check_off_lines(path);
    return;
  }

  // PLY: "element NAME COUNT" lines up to end_header; every element takes at
  // least one byte per property in binary (scalar sizes; a list at least its
  // count) and two bytes per property in ASCII.
  if (first == "ply") {
    std::string line;
    bool ascii = false;
    bool big_endian = false;
    double needed = 0;
    double elem_count = 0;
    double elem_min = 0;
    double tokens_needed = 0;  // ASCII: one number per scalar property
    double elem_tokens = 0;
    std::string elem_name;
    std::ostringstream declared;
    int vertex_blocks = 0;
    bool has_xyz[3] = {false, false, false};  // of the vertex element
    std::vector<PlyElement> layout;           // for the ASCII line check
    const auto close_element = [&]() {
      needed += elem_count * elem_min;
      tokens_needed += elem_count * elem_tokens;
      elem_tokens = 0;
      if (elem_count > 0) {
        declared << (declared.tellp() > 0 ? ", " : "") << std::fixed << std::setprecision(0)
                 << elem_count << " " << elem_name << (elem_count == 1 ? "" : " elements");
      }
      elem_count = 0;
      elem_min = 0;
    };
    const auto scalar_size = [](const std::string& t) -> double {
      if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
      if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
      if (t == "double" || t == "float64") return 8;
      return 4;
    };
    const auto is_scalar = [](const std::string& t) {
      return ply_integer_type(t) || t == "float" || t == "double" || t == "float32" || t == "float64";
    };
    // Every header line is checked here, not left to assimp: its PLY reader
    // crashed on a header whose element count read "400e", and re-read for
    // ever a 258-byte file cut after "element vertex ".
    std::size_t lineno = 0;  // the first getline reads the rest of line 1 ("ply")
    const auto where = [&]() { return "line " + std::to_string(lineno) + ": "; };
    bool ended = false;
    while (std::getline(hs, line)) {
      ++lineno;
      std::istringstream ls(line);
      std::string kw;
      if (!(ls >> kw)) continue;
      if (lineno == 1) {
        throw LoadError(path, where() + "the PLY magic line must be 'ply' alone, found '" +
                                  shown_token(kw) + "' after it");
      }
      if (kw == "end_header") {
        std::string extra;
        if (ls >> extra) throw LoadError(path, where() + "end_header followed by '" + shown_token(extra) + "'");
        ended = true;
        break;
      }
      // Other lines are read as comments, as assimp does: Blender 2.47 wrote
      // a bare "Created by Blender3D ..." line (assimp-testmodels' Wuson.ply).
      if (kw != "format" && kw != "element" && kw != "property") continue;
      std::vector<std::string> w;
      for (std::string x; ls >> x;) w.push_back(x);
      const auto found = [&w]() {  // the line's words after its keyword, as the user wrote them
        std::string f;
        for (std::size_t i = 0; i < w.size(); ++i) f += (i > 0 ? " " : "") + shown_token(w[i]);
        return f;
      };
      if (kw == "format") {
        double version = 0;
        if (w.size() != 2 || !parse_decimal(w[1], &version)) {
          throw LoadError(path, where() + "'format' needs a type and a version (as 'format ascii 1.0'), found '" +
                                    found() + "'");
        }
        const std::string& f = w[0];
        ascii = f == "ascii";
        big_endian = f == "binary_big_endian";
        if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
          throw LoadError(path, "PLY format '" + f + "' is not ascii, binary_little_endian or binary_big_endian");
      } else if (kw == "element") {
        if (w.size() != 2 || !ply_digits(w[1], 0, w[1].size())) {
          throw LoadError(path, where() + "'element' needs a name and a whole count (as 'element vertex 8'), found '" +
                                    found() + "'");
        }
        close_element();
        elem_name = w[0];
        const double n = std::strtod(w[1].c_str(), nullptr);  // digits only (checked): inf when huge
        elem_count = n;
        layout.push_back({elem_name, n, {}});
        if (elem_name == "vertex" && ++vertex_blocks > 1)
          throw LoadError(path, "the PLY header declares 'element vertex' twice (assimp would read only one)");
      } else {  // "property TYPE NAME" or "property list COUNT_TYPE TYPE NAME"
        const bool list = !w.empty() && w[0] == "list";
        const bool well_formed = list ? w.size() == 4 && is_scalar(w[1]) && is_scalar(w[2])
                                      : w.size() == 2 && is_scalar(w[0]);
        if (!well_formed) {
          throw LoadError(path, where() + "'property' needs TYPE NAME or list COUNT_TYPE TYPE NAME with PLY "
                                          "scalar types (char ... float64), found '" + found() + "'");
        }
        if (layout.empty()) throw LoadError(path, where() + "a property before any element");
        PlyProperty prop{list, list ? w[3] : w[1], ply_integer_type(list ? w[2] : w[0])};
        prop.size = static_cast<int>(scalar_size(list ? w[2] : w[0]));
        if (list) {
          prop.count_size = static_cast<int>(scalar_size(w[1]));
          prop.count_signed = w[1] == "char" || w[1] == "short" || w[1] == "int" || w[1] == "int8" ||
                              w[1] == "int16" || w[1] == "int32";
          prop.count_float = !ply_integer_type(w[1]);  // a scalar type (checked): float or double
        }
        layout.back().props.push_back(prop);
        if (elem_name == "vertex" && !list) {
          for (int a = 0; a < 3; ++a) has_xyz[a] = has_xyz[a] || prop.name == std::string(1, char('x' + a));
        }
        // Lists are not counted: assimp reads a list its data lines lack
        // (models/PLY/issue623.ply declares one per vertex) as empty.
        if (!list) elem_tokens += 1;
        if (ascii) {
          elem_min += 2;
        } else {
          elem_min += scalar_size(w[list ? 1 : 0]);  // a list: at least its count
        }
      }
    }
    if (!ended)
      throw LoadError(path, "the PLY header has no end_header line (a truncated file, or not a PLY file)");
    for (int a = 0; a < 3 && vertex_blocks > 0; ++a) {
      if (!has_xyz[a])
        throw LoadError(path, std::string("the PLY vertex element has no property ") + char('x' + a) +
                                  " (assimp would read it as 0)");
    }
    close_element();
    if (needed > static_cast<double>(size)) too_big(declared.str());
    const std::streamoff data = hs.tellg();
    if (data < 0) return;
    if (!ascii) {
      check_ply_binary(path, static_cast<std::uintmax_t>(data), size, big_endian, layout);
      return;
    }
    // ASCII: a file padded with blank space passes the size check, and
    // assimp fills the missing elements with zeros; count the numbers.
    const auto need = static_cast<std::uintmax_t>(tokens_needed);
    const std::uintmax_t have =
        need > 0 ? count_tokens(path, static_cast<std::uintmax_t>(data), 0, need, false) : 0;
    if (have < need) {
      std::ostringstream w;
      w << std::fixed << std::setprecision(0) << "the header declares " << declared.str()
        << " (at least " << tokens_needed << " numbers), but the file holds only " << have
        << " numbers after the header (truncated file?)";
      throw LoadError(path, w.str());
    }
    // assimp's reader took "end_header" and one line-end character: after a
    // CRLF header, its next read starts at the '\n' (which it skips once).
    std::streamoff from = data;
    if (from >= 2 && head[static_cast<std::size_t>(from - 2)] == '\r') --from;
    const std::size_t from_line =
        static_cast<std::size_t>(std::count(head.begin(), head.begin() + from, '\n')) + 1;
    check_ply_lines(path, static_cast<std::uintmax_t>(from), from_line, layout);
  }
}

struct Instance {
  unsigned mesh;
  aiMatrix4x4 transform;
};

// Every (mesh, accumulated node transform) pair; meshes no node references are
// added once, untransformed.
std::vector<Instance> instances(const aiScene& scene) {
  std::vector<Instance> out;
  std::vector<bool> referenced(scene.mNumMeshes, false);
  if (scene.mRootNode != nullptr) {
    std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack;
    stack.emplace_back(scene.mRootNode, scene.mRootNode->mTransformation);
    std::size_t visited = 0;
    while (!stack.empty()) {
      const auto [node, m] = stack.back();
      stack.pop_back();
      if (++visited > 10'000'000) break;  // a cyclic graph would be a loader bug; stay bounded
      for (unsigned i = 0; i < node->mNumMeshes; ++i) {
        const unsigned mi = node->mMeshes[i];
        if (mi < scene.mNumMeshes) {
          out.push_back({mi, m});
          referenced[mi] = true;
        }
      }
      for (unsigned c = 0; c < node->mNumChildren; ++c) {
        const aiNode* child = node->mChildren[c];
        if (child != nullptr) stack.emplace_back(child, m * child->mTransformation);
      }
    }
  }
  for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
    if (!referenced[i]) out.push_back({i, aiMatrix4x4()});
  }
  return out;
}

}  // namespace

std::size_t deduplicate(std::vector<double>& xyz, std::vector<double>* normals, bool mean_normals) {
  const std::size_t n = xyz.size() / 3;
  const bool with_normals = normals != nullptr && normals->size() == xyz.size();
  for (double& v : xyz) {
    if (v == 0.0) v = 0.0;  // -0 -> +0, so equal coordinates compare and sort alike
  }
  // Sort (x, y, z, index) records by value: contiguous records sort several
  // times faster than an index array compared through the coordinates, and
  // the index breaks ties, so the first of equal points comes first.
  struct Rec {
    double p[3];
    std::size_t i;
  };
  std::vector<Rec> recs(n);
  for (std::size_t i = 0; i < n; ++i) recs[i] = Rec{{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, i};
  const auto same = [](const Rec& a, const Rec& b) { return a.p[0] == b.p[0] && a.p[1] == b.p[1] && a.p[2] == b.p[2]; };
  std::sort(recs.begin(), recs.end(), [](const Rec& a, const Rec& b) {
    if (a.p[0] != b.p[0]) return a.p[0] < b.p[0];
    if (a.p[1] != b.p[1]) return a.p[1] < b.p[1];
    if (a.p[2] != b.p[2]) return a.p[2] < b.p[2];
    return a.i < b.i;
  });
  std::vector<bool> keep(n, true);
  for (std::size_t k = 1; k < n; ++k) {
    if (same(recs[k], recs[k - 1])) keep[recs[k].i] = false;
  }
  if (with_normals && mean_normals) {
    for (std::size_t b = 0; b < n;) {
      std::size_t e = b + 1;
      while (e < n && same(recs[e], recs[b])) ++e;
      if (e - b > 1) {
        double m[3] = {0, 0, 0};
        for (std::size_t k = b; k < e; ++k) {
          for (std::size_t c = 0; c < 3; ++c) m[c] += (*normals)[3 * recs[k].i + c];
        }
        const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        if (len > 1e-9) {  // else they cancel: the first one's is kept
          for (std::size_t c = 0; c < 3; ++c) (*normals)[3 * recs[b].i + c] = m[c] / len;
        }
      }
      b = e;
    }
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    if (w != i) {
      std::copy_n(xyz.begin() + static_cast<std::ptrdiff_t>(3 * i), 3,
                  xyz.begin() + static_cast<std::ptrdiff_t>(3 * w));
      if (with_normals) {
        std::copy_n(normals->begin() + static_cast<std::ptrdiff_t>(3 * i), 3,
                    normals->begin() + static_cast<std::ptrdiff_t>(3 * w));
      }
    }
    ++w;
  }
  xyz.resize(3 * w);
  xyz.shrink_to_fit();
  if (with_normals) normals->resize(3 * w);
  return w;
}

double unit_scale(const std::string& unit) {
  if (unit == "m" || unit == "metre" || unit == "metres" || unit == "meter" || unit == "meters") {
    return 1.0;
  }
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  throw std::invalid_argument("unknown unit '" + unit + "' (expected m, cm or mm)");
}

namespace {

// Appends one point (file units) scaled to metres, after checking it.
void add_point(const std::string& path, const LoadOptions& options, double x, double y, double z,
               std::size_t vertex, std::size_t mesh, std::vector<double>& xyz) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    std::ostringstream s;
    s << "non-finite coordinate at vertex " << vertex << " of mesh " << mesh << ": (" << x << ", "
      << y << ", " << z << ")";
    throw LoadError(path, s.str());
  }
  const double c[3] = {x * options.scale, y * options.scale, z * options.scale};
  for (double v : c) {
    if (!std::isfinite(v)) {
      std::ostringstream s;
      s << "vertex " << vertex << " of mesh " << mesh << " is not finite after the node "
        << "transform and the scale " << options.scale << " (" << describe(v) << ")";
      throw LoadError(path, s.str());
    }
  }
  xyz.insert(xyz.end(), c, c + 3);
}

// ASCII OFF with vertices and no faces (a point cloud), which assimp's OFF
// reader rejects ("There are no valid faces"): the first three numbers of each
// vertex line. Returns false when the file is not such an OFF.
bool read_off_points(const std::string& path, const LoadOptions& options, LoadedPoints& out,
                     std::vector<double>& xyz) {
  std::ifstream in(path);
  std::string line;
  std::size_t lineno = 0;
  const auto next_line = [&]() -> bool {
    while (std::getline(in, line)) {
      ++lineno;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  };
  if (!next_line()) return false;
  std::istringstream ks(line);
  std::string keyword;
  ks >> keyword;
  // OFF, COFF, NOFF, CNOFF, STOFF...: 3-D vertices only ("4OFF" / "nOFF" are not).
  if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0 ||
      keyword.find_first_of("4n") != std::string::npos) {
    return false;
  }
  std::vector<std::string> tokens;
  for (std::string t; ks >> t;) tokens.push_back(t);
  if (!tokens.empty() && tokens.front() == "BINARY") return false;
  long long nv = -1, nf = -1;
  std::istringstream cs(tokens.size() >= 2 ? tokens[0] + " " + tokens[1] : std::string());
  if (!(cs >> nv >> nf)) {  // the counts are usually on the next line
    if (!next_line()) return false;
    std::istringstream ls(line);
    if (!(ls >> nv >> nf)) return false;
  }
  if (nf != 0 || nv <= 0) return false;
  xyz.reserve(3 * static_cast<std::size_t>(nv));
  for (long long v = 0; v < nv; ++v) {
    double c[3] = {0, 0, 0};
    const std::string vertex = "OFF point cloud: vertex " + std::to_string(v) + " of " + std::to_string(nv);
    if (!next_line()) throw LoadError(path, vertex + " is missing (the file ends at line " + std::to_string(lineno) + ")");
    std::istringstream ls(line);
    std::string tok;
    for (int k = 0; k < 3; ++k) {
      if (!(ls >> tok)) {
        throw LoadError(path, vertex + " (line " + std::to_string(lineno) + ") has " + std::to_string(k) +
                                  " numbers (x y z needed)");
      }
      // strtod, not >>: it reads nan, inf and 1e400 (as inf), which the finiteness check below
      // names; hexadecimal is refused, as by the point-cloud readers (io/decimal.hpp).
      if (!parse_decimal(tok, &c[k])) {
        throw LoadError(path, vertex + " (line " + std::to_string(lineno) + "): '" + shown_token(tok) +
                                  "' is not a number");
      }
    }
    add_point(path, options, c[0], c[1], c[2], static_cast<std::size_t>(v), 0, xyz);
  }
  if (next_line()) {  // points the header does not count would be lost without a word
    throw LoadError(path, "OFF point cloud: the header declares " + std::to_string(nv) +
                              " vertices and no faces, but more data follows them (line " + std::to_string(lineno) +
                              ")");
  }
  out.format = "OFF point cloud (own reader: assimp needs faces)";
  out.meshes = 1;
  out.faces = 0;
  out.point_cloud = true;
  out.raw_vertices = static_cast<std::size_t>(nv);
  return true;
}

}  // namespace

namespace {

// Appends the faces of `mesh` (fans of its polygons) as 9 coordinates per
// triangle, transformed and scaled; faces with an index out of range are skipped.
void add_triangles(const aiMesh& mesh, const aiMatrix4x4& transform, double scale,
                   std::vector<double>& tri) {
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices < 3 || face.mIndices == nullptr) continue;
    bool in_range = true;
    for (unsigned k = 0; k < face.mNumIndices; ++k) in_range = in_range && face.mIndices[k] < mesh.mNumVertices;
    if (!in_range) continue;
    const auto corner = [&](unsigned k) {
      const aiVector3D q = transform * mesh.mVertices[face.mIndices[k]];
      tri.push_back(static_cast<double>(q.x) * scale);
      tri.push_back(static_cast<double>(q.y) * scale);
      tri.push_back(static_cast<double>(q.z) * scale);
    };
    for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
      corner(0);
      corner(k);
      corner(k + 1);
    }
  }
}

// Throws for the first vertex of the scene with a non-finite coordinate, as the
// file has it (before any node transform or post-processing).
void check_finite(const std::string& path, const aiScene& scene) {  // and the face indices
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* mesh = scene.mMeshes[m];
    if (mesh == nullptr || mesh->mVertices == nullptr) continue;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        std::ostringstream s;
        s << "non-finite coordinate at vertex " << v << " of mesh " << m << ": ("
          << static_cast<double>(p.x) << ", " << static_cast<double>(p.y) << ", "
          << static_cast<double>(p.z) << ")";
        if (sizeof(ai_real) == sizeof(float) &&
            (std::isinf(p.x) || std::isinf(p.y) || std::isinf(p.z))) {
          // A finite number in the file can be the cause: this assimp stores
          // coordinates as 32-bit floats and scales by powers of ten in
          // float, so 1e39 and 0.001e40 both read as inf.
          s << "; assimp reads coordinates as 32-bit floats, so a value beyond +-3.4e38, or one "
               "written with an exponent above 38 (such as 0.001e40), reads as infinite";
        }
        throw LoadError(path, s.str());
      }
    }
    // Faces that index past the vertices (a damaged PLY or a negative index
    // read as unsigned): assimp's own post-processing would read out of bounds.
    for (unsigned f = 0; f < mesh->mNumFaces && mesh->mFaces != nullptr; ++f) {
      const aiFace& face = mesh->mFaces[f];
      for (unsigned k = 0; k < face.mNumIndices && face.mIndices != nullptr; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) {
          std::ostringstream s;
          s << "face " << f << " of mesh " << m << " refers to vertex " << face.mIndices[k]
            << " (as unsigned: a negative index shows as a large one), but the mesh has "
            << mesh->mNumVertices << " vertices";
          throw LoadError(path, s.str());
        }
      }
    }
  }
}

}  // namespace

namespace {

// Files a model refers to (an OBJ's mtllib, a glTF's buffers) are opened by
// assimp itself: only regular files, so a FIFO or a device named there cannot
// hang or flood the loader (the main file is checked by check_readable()).
class RegularFilesOnly : public Assimp::DefaultIOSystem {
 public:
  static bool regular(const char* file) {
    struct stat st {};
    return file != nullptr && ::stat(file, &st) == 0 && S_ISREG(st.st_mode);
  }
  bool Exists(const char* file) const override { return regular(file); }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    FileId id;
    if (file == nullptr || !file_id(file, &id)) return nullptr;
    Assimp::IOStream* s = Assimp::DefaultIOSystem::Open(file, mode);
    if (s != nullptr) opened_files().emplace(id, ImporterOpen{model, file});
    return s;
  }
  /// By file_id() (io/same_file.hpp), so a lookup is one stat whatever the
  /// number of files a batch has opened.
  static std::map<FileId, ImporterOpen>& opened_files() {
    static std::map<FileId, ImporterOpen> files;  // the first model that opened each file
    return files;
  }
  std::string model;  ///< the file being loaded
};

}  // namespace

const ImporterOpen* importer_opened(const std::string& path) {
  FileId id;
  if (!file_id(path, &id)) return nullptr;
  const auto& files = RegularFilesOnly::opened_files();
  const auto it = files.find(id);
  return it == files.end() ? nullptr : &it->second;
}

// What is wrong with one index field of an OBJ vertex reference ("12", "-3"),
// or "" when nothing is. assimp reads a '+' sign or a leading 0 ("+1", "01")
// as something else without a word, and refuses 0, "-0", words, decimals and
// exponents ("Invalid face index", naming no line).
std::string obj_index_problem(const std::string& field, std::int64_t* index) {
  const std::size_t first = !field.empty() && field[0] == '-' ? 1 : 0;
  if (field.size() == first) return "is not an index (a whole number, as 'f 1 2 3' or 'f 1/1/1 ...')";
  std::uint64_t v = 0;
  for (std::size_t i = first; i < field.size(); ++i) {
    if (field[i] < '0' || field[i] > '9') {
      return field[0] == '+' ? "has a '+' sign, which assimp misreads (write the index without it)"
                             : "is not an index (a whole number, as 'f 1 2 3' or 'f 1/1/1 ...')";
    }
    if (v <= (std::uint64_t{1} << 60)) v = v * 10 + static_cast<std::uint64_t>(field[i] - '0');
  }
  if (v == 0) return ": OBJ indices count from 1 (or back from -1); 0 names none";
  if (field[first] == '0') return "has a leading 0, which assimp misreads (write it without)";
  const auto capped = static_cast<std::int64_t>(std::min<std::uint64_t>(v, std::uint64_t{1} << 61));
  *index = first == 1 ? -capped : capped;
  return "";
}

// An OBJ face statement needs at least three vertex references; assimp skips
// an empty or short 'f' line silently, which would hide a damaged file (such
// as assimp-testmodels' invalid/malformed2.obj). Each reference of an 'f', 'l'
// or 'p' statement is v, v/vt, v//vn or v/vt/vn, each index a whole number:
// 1..V counts from the file's first vertex, -1..-k back from the last one read
// so far. assimp refuses anything else (a comment after the references among
// them) with "Invalid face index" or "vertex index out of range", naming no
// line, or misreads it ("01", "+1", a fourth index; a '/' after the third is
// read as nothing). Positive indices may
// point forward (assimp resolves them once the file is read), so they are
// checked against the file's vertex count at its end. A line ending in '\'
// goes on on the next one, joined with nothing between, as assimp reads it.
// assimp takes a statement's keyword from the line's first byte and skips an
// indented one silently, so an indented v, f, l or p is refused.
// Throws LoadError naming the line.
void check_obj_faces(const std::string& path) {
  if (lower_extension(path) != ".obj") return;
  // Lines end at LF, CRLF or a lone CR (old Mac files), as assimp reads them.
  const std::string text = file_bytes(path);
  std::size_t pos = 0;
  const auto next_line = [&text, &pos](std::string& l) {
    if (pos >= text.size()) return false;
    const std::size_t e = std::min(text.find_first_of("\r\n", pos), text.size());
    l.assign(text, pos, e - pos);
    pos = e + (e + 1 < text.size() && text[e] == '\r' && text[e + 1] == '\n' ? 2 : 1);
    return true;
  };
  std::string line, more;
  std::size_t lineno = 0;
  std::int64_t vertices = 0;      // 'v' statements so far
  std::int64_t max_index = 0;     // the largest positive vertex reference
  std::size_t max_index_line = 0;
  std::string max_index_word, max_index_statement;
  const auto continued = [](std::string& l) {
    if (l.empty() || l.back() != '\\') return false;
    l.pop_back();
    return true;
  };
  while (next_line(line)) {
    ++lineno;
    const std::size_t statement_line = lineno;
    while (continued(line) && next_line(more)) {
      ++lineno;
      line += more;  // as assimp joins them: "f 1 2 1\" + "0" is "f 1 2 10"
    }
    std::istringstream ls(line);
    std::string tok;
    if (!(ls >> tok)) continue;
    const std::string at = "line " + std::to_string(statement_line) + ": ";
    if (line[0] == ' ' || line[0] == '\t') {
      // assimp reads a statement's keyword from the line's first byte only.
      // A skipped vt or vn changes nothing this tool reads.
      if (tok == "f" || tok == "v" || tok == "l" || tok == "p") {
        throw LoadError(path, at + "an indented '" + tok + "' statement, which assimp skips without a word " +
                                  "(remove the spaces before it)");
      }
      continue;
    }
    if (tok != "f" && tok != "v" && tok != "l" && tok != "p") continue;
    const std::string statement = tok;
    if (tok == "v") {
      ++vertices;
      // assimp reads a word as 0 and later calls the file's faces out of range,
      // naming no line. It reads a number's leading part (3.1+e2 is 3.1, as in
      // assimp-testmodels' number_formats.obj): only a value with no number at
      // its start is refused.
      std::size_t k = 0;
      while (ls >> tok) {
        if (tok[0] == '#') break;  // a comment after the values
        ++k;
        char* end = nullptr;
        std::strtod(tok.c_str(), &end);
        if (end == tok.c_str()) {
          throw LoadError(path, at + "vertex 'v' value " + std::to_string(k) + " '" + shown_token(tok) +
                                    "' is not a number");
        }
      }
      if (k < 3) {
        throw LoadError(path, at + "vertex 'v' with " + std::to_string(k) + " values (x y z needed)");
      }
      continue;
    }
    std::size_t refs = 0;
    while (ls >> tok) {
      ++refs;
      const std::string where =
          at + "'" + statement + "' vertex reference " + std::to_string(refs) + " '" + shown_token(tok) + "'";
      if (tok[0] == '#') {
        throw LoadError(path, where + " starts a comment after the references, which assimp reads as an index "
                                      "(put the comment on a line of its own)");
      }
      std::int64_t index = 0;
      std::size_t from = 0;
      for (int field = 0; field < 3 && from <= tok.size(); ++field) {
        const std::size_t slash = std::min(tok.find('/', from), tok.size());
        const std::string part = tok.substr(from, slash - from);
        from = slash + 1;
        if (field > 0 && part.empty()) continue;  // v//vn, v/
        if (part.empty()) {  // "/1": assimp drops it or joins it to the reference before
          throw LoadError(path, where + " has no vertex index before its '/'");
        }
        std::int64_t value = 0;
        const std::string problem = obj_index_problem(part, &value);
        if (!problem.empty()) {
          static const char* const kField[3] = {"", " (its texture index)", " (its normal index)"};
          throw LoadError(path, where + kField[field] + (problem[0] == ':' ? "" : " ") + problem);
        }
        if (field == 0) index = value;
      }
      if (from < tok.size()) {  // "1/1/1/" reads as "1/1/1"
        throw LoadError(path, where + " has more than three '/'-separated indices (v, v/vt, v//vn or v/vt/vn)");
      }
      if (index < 0 && -index > vertices) {
        throw LoadError(path, where + " counts back past the first vertex: only " + std::to_string(vertices) +
                                  " vertices come before this line");
      }
      if (index > max_index) {
        max_index = index;
        max_index_line = statement_line;
        max_index_word = tok;
        max_index_statement = statement;
      }
    }
    if (statement == "f" && refs < 3) {
      throw LoadError(path, at + "face statement 'f' with " + std::to_string(refs) +
                                " vertex indices (a face needs at least 3)");
    }
  }
  if (max_index > vertices) {
    throw LoadError(path, "line " + std::to_string(max_index_line) + ": '" + max_index_statement +
                              "' vertex reference '" + shown_token(max_index_word) +
                              "' is past the file's last vertex (it has " + std::to_string(vertices) + ")");
  }
}

LoadedPoints load_points(const std::string& path, const LoadOptions& options) {
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    std::ostringstream s;
    s << "scale must be positive and finite, got " << options.scale;
    throw std::invalid_argument(s.str());
  }
  check_readable(path);
  check_obj_faces(path);

  LoadedPoints out;
  out.path = path;
  std::vector<double> xyz;

  Assimp::Importer importer;
  auto* io = new RegularFilesOnly;
  io->model = path;
  importer.SetIOHandler(io);  // the importer owns it
  const aiScene* scene = nullptr;
  try {
    // No triangulation or validation step: meshes of points or lines are kept
    // as they are, so point clouds load like meshes. The vertices are checked
    // for non-finite coordinates before aiProcess_JoinIdenticalVertices runs:
    // that step merges a NaN vertex into a finite one (it compares squared
    // distances with an epsilon, and every comparison with NaN is false), so a
    // NaN in an ASCII PLY would otherwise vanish silently.
    scene = importer.ReadFile(path, 0);
    if (scene != nullptr) {
      check_finite(path, *scene);
      scene = importer.ApplyPostProcessing(aiProcess_JoinIdenticalVertices);
    }
  } catch (const LoadError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw LoadError(path, "assimp ran out of memory reading it (corrupt header?)");
  } catch (const std::exception& e) {
    throw LoadError(path, std::string("assimp failed: ") + e.what());
  }

  bool file_normals = false;     // the file's vertex normals are read into nrm
  std::vector<double> nrm;
  std::size_t bad_normals = 0;  // of them, zero or not finite after the transform
  if (scene == nullptr) {
    std::string err = importer.GetErrorString();
    if (err.empty()) err = "unknown error";
    if (err.find("OFF: There are no valid faces") == std::string::npos ||
        !read_off_points(path, options, out, xyz)) {
      throw LoadError(path, "assimp could not read it: " + err);
    }
  } else {
    out.meshes = scene->mNumMeshes;
    const int fmt = importer.GetPropertyInteger("importerIndex", -1);
    const aiImporterDesc* desc =
        fmt >= 0 ? importer.GetImporterInfo(static_cast<std::size_t>(fmt)) : nullptr;
    if (desc != nullptr && desc->mName != nullptr) out.format = desc->mName;

    bool any_polygon = false;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      const aiMesh* mesh = scene->mMeshes[i];
      if (mesh == nullptr) continue;
      out.faces += mesh->mNumFaces;
      if ((mesh->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON)) != 0) {
        any_polygon = true;
      }
    }
    out.point_cloud = !any_polygon;
    const std::vector<Instance> inst = instances(*scene);
    std::size_t total = 0;
    for (const Instance& in : inst) {
      const aiMesh* mesh = scene->mMeshes[in.mesh];
      if (mesh != nullptr && mesh->mVertices != nullptr) total += mesh->mNumVertices;
    }
    out.raw_vertices = total;
    if (total == 0) {
      throw LoadError(path, scene->mNumMeshes == 0 ? "no vertices (the file holds no mesh)"
                                                   : "no vertices (every mesh is empty)");
    }
    xyz.reserve(3 * total);
    // The file's vertex normals, from the formats where they are the author's
    // (OBJ vn, PLY nx ny nz, glTF NORMAL), when every mesh has them. STL's
    // facet normals are left out: they repeat the winding, and exporters often
    // write zeros there.
    const std::string ext = lower_extension(path);
    std::vector<bool> seen(scene->mNumMeshes, false);
    std::size_t with = 0, without = 0;  // distinct meshes with and without normals
    std::size_t singular = 0;           // instances whose node transform has no inverse
    for (const Instance& in : inst) {
      const aiMesh* mesh = scene->mMeshes[in.mesh];
      if (mesh == nullptr || mesh->mVertices == nullptr) continue;
      const double det = static_cast<double>(aiMatrix3x3(in.transform).Determinant());
      if (!(std::abs(det) > 0) || !std::isfinite(det)) ++singular;
      if (seen[in.mesh]) continue;
      seen[in.mesh] = true;
      ++(mesh->HasNormals() ? with : without);
    }
    file_normals = (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") && with > 0;
    if (file_normals && without > 0) {
      out.notes.push_back(count_text(without, "mesh of the file has", "meshes of the file have") +
                          " no normals: the file's normals are not used");
      file_normals = false;
    } else if (file_normals && singular > 0) {
      out.notes.push_back(count_text(singular, "instance of a mesh is", "instances of meshes are") +
                          " placed by a singular node transform (a scale of 0), which normals cannot follow: "
                          "the file's normals are not used");
      file_normals = false;
    }
    if (file_normals) nrm.reserve(3 * total);
    for (const Instance& in : inst) {
      const aiMesh* mesh = scene->mMeshes[in.mesh];
      if (mesh == nullptr || mesh->mVertices == nullptr) continue;
      // Normals transform by the inverse transpose (a mirror or an uneven
      // scale keeps them perpendicular to the faces).
      aiMatrix3x3 to_world(in.transform);
      to_world.Inverse().Transpose();
      for (unsigned v = 0; file_normals && v < mesh->mNumVertices; ++v) {
        const aiVector3D q = to_world * mesh->mNormals[v];
        const double n[3] = {static_cast<double>(q.x), static_cast<double>(q.y), static_cast<double>(q.z)};
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        const bool good = std::isfinite(len) && len > 1e-12;
        if (!good) ++bad_normals;
        for (const double c : n) nrm.push_back(good ? c / len : 0.0);
      }
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& p = mesh->mVertices[v];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
          // Report the coordinate as the file has it, before any transform.
          add_point(path, options, static_cast<double>(p.x), static_cast<double>(p.y),
                    static_cast<double>(p.z), v, in.mesh, xyz);
        }
        const aiVector3D q = in.transform * p;
        add_point(path, options, static_cast<double>(q.x), static_cast<double>(q.y),
                  static_cast<double>(q.z), v, in.mesh, xyz);
      }
      if (options.triangles) add_triangles(*mesh, in.transform, options.scale, out.triangles);
    }
    importer.FreeScene();
  }

  if (xyz.empty()) throw LoadError(path, "no vertices");
  if (file_normals && bad_normals > 0) {
    out.notes.push_back(count_text(bad_normals, "vertex has", "vertices have") +
                        " a zero or non-finite normal in the file: the file's normals are not used");
    file_normals = false;
  }
  if (file_normals) {
    // Vertices at one position (a flat-shaded corner, a seam) take the mean of their normals.
    out.count = deduplicate(xyz, &nrm, true);
    out.normals = std::move(nrm);
  } else {
    out.count = deduplicate(xyz);
  }
  out.xyz = std::move(xyz);
  if (options.max_points != 0 && out.count > options.max_points) {
    throw LoadError(path, with_thousands(out.count) +
                              " distinct points exceed the planner's capacity of " +
                              with_thousands(options.max_points) + " points (" +
                              options.capacity_name + ")");
  }
  return out;
}

}  // namespace hostio
}  // namespace slicegrasp
