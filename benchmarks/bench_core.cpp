// bench_core.cpp — slicegrasp_bench: timing tables for the core.
//
// Prints a markdown report on stdout (progress goes to stderr): the machine,
// one table with every measured operation next to a baseline measured in the
// same run (a plain linear scan, std::sort, or the same core code on an octree
// collapsed to a single leaf), the targets, and detail tables.
//
// Harness: each measurement warms up for min_time/10, then runs `runs` times;
// a run repeats the operation (in doubling batches, so the clock is read
// rarely) until it has taken >= min_time or max_reps repetitions; the
// reported time per operation is the median over the runs.
//
// All point clouds come from fixed seeds (std::mt19937 with our own uniform
// mapping), so every run of every build measures the same points.
//
// Usage: slicegrasp_bench [--quick] [--runs N] [--min-time SECONDS]
//                         [--only build|slab|knn|normals|contacts|complete] [--help]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <Eigen/Geometry>

#include "slicegrasp/complete.hpp"
#include "slicegrasp/gripper.hpp"
#include "slicegrasp/normals.hpp"
#include "slicegrasp/octree.hpp"
#include "slicegrasp/pca.hpp"
#include "slicegrasp/pool.hpp"
#include "slicegrasp/slicing.hpp"

#ifndef SLICEGRASP_BENCH_BUILD_TYPE
#define SLICEGRASP_BENCH_BUILD_TYPE "unknown"
#endif
#ifndef SLICEGRASP_BENCH_CXX_FLAGS
#define SLICEGRASP_BENCH_CXX_FLAGS "unknown"
#endif

namespace {

namespace sg = slicegrasp;
using sg::PointIndex;
using sg::Real;
using sg::Status;
using sg::Vec3;
using Clock = std::chrono::steady_clock;

constexpr Real kMm = Real(0.001);

// ---------------------------------------------------------------------------
// Harness

struct Config {
  int runs = 5;
  double min_time = 0.2;  // s per run
  std::size_t max_reps = 1000000;
  bool quick = false;
  std::string only;  // empty: every section

