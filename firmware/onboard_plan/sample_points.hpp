// firmware/onboard_plan/sample_points.hpp — the sample object compiled into the on-board image.
//
// The definitions are generated at build time by make_sample.py from a bundled
// mesh (SLICEGRASP_ONBOARD_OBJECT, default data/bottle.obj), decimated to at
// most SLICEGRASP_ONBOARD_POINTS points. Metres, object frame, interleaved x y z.
#pragma once

#include <cstddef>

#include "slicegrasp/types.hpp"

namespace onboard {

extern const char* const kSampleName;  ///< file name of the mesh it came from
extern const std::size_t kSampleCount;  ///< number of points
extern const slicegrasp::Real kSampleXyz[];  ///< 3 * kSampleCount coordinates

}  // namespace onboard
