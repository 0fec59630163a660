// test_batch.cpp — issue #7's gripper file, `report` and batch options, run
// through the `slicegrasp` executable:
//   host.gripper_file  --print-default read back gives default_gripper() field
//                      for field; invalid values name the field and the limit
//                      (exit 2); plan --gripper uses the file's values
//   host.report        Table 1 (Markdown and CSV) agrees with `plan --json`
//                      of each object; a failing file is a row with its error;
//                      a report stopped by SIGINT, SIGTERM or SIGHUP leaves
//                      no temporary file and the old outputs as they were
//   host.batch         many files with --jsonl; --shard I/N partitions the list
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gripper_io.hpp"
#include "io/output_file.hpp"
#include "mesh_io.hpp"
#include "slicegrasp/gripper.hpp"
#include "support/cli_run.hpp"

namespace fs = std::filesystem;
namespace sg = slicegrasp;
using Json = nlohmann::json;
using slicegrasp_test::CliRun;
using slicegrasp_test::run_cli;
using slicegrasp_test::slurp;

namespace {

const std::string kCli = SLICEGRASP_CLI;
const std::string kData = std::string(SLICEGRASP_SOURCE_DIR) + "/data";

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("slicegrasp_batch_" + std::to_string(static_cast<long long>(::getpid())) + "_" + name);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = temp(name);
  std::ofstream f(p, std::ios::binary);
  f << text;
  return p.string();
}