  bool section(const char* name) const { return only.empty() || only == name; }
};

// Makes the optimiser assume `v` is read (and memory written) here.
template <typename T>
inline void keep(const T& v) noexcept {
  __asm__ __volatile__("" : : "r"(&v) : "memory");
}

double secs(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct Timing {
  double median = 0;  // s per operation
  double lo = 0;      // fastest run
  double hi = 0;      // slowest run
  std::size_t reps = 0;
  double on_cpu = 1;  // thread CPU time / wall time over the runs (< 1: descheduled)
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <typename F>
Timing measure(const Config& cfg, F&& op) {
  {
    const auto t0 = Clock::now();
    do {
      op();
    } while (secs(Clock::now() - t0) < cfg.min_time * 0.1);
  }
  std::vector<double> per;
  Timing t;
  const double cpu0 = thread_cpu_seconds();
  const auto wall0 = Clock::now();
  for (int r = 0; r < cfg.runs; ++r) {
    std::size_t reps = 0;
    std::size_t batch = 1;
    double el = 0;
    const auto t0 = Clock::now();
    for (;;) {
      for (std::size_t b = 0; b < batch; ++b) op();
      reps += batch;
      el = secs(Clock::now() - t0);
      if (el >= cfg.min_time || reps >= cfg.max_reps) break;
      if (el < cfg.min_time / 16) batch *= 2;
    }
    per.push_back(el / static_cast<double>(reps));
    t.reps += reps;
  }
  const double wall = secs(Clock::now() - wall0);
  t.on_cpu = wall > 0 ? std::min(1.0, (thread_cpu_seconds() - cpu0) / wall) : 1.0;
  std::sort(per.begin(), per.end());
  const std::size_t m = per.size();
  t.median = (m % 2 == 1) ? per[m / 2] : 0.5 * (per[m / 2 - 1] + per[m / 2]);
  t.lo = per.front();
  t.hi = per.back();
  return t;
}

void check(Status s, const char* what) {
  if (!sg::ok(s)) {
    std::fprintf(stderr, "slicegrasp_bench: %s failed: %s\n", what, sg::to_string(s));
    std::exit(1);
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string fmt_time(double s) {
  if (s < 1e-6) return fmt("%.0f ns", s * 1e9);
  if (s < 1e-5) return fmt("%.2f us", s * 1e6);
  if (s < 1e-3) return fmt("%.1f us", s * 1e6);
  if (s < 1e-2) return fmt("%.3f ms", s * 1e3);
  if (s < 1.0) return fmt("%.1f ms", s * 1e3);
  return fmt("%.2f s", s);
}

std::string fmt_count(std::size_t n) {
  if (n >= 1000000 && n % 1000000 == 0) return std::to_string(n / 1000000) + "M";
  if (n >= 1000 && n % 1000 == 0) return std::to_string(n / 1000) + "k";
  return std::to_string(n);
}

// ---------------------------------------------------------------------------
// Deterministic point clouds (metres)

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : g_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double u01() {
    const std::uint64_t a = static_cast<std::uint64_t>(g_()) >> 5;
    const std::uint64_t b = static_cast<std::uint64_t>(g_()) >> 6;
    return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) *
           (1.0 / 9007199254740992.0);
  }
  Real uniform(double lo, double hi) { return static_cast<Real>(lo + (hi - lo) * u01()); }
  std::size_t index(std::size_t n) {
    const auto i = static_cast<std::size_t>(u01() * static_cast<double>(n));
    return i < n ? i : n - 1;
  }

 private:
  std::mt19937 g_;
};

constexpr double kPi = 3.14159265358979323846;

struct Cloud {
  std::string name;
  std::vector<Real> xyz;
  std::vector<Real> nrm;
  std::size_t n = 0;

  void reserve(std::size_t count, bool normals) {
    xyz.reserve(3 * count);
    if (normals) nrm.reserve(3 * count);
  }
  void push(const Vec3& p, const Vec3& nn, bool normals) {
    xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    if (normals) nrm.insert(nrm.end(), {nn.x(), nn.y(), nn.z()});
    ++n;
  }
  sg::PointSet view(bool normals) const {
    sg::PointSet ps;
    ps.xyz = xyz.data();
    ps.normals = (normals && !nrm.empty()) ? nrm.data() : nullptr;
    ps.count = n;
    ps.stride = 3;
    return ps;
  }
};

Cloud sphere_surface(std::size_t count, double radius, std::uint32_t seed, bool normals) {
  Cloud c;
  c.name = "sphere r=" + fmt("%.0f", radius * 1e3) + " mm";
  c.reserve(count, normals);
  Rng rng(seed);
  for (std::size_t i = 0; i < count; ++i) {
    const double z = 2.0 * rng.u01() - 1.0;
    const double a = 2.0 * kPi * rng.u01();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 u(static_cast<Real>(s * std::cos(a)), static_cast<Real>(s * std::sin(a)),
                 static_cast<Real>(z));
    c.push(u * static_cast<Real>(radius), u, normals);
  }
  return c;
}

// Box surface of full extents ex * ey * ez centred on the origin, area-weighted;
// with `one_view`, only the three faces of positive normal (those a viewpoint
// beyond the +x, +y, +z corner sees).
Cloud box_surface(std::size_t count, double ex, double ey, double ez, std::uint32_t seed,
                  bool normals, bool one_view = false) {
  Cloud c;
  c.name = "box " + fmt("%.0f", ex * 1e3) + "x" + fmt("%.0f", ey * 1e3) + "x" +
           fmt("%.0f", ez * 1e3) + " mm";
  c.reserve(count, normals);
  Rng rng(seed);
  const double ax = ey * ez, ay = ex * ez, az = ex * ey;  // area of one face per axis
  const double total = ax + ay + az;
  const double h[3] = {ex / 2, ey / 2, ez / 2};
  for (std::size_t i = 0; i < count; ++i) {
    const double f = rng.u01() * total;
    const int axis = f < ax ? 0 : (f < ax + ay ? 1 : 2);
    const double sign = one_view || rng.u01() >= 0.5 ? 1.0 : -1.0;
    double p[3];
    for (int k = 0; k < 3; ++k) p[k] = -h[k] + 2.0 * h[k] * rng.u01();
    p[axis] = sign * h[axis];
    Vec3 nn = Vec3::Zero();
    nn(axis) = static_cast<Real>(sign);
    c.push(Vec3(static_cast<Real>(p[0]), static_cast<Real>(p[1]), static_cast<Real>(p[2])), nn,
           normals);
  }
  return c;
}

// Closed cylinder (side and both caps, area-weighted), axis along x.
Cloud cylinder_surface(std::size_t count, double radius, double length, std::uint32_t seed,
                       bool normals) {
  Cloud c;
  c.name = "cylinder r=" + fmt("%.0f", radius * 1e3) + " mm, L=" + fmt("%.0f", length * 1e3) +
           " mm";
  c.reserve(count, normals);
  Rng rng(seed);
  const double side = 2.0 * kPi * radius * length;
  const double cap = kPi * radius * radius;
  for (std::size_t i = 0; i < count; ++i) {
    const double f = rng.u01() * (side + 2.0 * cap);
    const double a = 2.0 * kPi * rng.u01();
    const double ca = std::cos(a), sa = std::sin(a);
    if (f < side) {
      const double x = length * (rng.u01() - 0.5);
      c.push(Vec3(static_cast<Real>(x), static_cast<Real>(radius * ca),
                  static_cast<Real>(radius * sa)),
             Vec3(0, static_cast<Real>(ca), static_cast<Real>(sa)), normals);
    } else {
      const double sign = f < side + cap ? -1.0 : 1.0;
      const double rho = radius * std::sqrt(rng.u01());
      c.push(Vec3(static_cast<Real>(sign * length / 2), static_cast<Real>(rho * ca),
                  static_cast<Real>(rho * sa)),
             Vec3(static_cast<Real>(sign), 0, 0), normals);
    }
  }
  return c;
}

// ---------------------------------------------------------------------------
// Static storage (the core never allocates; neither do its big buffers here)

sg::Octree<16384, 8192> g_tree_10k;
sg::Octree<131072, 65536> g_tree_100k;
sg::Octree<(1u << 20), (1u << 20) / 2> g_tree_1m;
// One leaf holding every point: the same core code without a spatial index.
sg::Octree<16384, 1> g_flat_10k;
std::array<PointIndex, (1u << 20) + 1> g_idx;
std::array<PointIndex, (1u << 20) + 1> g_idx_base;
std::array<std::uint64_t, (1u << 20)> g_keys;
std::array<sg::GraspCandidate, 4096> g_pool;
std::array<sg::GraspContacts, 4096> g_results;
std::array<sg::GraspContacts, 4096> g_results_base;

sg::OctreeBase& tree_for(std::size_t n) {
  if (n <= g_tree_10k.capacity_points()) return g_tree_10k;
  if (n <= g_tree_100k.capacity_points()) return g_tree_100k;
  return g_tree_1m;
}

// ---------------------------------------------------------------------------
// Baselines, written plainly

// Morton order without a tree: bounding cube, 10-bit-per-axis codes, std::sort.
std::uint32_t spread3(std::uint32_t v) {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

std::uint32_t quant(Real v, Real lo, Real scale) {
  const Real q = (v - lo) * scale;
  if (!(q > Real(0))) return 0;
  if (q >= Real(1023)) return 1023;
  return static_cast<std::uint32_t>(q);
}

void morton_sort(const Real* xyz, std::size_t n, std::uint64_t* keys) {
  Real lo[3] = {xyz[0], xyz[1], xyz[2]};
  Real hi[3] = {xyz[0], xyz[1], xyz[2]};
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], xyz[3 * i + static_cast<std::size_t>(k)]);
      hi[k] = std::max(hi[k], xyz[3 * i + static_cast<std::size_t>(k)]);
    }
  }
  const Real edge = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
  const Real scale = edge > Real(0) ? Real(1024) / edge : Real(0);
  for (std::size_t i = 0; i < n; ++i) {
    const Real* p = xyz + 3 * i;
    const std::uint32_t code = spread3(quant(p[0], lo[0], scale)) |
                               (spread3(quant(p[1], lo[1], scale)) << 1) |
                               (spread3(quant(p[2], lo[2], scale)) << 2);
    keys[i] = (static_cast<std::uint64_t>(code) << 32) | static_cast<std::uint64_t>(i);
  }
  std::sort(keys, keys + n);
}

