// host_reference.cpp — the on-board plan on the host, and the check that a target printed the same.
//
// Usage:
//   onboard_plan_reference                       print the host's report
//   onboard_plan_reference --compare FILE [--tolerance T] [--count-tolerance C]
//       read a target's report (the QEMU console output) from FILE and compare:
//       every key of the host's report must be in FILE with the same value;
//       real values (Q, epsilon, d, advance, joint angles; printed with 9
//       decimals) may differ by at most T (default 1e-6); the split of the
//       two-finger grasps between "evaluated" and "skipped because the hull
//       outgrew its facet pool" (evaluated, force_closure, found,
//       hull_capacity_errors) by at most C grasps (default 2): a grasp whose
//       inner hull needs about the pool's last facet falls on either side
//       from a last-bit difference between newlib's and glibc's libm.
//       Everything else (status, class, pool, tested, both_fingers, the
//       ranked pool indices, the best grasp's type, found and contacts) exactly.
// Exit status: 0 equal, 1 different or FILE unreadable/incomplete, 2 usage.
//
// Host edge: std::string and iostreams are fine here; the plan itself runs on
// the same static storage type as the image.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include "onboard_plan.hpp"

namespace {

onboard::OnboardStorage g_storage;
slicegrasp::PlanResult g_result;
char g_text[2048];

std::map<std::string, std::string> parse(std::istream& in) {
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos || eq == 0) continue;  // banner and blank lines
    kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

bool is_capacity_count(const std::string& key) {
  return key == "evaluated" || key == "force_closure" || key == "found" ||
         key == "hull_capacity_errors";
}

bool is_real(const std::string& key) {
  return key == "best_q" || key == "best_epsilon" || key == "best_d" ||
         key == "best_advance_m" || key.rfind("best_theta_", 0) == 0;
}

int usage() {
  std::cerr << "usage: onboard_plan_reference [--compare FILE [--tolerance T] [--count-tolerance C]]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string compare;
  double tol = 1e-6;
  long count_tol = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--compare" && i + 1 < argc) {
      compare = argv[++i];
    } else if (a == "--tolerance" && i + 1 < argc) {
      char* end = nullptr;
      tol = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(tol >= 0) || !std::isfinite(tol)) {
        std::cerr << "onboard_plan_reference: --tolerance wants a finite number >= 0, not '"
                  << argv[i] << "'\n";
        return 2;
      }
    } else if (a == "--count-tolerance" && i + 1 < argc) {
      char* end = nullptr;
      count_tol = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || count_tol < 0) {
        std::cerr << "onboard_plan_reference: --count-tolerance wants a whole number >= 0, not '"
                  << argv[i] << "'\n";
        return 2;
      }
    } else {
      return usage();
    }
  }

  const slicegrasp::Status s = onboard::run_plan(g_storage, &g_result);
  onboard::TextBuffer out(g_text, sizeof g_text);
  onboard::write_report(s, g_result, out);
  if (out.truncated()) {
    std::cerr << "onboard_plan_reference: report truncated\n";
    return 1;
  }
  if (compare.empty()) {
    std::cout << out.c_str();
    return slicegrasp::ok(s) ? 0 : 1;
  }

  std::ifstream f(compare);
  if (!f) {
    std::cerr << "onboard_plan_reference: " << compare << ": cannot read the target's report\n";
    return 1;
  }
  const auto target = parse(f);
  std::istringstream hs(out.c_str());
  const auto host = parse(hs);
  int bad = 0;
  double worst = 0;
  for (const auto& [key, hv] : host) {
    const auto it = target.find(key);
    if (it == target.end()) {
      std::cout << "MISSING  " << key << " (host " << hv << ")\n";
      ++bad;
      continue;
    }
    const std::string& tv = it->second;
    if (is_real(key)) {
      const double d = std::fabs(std::strtod(hv.c_str(), nullptr) - std::strtod(tv.c_str(), nullptr));
      worst = std::max(worst, d);
      const bool same = d <= tol;
      std::cout << (same ? "same     " : "DIFFERS  ") << key << " host " << hv << " target " << tv
                << " |diff| " << d << "\n";
      bad += same ? 0 : 1;
    } else if (is_capacity_count(key)) {
      const long d = std::labs(std::strtol(hv.c_str(), nullptr, 10) - std::strtol(tv.c_str(), nullptr, 10));
      const bool same = d <= count_tol && !tv.empty();
      std::cout << (d == 0 ? "same     " : same ? "close    " : "DIFFERS  ") << key << " host " << hv
                << " target " << tv << "\n";
      bad += same ? 0 : 1;
    } else {
      const bool same = hv == tv;
      std::cout << (same ? "same     " : "DIFFERS  ") << key << " host " << hv << " target " << tv << "\n";
      bad += same ? 0 : 1;
    }
  }
  if (target.find("plan_instructions") == target.end()) {
    std::cout << "MISSING  plan_instructions: the target's report is incomplete\n";
    ++bad;
  }
  std::cout << (bad == 0 ? "target equals host" : "target differs from host") << " (" << host.size()
            << " keys, largest real difference " << worst << ", tolerance " << tol << ")\n";
  return bad == 0 && slicegrasp::ok(s) ? 0 : 1;
}