// Entries of `dir` whose names start with '.': OutputFile's temporaries.
int dot_files(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string()[0] == '.' ? 1 : 0;
  return n;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST_SUITE("host.gripper_file") {

TEST_CASE("--print-default read back is default_gripper(), field for field") {
  const CliRun r = run_cli(kCli, {"gripper", "--print-default"});
  REQUIRE(r.code == 0);
  const Json j = Json::parse(r.out);
  CHECK(j.at("schema") == "slicegrasp.gripper/1");
  // The documented values of gripper.hpp, independently of the code that wrote them.
  CHECK(j.at("palm_width_m").get<double>() == doctest::Approx(0.100));
  CHECK(j.at("finger_spacing_m").get<double>() == doctest::Approx(0.070));
  CHECK(j.at("finger").at("proximal_length_m").get<double>() == doctest::Approx(0.050));
  CHECK(j.at("finger").at("link_width_m").get<double>() == doctest::Approx(0.020));
  CHECK(j.at("tendon").at("proximal_pulley_radius_m").get<double>() == doctest::Approx(0.008));
  const sg::GripperModel d = sg::default_gripper();
  const sg::GripperModel g = slicegrasp::hostio::gripper_from_json(j, "stdout");
  CHECK(g.palm_width == d.palm_width);
  CHECK(g.palm_depth == d.palm_depth);
  CHECK(g.palm_thickness == d.palm_thickness);
  CHECK(g.finger_spacing == d.finger_spacing);
  CHECK(g.finger.knuckle_height == d.finger.knuckle_height);
  CHECK(g.finger.knuckle_width == d.finger.knuckle_width);
  CHECK(g.finger.proximal_length == d.finger.proximal_length);
  CHECK(g.finger.distal_length == d.finger.distal_length);
  CHECK(g.finger.link_width == d.finger.link_width);
  CHECK(g.finger.proximal_thickness == d.finger.proximal_thickness);
  CHECK(g.finger.distal_thickness == d.finger.distal_thickness);
  CHECK(g.finger.proximal_limits.lo == d.finger.proximal_limits.lo);
  CHECK(g.finger.proximal_limits.hi == d.finger.proximal_limits.hi);
  CHECK(g.finger.distal_limits.lo == d.finger.distal_limits.lo);
  CHECK(g.finger.distal_limits.hi == d.finger.distal_limits.hi);
  CHECK(g.finger.open_proximal == d.finger.open_proximal);
  CHECK(g.finger.open_distal == d.finger.open_distal);
  CHECK(g.tendon.proximal_pulley_radius == d.tendon.proximal_pulley_radius);
  CHECK(g.tendon.distal_pulley_radius == d.tendon.distal_pulley_radius);
  CHECK(g.tendon.proximal_stiffness == d.tendon.proximal_stiffness);
  CHECK(g.tendon.distal_stiffness == d.tendon.distal_stiffness);
  CHECK(g.tendon.proximal_preload == d.tendon.proximal_preload);
  CHECK(g.tendon.distal_preload == d.tendon.distal_preload);
  CHECK(g.tendon.spool_radius == d.tendon.spool_radius);
  // And the file round-trips through --check unchanged.
  const std::string f = write_temp("default.json", r.out);
  const CliRun c = run_cli(kCli, {"gripper", "--check", f});
  CHECK(c.code == 0);
  CHECK(Json::parse(c.out) == j);
  fs::remove(f);
}

TEST_CASE("invalid gripper files: the field, the limit, exit 2") {
  struct Bad {
    std::string text, says;
  };
  const std::vector<Bad> bad = {
      {R"({"finger": {"link_width_m": -0.01}})", "field finger.link_width_m: -0.01 m is outside (0, 1] m"},
      {R"({"palm_width_m": 100})", "field palm_width_m: 100 m is outside (0, 1] m"},
      {R"({"tendon": {"distal_stiffness_nm_per_rad": 1000}})", "field tendon.distal_stiffness_nm_per_rad: 1000 N m/rad is outside (0, 100]"},
      {R"({"tendon": {"distal_pulley_radius_m": 0.009}})", "need proximal_pulley_radius > distal_pulley_radius"},
      {R"({"finger": {"distal_limits_rad": [1.0, 0.5]}})", "field finger.distal_limits_rad: lo 1 > hi 0.5"},
      {R"({"finger": {"proximal_limits_rad": [0.1]}})", "field finger.proximal_limits_rad: expected [lo, hi]"},
      {R"({"palm_widht_m": 0.1})", "field palm_widht_m: unknown key"},
      {R"({"finger": {"link_width_m": "20 mm"}})", "field finger.link_width_m: expected a number, got string"},
      {R"({"schema": "other/2"})", "field schema: expected \"slicegrasp.gripper/1\""},
      {"{\n  \"palm_width_m\": 0.1,\n  oops\n}", "not valid JSON: parse error at line 3"},
      {"[1, 2]", "field (top level): expected an object, got array"},
      {R"({"palm_width_m": -1, "palm_width_m": 0.1})", "key \"palm_width_m\" appears twice in one object"},
      {R"({"finger": {"link_width_m": 0.02, "link_width_m": 0.03}})", "key \"link_width_m\" appears twice"},
      {R"({"palm_width_m": 1e400})", "not valid JSON: number overflow parsing '1e400'"},
  };
  for (const Bad& b : bad) {
    INFO(b.text);
    const std::string f = write_temp("bad.json", b.text);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"gripper", "--check", f},
          std::vector<std::string>{"plan", kData + "/apple.ply", "--gripper", f}}) {
      const CliRun r = run_cli(kCli, args);
      CHECK(r.code == 2);
      CHECK_MESSAGE(contains(r.err, f + ": "), r.err);
      CHECK_MESSAGE(contains(r.err, b.says), r.err);
      CHECK(r.out.empty());
    }
    fs::remove(f);
  }
}

TEST_CASE("plan --gripper: the plan uses the file's gripper") {
  const std::string f = write_temp("wide.json", R"({"finger": {"link_width_m": 0.03, "distal_length_m": 0.045}})");
  const CliRun r = run_cli(kCli, {"plan", kData + "/apple.ply", "--gripper", f, "--json", "-"});
  REQUIRE(r.code == 0);
  const Json j = Json::parse(r.out);
  CHECK(j.at("gripper").at("finger").at("link_width_m").get<double>() == 0.03);
  CHECK(j.at("gripper").at("finger").at("distal_length_m").get<double>() == 0.045);
  CHECK(j.at("gripper").at("palm_width_m").get<double>() == sg::default_gripper().palm_width);
  fs::remove(f);
}

}  // TEST_SUITE