// Indices of the points inside the slab (and the box, when given). Two plain
// forms; the benchmark reports the faster one as the baseline.
std::size_t scan_branchless(const Real* xyz, std::size_t n, const sg::Slab& s,
                            const sg::Aabb* box, PointIndex* out) {
  const Real nx = s.normal.x(), ny = s.normal.y(), nz = s.normal.z();
  const Real off = s.offset, h = s.half_thickness;
  std::size_t k = 0;
  if (box == nullptr) {
    for (std::size_t i = 0; i < n; ++i) {
      const Real* p = xyz + 3 * i;
      const Real d = nx * p[0] + ny * p[1] + nz * p[2] - off;
      out[k] = static_cast<PointIndex>(i);
      k += static_cast<std::size_t>(std::abs(d) <= h);
    }
    return k;
  }
  const Real lx = box->lo.x(), ly = box->lo.y(), lz = box->lo.z();
  const Real hx = box->hi.x(), hy = box->hi.y(), hz = box->hi.z();
  for (std::size_t i = 0; i < n; ++i) {
    const Real* p = xyz + 3 * i;
    const Real d = nx * p[0] + ny * p[1] + nz * p[2] - off;
    const bool in = (std::abs(d) <= h) & (p[0] >= lx) & (p[0] <= hx) & (p[1] >= ly) &
                    (p[1] <= hy) & (p[2] >= lz) & (p[2] <= hz);
    out[k] = static_cast<PointIndex>(i);
    k += static_cast<std::size_t>(in);
  }
  return k;
}

std::size_t scan_branchy(const Real* xyz, std::size_t n, const sg::Slab& s, const sg::Aabb* box,
                         PointIndex* out) {
  const Real nx = s.normal.x(), ny = s.normal.y(), nz = s.normal.z();
  const Real off = s.offset, h = s.half_thickness;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Real* p = xyz + 3 * i;
    const Real d = nx * p[0] + ny * p[1] + nz * p[2] - off;
    if (std::abs(d) > h) continue;  // one branch, taken for most points
    if (box != nullptr && (p[0] < box->lo.x() || p[0] > box->hi.x() || p[1] < box->lo.y() ||
                           p[1] > box->hi.y() || p[2] < box->lo.z() || p[2] > box->hi.z())) {
      continue;
    }
    out[k++] = static_cast<PointIndex>(i);
  }
  return k;
}

// Brute-force k nearest (ties by smaller index, like the octree).
std::size_t knn_brute(const Real* xyz, std::size_t n, const Vec3& q, std::size_t k,
                      PointIndex* out, Real* d2out) {
  Real bd[sg::kMaxKnn];
  PointIndex bi[sg::kMaxKnn];
  std::size_t m = 0;
  const Real qx = q.x(), qy = q.y(), qz = q.z();
  for (std::size_t i = 0; i < n; ++i) {
    const Real* p = xyz + 3 * i;
    const Real dx = p[0] - qx, dy = p[1] - qy, dz = p[2] - qz;
    const Real d2 = dx * dx + dy * dy + dz * dz;
    if (m == k && d2 >= bd[k - 1]) continue;  // equal d2: the earlier (smaller) index wins
    std::size_t pos = m < k ? m++ : k - 1;
    while (pos > 0 && bd[pos - 1] > d2) {
      bd[pos] = bd[pos - 1];
      bi[pos] = bi[pos - 1];
      --pos;
    }
    bd[pos] = d2;
    bi[pos] = static_cast<PointIndex>(i);
  }
  for (std::size_t j = 0; j < m; ++j) {
    out[j] = bi[j];
    d2out[j] = bd[j];
  }
  return m;
}

// ---------------------------------------------------------------------------
// Report

struct Row {
  std::string what;
  std::string size;
  std::string time;
  std::string baseline;
  std::string baseline_time;
  std::string ratio;
  std::string target;
  std::string result;
  std::string reference;
  std::string on_cpu;
};

std::vector<Row> g_rows;
std::vector<std::string> g_details;  // extra markdown, printed after the main table
struct TargetResult {
  std::string name;
  bool pass;
  std::string measured;
};
std::vector<TargetResult> g_targets;
// Cross-checks of the core against the plain baselines that failed (exit 3).
int g_check_failures = 0;

std::string ratio_str(double base, double ours) { return fmt("%.1fx", base / ours); }

// Share of wall time the benchmark thread was on a CPU while measuring ours /
// the baseline; well below 100 % means other processes competed for the CPUs.
std::string cpu_str(const Timing& ours, const Timing& base) {
  return fmt("%.0f%%", 100 * ours.on_cpu) + " / " + fmt("%.0f%%", 100 * base.on_cpu);
}

// A results row: ours (t, `ours` seconds per operation) against the baseline
// (b, `base` seconds per operation), with no target or reference yet ("-").
Row timed_row(std::string what, std::size_t n, double ours, const Timing& t, std::string baseline,
              double base, const Timing& b) {
  Row r;
  r.what = std::move(what);
  r.size = fmt_count(n);
  r.time = fmt_time(ours);
  r.baseline = std::move(baseline);
  r.baseline_time = fmt_time(base);
  r.ratio = ratio_str(base, ours);
  r.target = "-";
  r.result = "-";
  r.reference = "-";
  r.on_cpu = cpu_str(t, b);
  return r;
}

void progress(const std::string& s) {
  std::fprintf(stderr, "[bench] %s\n", s.c_str());
  std::fflush(stderr);
}

std::string read_first(const char* path, const char* key) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (key == nullptr) return line;
    if (line.rfind(key, 0) == 0) {
      const auto pos = line.find(':');
      if (pos == std::string::npos) continue;
      std::string v = line.substr(pos + 1);
      const auto b = v.find_first_not_of(" \t");
      return b == std::string::npos ? std::string() : v.substr(b);
    }
  }
  return "unknown";
}

