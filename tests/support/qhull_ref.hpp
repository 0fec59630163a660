// qhull_ref.hpp — the reference answers of libqhull_r for 6-D wrench hulls.
// Tests and benchmarks only: the core never uses qhull.
#pragma once

#include <cstdio>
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
};

inline QhullAnswer qhull_wrench_hull(const std::vector<slicegrasp::Wrench>& w) {
  QhullAnswer a;
  std::vector<coordT> pts(w.size() * 6);
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int k = 0; k < 6; ++k) pts[6 * i + static_cast<std::size_t>(k)] = w[i](k);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  static FILE* devnull = std::fopen("/dev/null", "w");
  char flags[] = "qhull Qt";
  const int err = qh_new_qhull(qh, 6, static_cast<int>(w.size()), pts.data(), False, flags, nullptr, devnull);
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

}  // namespace sgtest