TEST_SUITE("host.report") {

TEST_CASE("report: Table 1 rows agree with each object's plan --json") {
  const std::vector<std::string> files = {kData + "/bottle.obj", kData + "/apple.ply"};
  const std::string csv = temp("table.csv").string();
  const CliRun r = run_cli(kCli, {"report", files[0], files[1], "/nonexistent/x.obj", "--csv", csv});
  CHECK(r.code == 2);  // one file failed
  CHECK_FALSE(contains(r.err, "\r"));  // no progress bar when stderr is not a terminal
  CHECK(contains(r.err, "/nonexistent/x.obj: no such file"));
  CHECK(contains(r.out, "| object | points | class | tested grasps | found grasps | total time (ms) | time per found grasp (us) |"));
  const std::vector<std::string> rows = lines(slurp(csv));
  REQUIRE(rows.size() == 4);
  CHECK(rows[0] == "file,ok,points,class,tested,found,total_ms,per_found_us,load_ms,error");
  CHECK(rows[3] == "/nonexistent/x.obj,0,,,,,,,,no such file");
  for (std::size_t k = 0; k < files.size(); ++k) {
    INFO(files[k]);
    const CliRun p = run_cli(kCli, {"plan", files[k], "--json", "-"});
    REQUIRE(p.code == 0);
    const Json j = Json::parse(p.out);
    std::vector<std::string> c;
    std::istringstream ls(rows[k + 1]);
    for (std::string cell; std::getline(ls, cell, ',');) c.push_back(cell);
    REQUIRE(c.size() >= 9);
    CHECK(c[0] == files[k]);
    CHECK(c[1] == "1");
    CHECK(c[2] == std::to_string(j.at("object").at("points").get<std::size_t>()));
    CHECK(c[3] == j.at("object").at("class").get<std::string>());
    CHECK(c[4] == std::to_string(j.at("summary").at("tested").get<std::size_t>()));
    CHECK(c[5] == std::to_string(j.at("summary").at("found").get<std::size_t>()));
    const double total_ms = std::stod(c[6]), per_found_us = std::stod(c[7]);
    CHECK(per_found_us == doctest::Approx(total_ms * 1e3 / std::stod(c[5])).epsilon(1e-3));
    // The Markdown row carries the same counts.
    CHECK(contains(r.out, "| " + files[k] + " | " + c[2] + " | " + c[3] + " | " + c[4] + " | " + c[5] + " | "));
  }
  fs::remove(csv);
}

TEST_CASE("report stopped by a signal: no temporary left, the old outputs kept, death by the signal") {
  // 60 objects plan for seconds; the signal comes as soon as the outputs'
  // temporary files exist, so it lands while they are open.
  const fs::path dir = temp("signal");
  const std::string csv = (dir / "t.csv").string(), md = (dir / "t.md").string();
  const std::string apple = kData + "/apple.ply";
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    CAPTURE(sig);
    fs::remove_all(dir);  // no temporary of an earlier run can stand for this one's
    fs::create_directories(dir);
    { std::ofstream(csv) << "old csv\n"; }
    { std::ofstream(md) << "old md\n"; }
    std::vector<std::string> args = {kCli, "report", "--csv", csv, "--markdown", md};
    for (int i = 0; i < 60; ++i) args.push_back(apple);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(&a[0]);
      argv.push_back(nullptr);
      // The runner's dispositions and mask pass through exec: under nohup
      // SIGHUP is ignored, and an ignored signal stays so (by design). The
      // command must start as a shell would start it.
      for (const int s : {SIGINT, SIGTERM, SIGHUP}) ::signal(s, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      const int null = ::open("/dev/null", O_RDWR);
      ::dup2(null, 0);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    bool open_seen = false;
    for (int i = 0; i < 20000 && !open_seen; ++i) {
      open_seen = dot_files(dir) == 2;
      if (!open_seen) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    int status = 0;
    bool exited_first = ::waitpid(pid, &status, WNOHANG) == pid;
    REQUIRE_FALSE(exited_first);  // the planning must outlast the wait for its outputs
    REQUIRE(open_seen);
    REQUIRE(::kill(pid, sig) == 0);
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == sig);
    CHECK(dot_files(dir) == 0);
    CHECK(slurp(csv) == "old csv\n");
    CHECK(slurp(md) == "old md\n");
  }
  fs::remove_all(dir);
}

TEST_CASE("a signal during a commit's copy into a hard-linked output waits for the copy") {
  // A destination with two links is not replaced but copied into (its inode
  // kept). A stop that landed mid-copy removed the complete temporary and
  // died, leaving the destination cut short. The signal is sent once the
  // destination's size shows the copy under way (truncated, not yet full).
  const fs::path dir = temp("copy_signal");
  bool landed = false;
  for (int attempt = 0; attempt < 6 && !landed; ++attempt) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string dest = (dir / "out.bin").string(), link = (dir / "link.bin").string();
    { std::ofstream(dest) << "old out\n"; }
    fs::create_hard_link(dest, link);
    const std::size_t n = (std::size_t{32} << 20) << attempt;  // 32 MB, doubled if the copy outran the poll
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      for (const int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);  // not doctest's handlers
      try {
        sg::hostio::OutputFile f;
        f.open(dest, "test output");
        const std::string block(1 << 20, 'n');
        for (std::size_t k = 0; k < n; k += block.size()) f.stream() << block;
        f.commit();
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    int status = 0;
    bool sent = false;
    for (;;) {
      if (::waitpid(pid, &status, WNOHANG) == pid) break;
      struct stat st {};
      if (!sent && ::stat(dest.c_str(), &st) == 0 && static_cast<std::size_t>(st.st_size) < n &&
          st.st_size != 8) {
        REQUIRE(::kill(pid, SIGTERM) == 0);
        sent = true;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    if (!sent) {
      MESSAGE("attempt " << attempt << ": the copy of " << (n >> 20) << " MB ended before a poll saw it");
      continue;
    }
    landed = true;
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == SIGTERM);
    CHECK(fs::file_size(dest) == n);  // the copy finished before the signal was taken
    CHECK(fs::equivalent(dest, link));
    CHECK(dot_files(dir) == 0);
  }
  CHECK(landed);
  fs::remove_all(dir);
}

}  // TEST_SUITE

TEST_SUITE("host.batch") {

TEST_CASE("plan FILES --jsonl: one line per file, failures included; --shard partitions") {
  const std::vector<std::string> files = {kData + "/bottle.obj", kData + "/apple.ply",
                                          "/nonexistent/y.ply", kData + "/apple.ply",
                                          kData + "/bottle.obj"};
  std::vector<std::string> args = {"plan"};
  args.insert(args.end(), files.begin(), files.end());
  args.insert(args.end(), {"--best", "1", "--jsonl", "-"});
  const CliRun all = run_cli(kCli, args);
  CHECK(all.code == 2);
  const std::vector<std::string> L = lines(all.out);
  REQUIRE(L.size() == files.size());
  for (std::size_t k = 0; k < files.size(); ++k) {
    const Json j = Json::parse(L[k]);
    CHECK(j.at("file") == files[k]);
    CHECK(j.contains("error") == (k == 2));
  }
  CHECK(Json::parse(L[0]).at("summary") == Json::parse(L[4]).at("summary"));  // deterministic
  // Shards 1/3, 2/3, 3/3: files k with k mod 3 == I - 1, together all of them once.
  std::vector<std::string> seen;
  for (int i = 1; i <= 3; ++i) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--shard", std::to_string(i) + "/3"});
    const CliRun r = run_cli(kCli, a);
    for (const std::string& l : lines(r.out)) {
      const Json j = Json::parse(l);
      seen.push_back(j.at("file").get<std::string>());
    }
    const std::vector<std::string> got = lines(r.out);
    std::size_t want = 0;
    for (std::size_t k = 0; k < files.size(); ++k) {
      if (k % 3 + 1 == static_cast<std::size_t>(i)) {
        REQUIRE(want < got.size());
        CHECK(Json::parse(got[want]).at("file") == files[k]);
        ++want;
      }
    }
    CHECK(got.size() == want);
  }
  std::vector<std::string> sorted_seen = seen, sorted_files = files;
  std::sort(sorted_seen.begin(), sorted_seen.end());
  std::sort(sorted_files.begin(), sorted_files.end());
  CHECK(sorted_seen == sorted_files);
  for (const char* bad : {"0/3", "4/3", "1/0", "x/2", "1-2", "/2"}) {
    const CliRun r = run_cli(kCli, {"plan", files[0], "--shard", bad});
    CHECK(r.code == 2);
    CHECK(contains(r.err, "--shard: expected I/N with 1 <= I <= N"));
  }
  const CliRun two = run_cli(kCli, {"plan", files[0], files[1], "--json", "-"});
  CHECK(two.code == 2);
  CHECK(contains(two.err, "use --jsonl"));
}

}  // TEST_SUITE