void print_machine(const Config& cfg) {
  utsname u{};
  uname(&u);
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", &tm);
  std::printf("## Machine\n\n");
  std::printf("| | |\n|---|---|\n");
  std::printf("| date | %s |\n", date);
  std::printf("| CPU | %s |\n", read_first("/proc/cpuinfo", "model name").c_str());
  std::printf("| nproc (online) | %ld |\n", sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("| kernel | %s %s %s |\n", u.sysname, u.release, u.machine);
  std::printf("| load average at start | %s |\n", read_first("/proc/loadavg", nullptr).c_str());
  std::printf("| compiler | %s |\n", __VERSION__);
  std::printf("| build type / flags | %s / `%s` |\n", SLICEGRASP_BENCH_BUILD_TYPE,
              SLICEGRASP_BENCH_CXX_FLAGS);
#ifndef NDEBUG
  std::printf("| WARNING | assertions on (NDEBUG not defined): not a Release build |\n");
#endif
  std::printf("| scalar | %s |\n", sizeof(Real) == 8 ? "double" : "float");
  std::printf("| harness | %d runs x >= %.3g s (max %zu reps), median reported%s |\n\n",
              cfg.runs, cfg.min_time, cfg.max_reps, cfg.quick ? " (--quick)" : "");
}

void print_table() {
  std::printf("## Results\n\n");
  std::printf(
      "| Operation | Points | Time / op | Baseline (same run) | Baseline time | Speed-up | "
      "Target | Result | Reference (others' numbers, not measured here) | On CPU (ours / base) |\n");
  std::printf("|---|---:|---:|---|---:|---:|---|---|---|---:|\n");
  for (const Row& r : g_rows) {
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", r.what.c_str(),
                r.size.c_str(), r.time.c_str(), r.baseline.c_str(), r.baseline_time.c_str(),
                r.ratio.c_str(), r.target.c_str(), r.result.c_str(), r.reference.c_str(),
                r.on_cpu.c_str());
  }
  std::printf("\n");
}

// ---------------------------------------------------------------------------
// Benchmarks

struct Shape {
  bool sphere;
  std::uint32_t seed;
};

Cloud make_build_cloud(const Shape& s, std::size_t n) {
  return s.sphere ? sphere_surface(n, 0.050, s.seed + static_cast<std::uint32_t>(n), false)
                  : box_surface(n, 0.120, 0.080, 0.060, s.seed + static_cast<std::uint32_t>(n),
                                false);
}

void bench_build(const Config& cfg, const Cloud& c) {
  progress("octree build: " + c.name + ", " + fmt_count(c.n));
  sg::OctreeBase& tree = tree_for(c.n);
  const sg::PointSet ps = c.view(false);
  sg::OctreeParams prm;
  prm.bucket_size = 16;
  const Timing t = measure(cfg, [&] { check(tree.build(ps, prm), "Octree::build"); });
  const Timing b = measure(cfg, [&] {
    morton_sort(c.xyz.data(), c.n, g_keys.data());
    keep(g_keys[0]);
  });
  Row r = timed_row("Octree build (bucket 16), " + c.name, c.n, t.median, t,
                    "bbox + Morton keys + std::sort (order only, no tree)", b.median, b);
  if (c.n == 100000) {
    r.target = "< 2 ms";
    const bool pass = t.median < 2e-3;
    r.result = pass ? "PASS" : "FAIL";
    g_targets.push_back({"Octree build 100k points < 2 ms (" + c.name + ")", pass, r.time});
    r.reference = "PCL octree 3.4 ms (5 mm resolution); nanoflann k-d tree 17.5 ms";
  } else if (c.n == 10000) {
    r.reference = "PCL octree 0.55 ms; nanoflann k-d tree 1.4 ms";
  }
  g_rows.push_back(r);
  const sg::OctreeStats& st = tree.stats();
  g_details.push_back("| " + c.name + " | " + fmt_count(c.n) + " | " + std::to_string(st.nodes) +
                      " | " + std::to_string(st.leaves) + " | " + std::to_string(st.max_depth) +
                      " | " + fmt("%.1f", static_cast<double>(c.n) / static_cast<double>(st.leaves)) +
                      " | " + fmt_time(t.lo) + " .. " + fmt_time(t.hi) + " |");
}

struct SlabCase {
  std::string label;
  sg::Slab slab;
  bool clipped;
  sg::Aabb clip;
};

// Sorted copies equal? (the octree returns Morton order, the scan index order)
bool same_set(const PointIndex* a, std::size_t na, const PointIndex* b, std::size_t nb) {
  if (na != nb) return false;
  std::vector<PointIndex> x(a, a + na), y(b, b + nb);
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  return x == y;
}

void bench_slab(const Config& cfg, const Cloud& c, const SlabCase& sc, bool finger_target) {
  progress("slab query: " + sc.label + ", " + c.name + ", " + fmt_count(c.n));
  sg::OctreeBase& tree = tree_for(c.n);
  check(tree.build(c.view(false)), "Octree::build");
  const sg::Aabb* clip = sc.clipped ? &sc.clip : nullptr;
  const sg::Span<PointIndex> out(g_idx.data(), g_idx.size());
  std::size_t count = 0;
  check(tree.slab_points(sc.slab, clip, out, &count), "slab_points");
  const std::size_t got = count;
  const std::size_t nb = scan_branchless(c.xyz.data(), c.n, sc.slab, clip, g_idx_base.data());
  const std::size_t nbr = scan_branchy(c.xyz.data(), c.n, sc.slab, clip, g_idx_base.data());
  const bool agree = nb == nbr && same_set(g_idx.data(), got, g_idx_base.data(), nbr);
  if (!agree) {
    std::fprintf(stderr, "slicegrasp_bench: CHECK FAILED slab_points found %zu points, scan %zu\n",
                 got, nb);
    ++g_check_failures;
  }

  const Timing t = measure(cfg, [&] {
    check(tree.slab_points(sc.slab, clip, out, &count), "slab_points");
    keep(count);
  });
  const Timing b1 = measure(cfg, [&] {
    std::size_t k = scan_branchless(c.xyz.data(), c.n, sc.slab, clip, g_idx_base.data());
    keep(k);
  });
  const Timing b2 = measure(cfg, [&] {
    std::size_t k = scan_branchy(c.xyz.data(), c.n, sc.slab, clip, g_idx_base.data());
    keep(k);
  });
  const bool branchless_wins = b1.median <= b2.median;
  const double base = branchless_wins ? b1.median : b2.median;
  Row r = timed_row("slab_points: " + sc.label + ", " + c.name + " (" + std::to_string(got) +
                        " pts out" + (agree ? "" : ", MISMATCH vs scan") + ")",
                    c.n, t.median, t,
                    std::string("linear scan, same condition (") +
                        (branchless_wins ? "branchless" : "branchy") + " form; other " +
                        fmt_time(branchless_wins ? b2.median : b1.median) + ")",
                    base, branchless_wins ? b1 : b2);
  if (finger_target) {
    r.target = ">= 5x vs scan";
    const bool pass = base / t.median >= 5.0;
    r.result = pass ? "PASS" : "FAIL";
    g_targets.push_back({"Finger-sized slab query >= 5x faster than a linear scan at 100k (" +
                             sc.label + ", " + c.name + ")",
                         pass, r.ratio + " (" + r.time + " vs " + r.baseline_time + ")"});
  }
  if (!sc.clipped && c.n == 100000 && sc.slab.half_thickness * 2 < Real(0.0051)) {
    r.reference = "linear scan writing indices of a 5 mm slab of 100k points: ~90-125 us";
  }
  g_rows.push_back(r);
}

