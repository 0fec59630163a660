// host_tools/report.cpp — see report.hpp.
#include "report.hpp"

#include <cstdio>
#include <stdexcept>

#include "io/csv.hpp"

namespace slicegrasp {
namespace hostio {
namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

}  // namespace

double per_found_s(const ReportRow& r) {
  return r.found > 0 ? r.plan_s / static_cast<double>(r.found) : -1.0;
}

void write_markdown(std::ostream& o, const std::vector<ReportRow>& rows) {
  o << "| object | points | class | tested grasps | found grasps | total time (ms) | time per found grasp (us) |\n";
  o << "|---|---:|---|---:|---:|---:|---:|\n";
  for (const ReportRow& r : rows) {
    if (!r.ok) {
      o << "| " << md_cell(r.file) << " | | | | | | error: " << md_cell(r.error) << " |\n";
      continue;
    }
    const double pf = per_found_s(r);
    o << "| " << md_cell(r.file) << " | " << r.points << " | " << r.cls << " | " << r.tested << " | "
      << r.found << " | " << fmt("%.1f", r.plan_s * 1e3) << " | "
      << (pf < 0 ? std::string("n/a") : fmt("%.1f", pf * 1e6)) << " |\n";
  }
}

void write_csv(std::ostream& o, const std::vector<ReportRow>& rows) {
  o << "file,ok,points,class,tested,found,total_ms,per_found_us,load_ms,error\n";
  for (const ReportRow& r : rows) {
    const double pf = per_found_s(r);
    o << csv_field(r.file) << "," << (r.ok ? 1 : 0) << ",";
    if (r.ok) {
      o << r.points << "," << csv_field(r.cls) << "," << r.tested << "," << r.found << ","
        << fmt("%.3f", r.plan_s * 1e3) << "," << (pf < 0 ? std::string() : fmt("%.3f", pf * 1e6))
        << "," << fmt("%.3f", r.load_s * 1e3) << ",";
    } else {
      o << ",,,,,,,";
    }
    o << csv_field(r.error) << "\n";
  }
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const auto bad = [&]() {
    return std::invalid_argument("--shard: expected I/N with 1 <= I <= N, N <= 1000000, got '" + text + "'");
  };
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) throw bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  for (const std::string* s : {&a, &b}) {
    if (s->size() > 7) throw bad();
    for (char c : *s) {
      if (c < '0' || c > '9') throw bad();
    }
  }
  Shard s;
  s.index = std::stoul(a);
  s.count = std::stoul(b);
  if (s.count < 1 || s.count > 1000000 || s.index < 1 || s.index > s.count) throw bad();
  return s;
}

std::vector<std::string> select_shard(const std::vector<std::string>& files, const Shard& s) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < files.size(); ++k) {
    if (k % s.count + 1 == s.index) out.push_back(files[k]);
  }
  return out;
}

void progress(std::ostream& o, bool enabled, std::size_t done, std::size_t total,
              const std::string& name) {
  if (!enabled || total == 0) return;
  const std::size_t width = 30;
  const std::size_t fill = done * width / total;
  std::string bar(fill, '=');
  if (fill < width) bar += '>';
  bar.resize(width, ' ');
  std::string shown = name.size() > 40 ? "..." + name.substr(name.size() - 37) : name;
  o << "\r[" << bar << "] " << done << "/" << total << " " << shown << "\033[K";
  if (done == total) o << "\n";
  o.flush();
}

}  // namespace hostio
}  // namespace slicegrasp
