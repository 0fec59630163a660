// qhull_ref.hpp — the reference answers of libqhull_r for 6-D wrench hulls.
// Tests and benchmarks only: the core never uses qhull.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "slicegrasp/wrench.hpp"

namespace sgtest {

struct QhullAnswer {
  bool ok = false;             ///< qhull built a full-dimensional hull
  bool force_closure = false;  ///< every facet has the origin strictly inside
  double min_distance = 0;     ///< min over facets of -offset (origin's depth; < 0 outside)
  double volume = 0;
  int error = 0;               ///< qhull's exit code when !ok (qh_ERRsingular: lower-dimensional input)
};

// One run of qhull with `options` ("qhull Qt", ...).
inline QhullAnswer qhull_wrench_hull_with(const std::vector<slicegrasp::Wrench>& w, const char* options) {
  QhullAnswer a;
  std::vector<coordT> pts(w.size() * 6);
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int k = 0; k < 6; ++k) pts[6 * i + static_cast<std::size_t>(k)] = w[i](k);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  static FILE* devnull = std::fopen("/dev/null", "w");
  std::vector<char> flags(options, options + std::char_traits<char>::length(options) + 1);
  const int err = qh_new_qhull(qh, 6, static_cast<int>(w.size()), pts.data(), False, flags.data(), nullptr, devnull);
  a.error = err;
  if (!err) {
    qh_getarea(qh, qh->facet_list);
    a.ok = true;
    a.volume = qh->totvol;
    double mind = 1e300;
    facetT* facet;
    FORALLfacets { mind = std::min(mind, -facet->offset); }
    a.min_distance = mind;
    a.force_closure = mind > 0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  return a;
}

/// qhull's triangulated hull ("Qt"). With `fallback`, when that stops on an
/// error other than singular (lower-dimensional) input, such as a precision
/// or topology error on a thin hull of a flat contact patch, it tries again
/// with facets merged only where coplanar to rounding ("Qt C-0"), then with a
/// merge distance of 1e-15 ("Qt C-1e-15"). The answer's `error` is then the
/// last run's: only qh_ERRsingular says the set is lower-dimensional.
/// (Joggled input, "QJ", is no fallback: it makes a lower-dimensional set
/// full-dimensional.)
inline QhullAnswer qhull_wrench_hull(const std::vector<slicegrasp::Wrench>& w, bool fallback = false) {
  QhullAnswer a = qhull_wrench_hull_with(w, "qhull Qt");
  if (a.ok || !fallback || a.error == qh_ERRsingular) return a;
  a = qhull_wrench_hull_with(w, "qhull Qt C-0");
  if (a.ok || a.error == qh_ERRsingular) return a;
  return qhull_wrench_hull_with(w, "qhull Qt C-1e-15");
}

}  // namespace sgtest
