// test_render.cpp — host.render.svg: `plan --render DIR` writes the best
// grasp's slice as SVG; the SVG is parsed here and checked against answers
// computed independently from the plan JSON and the object file:
//   * one circle.point per object point in the finger slab, |y_G| <= link
//     width / 2 with y_G = R^T (p - t) from the JSON pose;
//   * one circle.contact and one path.cone per JSON contact, each contact at
//     the JSON position projected to (x_G, -z_G) in millimetres;
//   * the palm, two knuckles and four links, whose lengths are the default
//     gripper's 50 mm proximal and 40 mm distal links.
// (host.render.html_screenshot, tests/html_screenshot.py, checks the HTML page.)
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/pointcloud.hpp"
#include "slicegrasp/gripper.hpp"
#include "support/cli_run.hpp"

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

// The elements <NAME ...attributes.../> of `svg` whose class list holds `cls`,
// as attribute maps.
std::vector<std::map<std::string, std::string>> elements(const std::string& svg, const std::string& name,
                                                         const std::string& cls) {
  std::vector<std::map<std::string, std::string>> out;
  const std::string open = "<" + name + " ";
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    const std::size_t end = svg.find('>', at);
    REQUIRE(end != std::string::npos);
    const std::string body = svg.substr(at + open.size(), end - at - open.size());
    std::map<std::string, std::string> m;
    for (std::size_t i = 0; i < body.size();) {  // key="value" pairs
      const std::size_t eq = body.find("=\"", i);
      if (eq == std::string::npos) break;
      const std::size_t close = body.find('"', eq + 2);
      REQUIRE(close != std::string::npos);
      std::size_t k = eq;
      while (k > i && body[k - 1] != ' ') --k;
      m[body.substr(k, eq - k)] = body.substr(eq + 2, close - eq - 2);
      i = close + 1;
    }
    const std::string c = m.count("class") ? m["class"] : "";
    const std::string id = m.count("id") ? m["id"] : "";
    if (cls.empty() || (" " + c + " ").find(" " + cls + " ") != std::string::npos || id == cls) out.push_back(m);
  }
  return out;
}

double num(const std::map<std::string, std::string>& m, const char* k) { return std::stod(m.at(k)); }

}  // namespace

TEST_SUITE("host.render.svg") {

TEST_CASE("the slice SVG of the best grasp: points, contacts, cones, palm, knuckles, links") {
  for (const char* object : {"bottle.obj", "mug.ply"}) {
    const std::string file = std::string(SLICEGRASP_SOURCE_DIR) + "/data/" + object;
    INFO(file);
    const fs::path dir = fs::temp_directory_path() / ("slicegrasp_render_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const slicegrasp_test::CliRun r =
        slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", file, "--render", dir.string(), "--json", "-"});
    REQUIRE(r.code == 0);
    const Json j = Json::parse(r.out);
    const std::string stem = fs::path(object).stem().string();
    const std::string svg = slicegrasp_test::slurp(dir / (stem + ".slice.svg"));
    REQUIRE(svg.rfind("<?xml", 0) == 0);
    CHECK(svg.find("</svg>") != std::string::npos);
    CHECK(fs::exists(dir / (stem + ".view.html")));
    CHECK(r.err.find("picture     " + (dir / (stem + ".slice.svg")).string()) != std::string::npos);

    const Json& g = j.at("grasps").at(0);
    double R[9];
    for (int k = 0; k < 9; ++k) R[k] = g.at("pose").at("R").at(static_cast<std::size_t>(k)).get<double>();
    const double t[3] = {g["pose"]["t"][0], g["pose"]["t"][1], g["pose"]["t"][2]};
    const auto to_g = [&](const double* p, double* q) {  // q = R^T (p - t); R row-major
      for (int c = 0; c < 3; ++c) {
        q[c] = 0;
        for (int row = 0; row < 3; ++row) q[c] += R[3 * row + c] * (p[row] - t[row]);
      }
    };
    const double half = j.at("gripper").at("finger").at("link_width_m").get<double>() / 2;
    const slicegrasp::hostio::LoadedPoints L = slicegrasp::hostio::load_object(file);
    std::size_t in_slab = 0;
    for (std::size_t i = 0; i < L.count; ++i) {
      double q[3];
      to_g(&L.xyz[3 * i], q);
      if (std::abs(q[1]) <= half) ++in_slab;
    }
    CHECK(in_slab > 50);
    CHECK(elements(svg, "circle", "point").size() == in_slab);

    const auto contacts = elements(svg, "circle", "contact");
    const Json& jc = g.at("contacts");
    REQUIRE(contacts.size() == jc.size());
    CHECK(elements(svg, "path", "cone").size() == jc.size());
    for (std::size_t k = 0; k < jc.size(); ++k) {
      const double p[3] = {jc[k]["position"][0], jc[k]["position"][1], jc[k]["position"][2]};
      double q[3];
      to_g(p, q);
      CHECK(std::abs(num(contacts[k], "cx") - q[0] * 1e3) <= 0.006);
      CHECK(std::abs(num(contacts[k], "cy") + q[2] * 1e3) <= 0.006);
      CHECK(contacts[k].at("data-link") == jc[k].at("link").get<std::string>());
    }
    CHECK(elements(svg, "rect", "palm").size() == 1);
    CHECK(elements(svg, "rect", "knuckle").size() == 2);
    const auto links = elements(svg, "line", "link");
    REQUIRE(links.size() == 4);
    const slicegrasp::GripperModel d = slicegrasp::default_gripper();
    for (const auto& l : links) {
      const double len = std::hypot(num(l, "x2") - num(l, "x1"), num(l, "y2") - num(l, "y1"));
      const bool proximal = l.at("class").find("proximal") != std::string::npos;
      CHECK(len == doctest::Approx((proximal ? d.finger.proximal_length : d.finger.distal_length) * 1e3).epsilon(1e-3));
    }
    fs::remove_all(dir);
  }
}

}  // TEST_SUITE