// The finger's reach box (x across the fingers, y the slab normal, z the
// approach), rotated by R and placed with its palm-side face at `base`.
SlabCase finger_case(const std::string& label, const sg::Mat3& R, const Vec3& base) {
  SlabCase sc;
  sc.label = label;
  sc.slab.normal = R.col(1);
  sc.slab.offset = R.col(1).dot(base);
  sc.slab.half_thickness = Real(10) * kMm;
  sc.clipped = true;
  sc.clip.lo = Vec3::Constant(std::numeric_limits<Real>::max());
  sc.clip.hi = Vec3::Constant(std::numeric_limits<Real>::lowest());
  for (int k = 0; k < 8; ++k) {
    const Vec3 g((k & 1) ? Real(90) * kMm : Real(-90) * kMm,
                 (k & 2) ? Real(10) * kMm : Real(-10) * kMm, (k & 4) ? Real(110) * kMm : Real(0));
    const Vec3 p = R * g + base;
    sc.clip.lo = sc.clip.lo.cwiseMin(p);
    sc.clip.hi = sc.clip.hi.cwiseMax(p);
  }
  return sc;
}

void bench_knn(const Config& cfg, const Cloud& c) {
  progress("knn k=12: " + c.name + ", " + fmt_count(c.n));
  sg::OctreeBase& tree = tree_for(c.n);
  check(tree.build(c.view(false)), "Octree::build");
  constexpr std::size_t kK = 12;
  const std::size_t nq = 1000;
  const std::size_t nq_brute = cfg.quick ? 10 : 50;
  std::vector<Vec3> qs;
  Rng rng(4242);
  for (std::size_t i = 0; i < nq; ++i) {
    const std::size_t j = rng.index(c.n);
    qs.emplace_back(Vec3(c.xyz[3 * j], c.xyz[3 * j + 1], c.xyz[3 * j + 2]) +
                    Vec3(rng.uniform(-5e-4, 5e-4), rng.uniform(-5e-4, 5e-4),
                         rng.uniform(-5e-4, 5e-4)));
  }
  PointIndex oi[kK], bi[kK];
  Real od[kK], bd[kK];
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < nq_brute; ++i) {
    std::size_t cnt = 0;
    check(tree.knn(qs[i], sg::Span<PointIndex>(oi, kK), sg::Span<Real>(od, kK), &cnt), "knn");
    const std::size_t m = knn_brute(c.xyz.data(), c.n, qs[i], kK, bi, bd);
    if (m != cnt || !std::equal(oi, oi + kK, bi)) ++mismatches;
  }
  if (mismatches != 0) {
    std::fprintf(stderr,
                 "slicegrasp_bench: CHECK FAILED knn differs from brute force on %zu queries\n",
                 mismatches);
    ++g_check_failures;
  }
  const Timing t = measure(cfg, [&] {
    for (const Vec3& q : qs) {
      std::size_t cnt = 0;
      check(tree.knn(q, sg::Span<PointIndex>(oi, kK), sg::Span<Real>(od, kK), &cnt), "knn");
      keep(cnt);
    }
  });
  const Timing b = measure(cfg, [&] {
    for (std::size_t i = 0; i < nq_brute; ++i) {
      std::size_t m = knn_brute(c.xyz.data(), c.n, qs[i], kK, bi, bd);
      keep(m);
    }
  });
  const double per = t.median / static_cast<double>(nq);
  const double per_b = b.median / static_cast<double>(nq_brute);
  g_rows.push_back(timed_row("knn k=12 per query (query = a cloud point + <=0.5 mm noise), " +
                                 c.name + (mismatches ? " (MISMATCH vs brute force)" : ""),
                             c.n, per, t, "brute-force scan, top-12 insertion", per_b, b));
}

// estimate_normals() on a larger cloud, against the same normals computed in
// the cloud's own (input) order: estimate_normals visits the points in the
// tree's slot order, and this row shows what that order buys (the two must
// agree bit for bit).
void bench_normals_order(const Config& cfg, const Cloud& c) {
  progress("estimate_normals k=12, slot vs input order: " + c.name + ", " + fmt_count(c.n));
  const sg::PointSet ps = c.view(false);
  sg::OctreeBase& tree = tree_for(c.n);
  check(tree.build(ps), "Octree::build");
  std::vector<Real> out(3 * c.n), out_b(3 * c.n);
  sg::NormalParams np;
  np.k = 12;
  np.orientation = sg::NormalOrientation::kAwayFromCentroid;
  np.reference = Vec3::Zero();
  Config cc = cfg;
  if (!cfg.quick) cc.runs = 3;  // 0.2-0.5 s per call
  const Timing t = measure(cc, [&] {
    check(sg::estimate_normals(tree, np, sg::Span<Real>(out.data(), out.size())), "estimate_normals");
    keep(out[0]);
  });
  // The same rule as estimate_normals(), one point after another in input order.
  const Timing b = measure(cc, [&] {
    for (std::size_t i = 0; i < c.n; ++i) {
      const Vec3 p = ps.point(i);
      const Vec3 dir = p - np.reference;
      Vec3 n;
      if (!sg::ok(sg::estimate_normal_at(tree, p, np.k, &n))) {
        const Real len = dir.norm();
        n = len > Real(0) ? Vec3(dir / len) : Vec3(Vec3::UnitZ());
      } else if (n.dot(dir) < Real(0)) {
        n = -n;
      }
      out_b[3 * i + 0] = n.x();
      out_b[3 * i + 1] = n.y();
      out_b[3 * i + 2] = n.z();
    }
    keep(out_b[0]);
  });
  const bool same = std::memcmp(out.data(), out_b.data(), out.size() * sizeof(Real)) == 0;
  g_rows.push_back(timed_row("estimate_normals k=12, all points in slot order, " + c.name +
                                 (same ? " (identical to input order)" : " (MISMATCH vs input order)"),
                             c.n, t.median, t, "the same normals in input order (estimate_normal_at per point)",
                             b.median, b));
}

void bench_normals(const Config& cfg, const Cloud& c) {
  progress("estimate_normals k=12: " + c.name + ", " + fmt_count(c.n));
  const sg::PointSet ps = c.view(false);
  check(g_tree_10k.build(ps), "Octree::build");
  sg::OctreeParams flat;
  flat.bucket_size = static_cast<std::uint32_t>(g_flat_10k.capacity_points());
  check(g_flat_10k.build(ps, flat), "Octree::build (one leaf)");
  std::vector<Real> out(3 * c.n), out_b(3 * c.n);
  sg::NormalParams np;
  np.k = 12;
  np.orientation = sg::NormalOrientation::kAwayFromCentroid;
  np.reference = Vec3::Zero();
  std::size_t degenerate = 0;
  const Timing t = measure(cfg, [&] {
    check(sg::estimate_normals(g_tree_10k, np, sg::Span<Real>(out.data(), out.size()),
                               &degenerate),
          "estimate_normals");
    keep(out[0]);
  });
  Config cb = cfg;
  if (!cfg.quick) cb.runs = 3;  // ~0.2 s per call: three runs are plenty
  const Timing b = measure(cb, [&] {
    check(sg::estimate_normals(g_flat_10k, np, sg::Span<Real>(out_b.data(), out_b.size()),
                               nullptr),
          "estimate_normals (one leaf)");
    keep(out_b[0]);
  });
  // Accuracy against the analytic normals of the sphere.
  double worst = 1.0;
  for (std::size_t i = 0; i < c.n; ++i) {
    const Vec3 p(c.xyz[3 * i], c.xyz[3 * i + 1], c.xyz[3 * i + 2]);
    const Vec3 n(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
    worst = std::min(worst, static_cast<double>(n.dot(p.normalized())));
  }
  g_rows.push_back(timed_row("estimate_normals k=12, all points, " + c.name + " (" +
                                 std::to_string(degenerate) + " degenerate; worst cos to true normal " +
                                 fmt("%.4f", worst) + ")",
                             c.n, t.median, t, "same code on a one-leaf octree (brute-force kNN)",
                             b.median, b));
}

// One depth view of a 60 x 40 x 100 mm box from a corner: its three faces
// the eye (0.25, 0.2, 0.2) m sees (+x, +y, +z), with their outward normals.
const Vec3 kBoxEye(Real(0.25), Real(0.2), Real(0.2));
Cloud box_view(std::size_t count, std::uint32_t seed) {
  Cloud c = box_surface(count, 0.06, 0.04, 0.10, seed, true, true);
  c.name = "corner view of a 60x40x100 mm box";
  return c;
}

sg::BoxCompletionStorage<16384, 20000> g_box_storage;
std::vector<Real> g_box_xyz(3 * 200000), g_box_nrm(3 * 200000);

// The box completion of one view (analyse_box_scan() and write_box_faces()),
// with a sample of `sample` points, against the normal estimation it needs
// first (k = 12, toward the viewpoint, on the same points).
void bench_complete(const Config& cfg, const Cloud& c, std::size_t sample) {
  progress("box completion: " + c.name + ", " + fmt_count(c.n) + " points, sample " + fmt_count(sample));
  sg::BoxCompletionWorkspace ws = g_box_storage.workspace();
  ws.sample_points.size = ws.sample_normals.size = sample;
  ws.sample_values.size = 2 * sample;
  const sg::PointSet ps = c.view(true);
  sg::BoxCompletion box;
  check(sg::analyse_box_scan(ps, kBoxEye, {}, ws, &box), "analyse_box_scan");
  if (box.verdict != sg::BoxVerdict::kComplete || box.points_to_add > g_box_xyz.size() / 3) {
    std::fprintf(stderr, "slicegrasp_bench: CHECK FAILED box completion: verdict '%s', %zu points to add\n",
                 sg::to_string(box.verdict), box.points_to_add);
    ++g_check_failures;
    return;
  }
  const std::size_t added = box.points_to_add;
  const Timing t = measure(cfg, [&] {
    check(sg::analyse_box_scan(ps, kBoxEye, {}, ws, &box), "analyse_box_scan");
    check(sg::write_box_faces(box, g_box_xyz.data(), g_box_nrm.data(), g_box_xyz.size() / 3), "write_box_faces");
    keep(g_box_xyz[0]);
  });
  check(g_tree_10k.build(c.view(false)), "Octree::build");
  std::vector<Real> normals(3 * c.n);
  sg::NormalParams np;
  np.k = 12;
  np.orientation = sg::NormalOrientation::kTowardViewpoint;
  np.reference = kBoxEye;
  const Timing b = measure(cfg, [&] {
    check(sg::estimate_normals(g_tree_10k, np, sg::Span<Real>(normals.data(), normals.size()), nullptr),
          "estimate_normals");
    keep(normals[0]);
  });
  g_rows.push_back(timed_row("box completion (analyse_box_scan + write_box_faces), " + c.name + ", sample " +
                                 fmt_count(sample) + " (" + std::to_string(box.faces_added) + " faces, +" +
                                 fmt_count(added) + " points)",
                             c.n, t.median, t, "estimate_normals k=12 toward the viewpoint, same points", b.median,
                             b));
}

std::vector<std::string> g_contact_details;
std::vector<PointIndex> g_gather(16384);

// What a search that first collected its candidate's slice would pay before
// any stage ran: per candidate, the octree's slab query for the palm slab
// (|y| <= half the palm depth in the start pose; every point of the slice
// region lies in it) and each of its points mapped into the gripper frame.
// Compared with find_contacts per candidate (`per`, timing `t`), measured on
// the same tree, gripper `g` and pool just before.
void bench_gather(const Config& cfg, const Cloud& c, const sg::GripperModel& g,
                  sg::Span<const sg::GraspCandidate> pool, double per, const Timing& t) {
  const Real half = std::max(g.palm_depth, g.finger.link_width) * Real(0.5);
  std::size_t total = 0;
  Real sink = 0;
  const Timing tg = measure(cfg, [&] {
    total = 0;
    for (const sg::GraspCandidate& cand : pool) {
      const sg::Mat3& R = cand.start.R;
      sg::Slab slab;
      slab.normal = R.col(1);
      slab.offset = slab.normal.dot(cand.start.t);
      slab.half_thickness = half;
      std::size_t count = 0;
      check(g_tree_10k.slab_points(slab, nullptr,
                                   sg::Span<PointIndex>(g_gather.data(), g_gather.size()), &count),
            "slab_points (gather)");
      for (std::size_t k = 0; k < count; ++k) {
        const Vec3 d = g_tree_10k.points().point(g_gather[k]) - cand.start.t;
        sink += R.col(0).dot(d) + R.col(2).dot(d);
      }
      total += count;
    }
    keep(sink);
  });
  const double n = static_cast<double>(pool.size);
  Row r = timed_row("slice gather per candidate: slab_points of the palm slab, " +
                        fmt("%.0f", static_cast<double>(total) / n) +
                        " points mapped into the gripper frame, " + c.name,
                    c.n, tg.median / n, tg, "find_contacts per candidate (row above)", per, t);
  g_rows.push_back(r);
}

void bench_contacts(const Config& cfg, const Cloud& c, bool normals) {
  const std::string nlabel = normals ? "normals given" : "normals estimated per contact";
  progress("contact search: " + c.name + ", " + nlabel);
  const sg::GripperModel g = sg::default_gripper();
  const sg::PointSet ps = c.view(normals);
  check(g_tree_10k.build(ps), "Octree::build");
  check(g_tree_10k.compute_frames(), "Octree::compute_frames");  // as plan() does
  sg::OctreeParams flat;
  flat.bucket_size = static_cast<std::uint32_t>(g_flat_10k.capacity_points());
  check(g_flat_10k.build(ps, flat), "Octree::build (one leaf)");
  sg::ObjectFrame frame;
  check(sg::analyse_object(ps, g, sg::ClassifierParams{}, &frame), "analyse_object");
  std::size_t pool_n = 0;
  check(sg::generate_pool(frame, g, sg::PoolParams{},
                          sg::Span<sg::GraspCandidate>(g_pool.data(), g_pool.size()), &pool_n),
        "generate_pool");
  const sg::Span<const sg::GraspCandidate> pool(g_pool.data(), pool_n);
  const sg::SliceParams sp{};
  sg::PoolSummary sum, sum_b;
  const Timing t = measure(cfg, [&] {
    check(sg::find_contacts_for_pool(g_tree_10k, g, pool, sp,
                                     sg::Span<sg::GraspContacts>(g_results.data(), g_results.size()),
                                     &sum),
          "find_contacts_for_pool");
    keep(sum);
  });
  Config cb = cfg;
  if (!cfg.quick) cb.runs = 3;
  const Timing b = measure(cb, [&] {
    check(sg::find_contacts_for_pool(
              g_flat_10k, g, pool, sp,
              sg::Span<sg::GraspContacts>(g_results_base.data(), g_results_base.size()), &sum_b),
          "find_contacts_for_pool (one leaf)");
    keep(sum_b);
  });
  std::size_t contacts = 0, slice_total = 0, differ = 0;
  for (std::size_t i = 0; i < pool_n; ++i) {
    contacts += g_results[i].num_contacts;
    slice_total += g_results[i].points_tested;
    if (g_results[i].outcome != g_results_base[i].outcome ||
        g_results[i].num_contacts != g_results_base[i].num_contacts ||
        g_results[i].theta[0][0] != g_results_base[i].theta[0][0] ||
        g_results[i].theta[0][1] != g_results_base[i].theta[0][1] ||
        g_results[i].theta[1][0] != g_results_base[i].theta[1][0] ||
        g_results[i].theta[1][1] != g_results_base[i].theta[1][1]) {
      ++differ;
    }
  }
  const double per = t.median / static_cast<double>(pool_n);
  const double per_b = b.median / static_cast<double>(pool_n);
  Row r = timed_row("find_contacts per candidate, " + c.name + ", " + nlabel + " (pool " +
                        std::to_string(pool_n) + ", both fingers " +
                        std::to_string(sum.both_fingers) + "; whole pool " + fmt_time(t.median) + ")",
                    c.n, per, t, "same code on a one-leaf octree (each stage scans every point)",
                    per_b, b);
  r.target = "< 20 us / candidate";
  const bool pass = per < 20e-6;
  r.result = pass ? "PASS" : "FAIL";
  g_rows.push_back(r);
  g_targets.push_back({"Contact search < 20 us per candidate at 10k points (" + c.name + ", " +
                           nlabel + ")",
                       pass, r.time});
  if (normals) bench_gather(cfg, c, g, pool, per, t);
  g_contact_details.push_back(
      "| " + c.name + " | " + nlabel + " | " + sg::to_string(frame.cls) + " | " +
      std::to_string(pool_n) + " | " + std::to_string(sum.both_fingers) + " (" +
      std::to_string(sum.enveloping) + " env., " + std::to_string(sum.fingertip) + " tip) | " +
      std::to_string(sum.one_finger) + " / " + std::to_string(sum.no_finger_contact) + " / " +
      std::to_string(sum.empty_slice) + " / " + std::to_string(sum.start_collision) + " | " +
      fmt("%.0f", static_cast<double>(slice_total) / static_cast<double>(pool_n)) + " / " +
      std::to_string(sum.max_points_tested) + " | " +
      fmt("%.1f", static_cast<double>(contacts) / static_cast<double>(pool_n)) + " | " +
      fmt_time(per) + " | " + fmt_time(t.median) + " | " + fmt_time(b.median) + " | " +
      (differ == 0 ? std::string("same") : std::to_string(differ) + " differ") + " |");
}

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: slicegrasp_bench [--quick] [--runs N] [--min-time SECONDS]\n"
               "                        [--only build|slab|knn|normals|contacts|complete] [--help]\n"
               "\n"
               "Times the slicegrasp core (octree build, slab queries, kNN, normals,\n"
               "contact search, box completion) against baselines measured in the same run and prints a\n"
               "markdown report on stdout (progress on stderr).\n"
               "\n"
               "  --quick           smoke run: 3 runs x >= 0.01 s per measurement\n"
               "  --runs N          runs per measurement (median reported), default 5\n"
               "  --min-time S      minimum seconds per run, default 0.2\n"
               "  --only SECTION    run one section (for profiling)\n"
               "  --help            this text\n"
               "\n"
               "Exit status: 0; 1 when a core call fails; 2 on a bad argument; 3 when the\n"
               "octree's slab or kNN answers differ from the brute-force baselines.\n"
               "Missed performance targets are reported in the output, not in the status.\n");
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  int runs = -1;
  double min_time = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    }
    if (a == "--quick") {
      cfg.quick = true;
    } else if (a == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (a == "--min-time" && i + 1 < argc) {
      min_time = std::atof(argv[++i]);
    } else if (a == "--only" && i + 1 < argc) {
      cfg.only = argv[++i];
      if (cfg.only != "build" && cfg.only != "slab" && cfg.only != "knn" &&
          cfg.only != "normals" && cfg.only != "contacts" && cfg.only != "complete") {
        std::fprintf(stderr, "slicegrasp_bench: unknown section '%s'\n", cfg.only.c_str());
        usage(stderr);
        return 2;
      }
    } else {
      std::fprintf(stderr, "slicegrasp_bench: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (cfg.quick) {
    cfg.runs = 3;
    cfg.min_time = 0.01;
  }
  if (runs > 0) cfg.runs = runs;
  if (min_time > 0) cfg.min_time = min_time;

  std::printf("# slicegrasp_bench\n\n");
  print_machine(cfg);

  // Clouds shared by the build, slab and kNN sections (and the normals
  // section's 100k sphere).
  const Shape sphere{true, 1000}, box{false, 2000};
  const std::size_t sizes[3] = {10000, 100000, 1000000};
  std::vector<Cloud> spheres;
  Cloud box100k;
  if (cfg.section("build") || cfg.section("slab") || cfg.section("knn")) {
    for (std::size_t n : sizes) spheres.push_back(make_build_cloud(sphere, n));
    box100k = make_build_cloud(box, 100000);
  }

  // 1. Octree build.
  if (cfg.section("build")) {
    for (const Cloud& c : spheres) bench_build(cfg, c);
    for (std::size_t n : sizes) {
      if (n == 100000) {
        bench_build(cfg, box100k);
      } else {
        bench_build(cfg, make_build_cloud(box, n));
      }
    }
  }

  // 2. Slab queries.
  if (cfg.section("slab")) {
    SlabCase full;
    full.label = "5 mm slab through the centre (normal y)";
    full.slab.normal = Vec3::UnitY();
    full.slab.offset = 0;
    full.slab.half_thickness = Real(2.5) * kMm;
    full.clipped = false;
    const SlabCase finger =
        finger_case("finger slab 20 mm, clip box 180x20x110 mm (normal y)", sg::Mat3::Identity(),
                    Vec3::Zero());
    const sg::Mat3 tilt = (Eigen::AngleAxis<Real>(Real(0.35), Vec3::UnitZ()) *
                           Eigen::AngleAxis<Real>(Real(0.52), Vec3::UnitX()))
                              .toRotationMatrix();
    const SlabCase finger_tilted =
        finger_case("finger slab 20 mm, clip = AABB of the tilted 180x20x110 mm box", tilt,
                    Vec3::Zero());
    for (const Cloud& c : spheres) {
      bench_slab(cfg, c, full, false);
      bench_slab(cfg, c, finger, c.n == 100000);
      if (c.n == 100000) bench_slab(cfg, c, finger_tilted, false);
    }
    bench_slab(cfg, box100k, full, false);
    bench_slab(cfg, box100k, finger, true);
  }

  // 3. kNN and normals.
  if (cfg.section("knn")) bench_knn(cfg, spheres[1]);
  if (cfg.section("normals")) {
    bench_normals(cfg, sphere_surface(10000, 0.050, 77, false));
    bench_normals_order(cfg, spheres.empty() ? make_build_cloud(sphere, sizes[1]) : spheres[1]);
  }

  // 4. Contact search on 10k-point objects.
  if (cfg.section("contacts")) {
    const Cloud ball = sphere_surface(10000, 0.040, 31, true);
    const Cloud bottle = cylinder_surface(10000, 0.035, 0.200, 32, true);
    for (const Cloud* c : {&ball, &bottle}) {
      bench_contacts(cfg, *c, true);
      bench_contacts(cfg, *c, false);
    }
  }

  // 5. Box completion of one view: an on-board size (2,000 points, a
  // 500-point sample) and the host's (its whole sample, up to 20,000).
  if (cfg.section("complete")) {
    bench_complete(cfg, box_view(2000, 41), 500);
    const Cloud big = box_view(10000, 42);
    bench_complete(cfg, big, big.n);
  }

  print_table();
  std::printf("Load average at end: %s (the harness is single-threaded; a load above ~1 means\n"
              "other processes shared the CPUs during the run).\n\n",
              read_first("/proc/loadavg", nullptr).c_str());

  std::printf("## Targets\n\n");
  for (const TargetResult& t : g_targets) {
    std::printf("- %s %s: %s\n", t.pass ? "PASS" : "FAIL", t.name.c_str(), t.measured.c_str());
  }
  std::printf("\n## Octree shape (bucket 16)\n\n");
  std::printf("| Cloud | Points | Nodes | Leaves | Max depth | Points / leaf | Build run spread |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---|\n");
  for (const std::string& d : g_details) std::printf("%s\n", d.c_str());
  std::printf("\n## Contact search details (default gripper, default pool and slice params)\n\n");
  std::printf(
      "| Object | Normals | Class | Pool | Both fingers | One / none / empty / collision | "
      "Points tested mean / max | Contacts / cand. | Per candidate | Whole pool | Whole pool, "
      "one-leaf baseline | Outcomes vs baseline |\n");
  std::printf("|---|---|---|---:|---|---|---|---:|---:|---:|---:|---|\n");
  for (const std::string& d : g_contact_details) std::printf("%s\n", d.c_str());
  std::printf("\n");
  if (g_check_failures != 0) {
    std::fprintf(stderr, "slicegrasp_bench: %d cross-check(s) against the baselines failed\n",
                 g_check_failures);
    return 3;
  }
  return 0;
}
