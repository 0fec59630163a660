// slicegrasp/pool.hpp — the grasp pool of section III-B.
//
// Why it exists: the gripper can approach an object in infinitely many ways;
// the pool samples them at fixed rates chosen per object class, so the number
// of candidates (and the planning time) is bounded in advance: at most twice
// the samplers' count (the pinch twins below), which generate_pool() reports
// exactly when the pool does not fit.
//
// Samplers (all in the principal frame of ObjectFrame, c = centroid):
//  * sphere (3-D large): polar angles phi_i = i*pi/N, N = round(pi/step),
//    i = 0..N; ring i holds M_i = max(1, round(2*pi*sin(phi_i)/step)) azimuths
//    2*pi*j/M_i. Direction u = sin(phi)cos(a) e1 + sin(phi)sin(a) e2 + cos(phi) e3;
//    approach z = -u. Each direction gets `sphere_rolls` rolls of the finger
//    plane, k*pi/sphere_rolls (the fingers are identical, so rolls span [0, pi)).
//    Roll 0 puts x (across the fingers) along the principal axis least aligned
//    with z, made orthogonal to z.
//  * cylinder (1-D): A = round(2*pi/cylinder_step) azimuths about e1 times S
//    axial stations; stations are cylinder_axial_step apart, centred on the
//    object, covering its length less link_width/2 at each end (S >= 1).
//    Approach radial toward the e1 axis, finger plane normal y = e1 (the finger
//    plane is perpendicular to the major axis).
//  * circle (2-D): C = round(2*pi/circle_step) directions in the e1-e2 plane,
//    approach radial toward c, fingers closing across the plate: x = e3.
//  * 3-D small: the sphere and the cylinder samplers with every step multiplied
//    by small_rate_factor (a lower rate), and the palm held at a fixed distance
//    `standoff` from c instead of advancing (the fingertips pinch the object).
// Pinch twins (PoolParams::pinch_twins, on by default): with the palm on it,
// no sphere or cylinder narrower than palm_grasp_min_width() (gripper.hpp;
// 57.6 mm for the default gripper) is reached by the closing fingers, nor a
// plate that is thin across the fingers and not deep enough along z. So a
// sphere (3-D large), cylinder (1-D) or circle (2-D) candidate whose object
// is narrower than that across the fingers is followed by its twin: the same
// R, held (fixed_standoff, max_advance 0, pinch_twin) with the palm
// pinch_standoff(r) from the centre (c; for the cylinder sampler the
// station's point on the axis), where the closing fingers meet the object
// with their distal links. The object's reaches along +x and -x from that
// centre are the principal box's supports, capped by radius_about_e1
// (cylinder sampler) or rho (the others); its width is their sum and r the
// larger of the two. A twin is made only when the object then lies ahead of
// the gripper's front over |x| <= r: its support along -z from the centre
// (capped likewise) is below pinch_standoff(r) less the front's height there
// (the knuckle tops, or the open fingers' top when an open finger comes
// within r of x = 0). With the automatic standoff (0) every 3-D small
// candidate gets its twin too, on the same condition.
// Pool size: sphere: sum_i M_i * rolls; 1-D: A * S; 2-D: C; 3-D small: sphere
// plus cylinder at the reduced rates; plus one per twin (so at most twice
// that). Deterministic for given rates and object.
//
// Start pose: the palm is placed outside the bounding shape (sphere of radius
// rho, cylinder of radius_about_e1, or circle of radius_about_e3) by
// `clearance` plus the open fingers' height, so no gripper part starts inside
// the object; the contact search then advances it along z. A 3-D small
// candidate and a pinch twin are held at their standoff instead (a twin with
// the object ahead of its knuckle tops; a 3-D small candidate at `standoff`,
// which the caller chooses).
#pragma once

#include "slicegrasp/gripper.hpp"
#include "slicegrasp/pca.hpp"

namespace slicegrasp {

enum class Sampler : std::uint8_t { kSphere = 0, kCylinder = 1, kCircle = 2 };
const char* to_string(Sampler s) noexcept;

/// One grasp of the pool: where the gripper starts and how it moves.
struct GraspCandidate {
  Pose start;                 ///< gripper frame at the start, object frame
  Real theta1_open = Real(0); ///< initial finger configuration, rad
  Real theta2_open = Real(0);
  Real max_advance = Real(0); ///< m; the palm never passes the centroid
  bool fixed_standoff = false;  ///< 3-D small, pinch twin: do not advance (max_advance = 0)
  bool pinch_twin = false;      ///< the pinch twin of the candidate before it (see above)
  Sampler sampler = Sampler::kSphere;
  std::uint16_t index = 0;    ///< position in the pool
};

struct PoolParams {
  Real sphere_step = Real(0.5235987755982988);     ///< rad (30 deg)
  std::uint32_t sphere_rolls = 4;                   ///< >= 1
  Real cylinder_step = Real(0.5235987755982988);   ///< rad (30 deg)
  Real cylinder_axial_step = Real(0.02);           ///< m
  Real circle_step = Real(0.17453292519943295);    ///< rad (10 deg)
  Real small_rate_factor = Real(2);                 ///< >= 1
  Real clearance = Real(0.01);                      ///< m, >= 0
  bool pinch_twins = true;  ///< add the pinch twins (see above); off: the paper's pool
  Real standoff = Real(0);  ///< m, 3-D small palm-to-centroid distance; 0 = auto:
                            ///< knuckle_height + proximal_length (the centroid at
                            ///< the height of the straight finger's distal joint),
                            ///< each candidate followed by its pinch twin; a given
                            ///< standoff adds no 3-D small twins
};

/// Fills `out` with the pool for `object`. Errors: kInvalidArgument (a step
/// <= 0 or > pi, rolls = 0, factor < 1, bad gripper), kCapacityExceeded (the
/// pool does not fit, or needs more than 65,535 candidates; *count then holds
/// the size it needs (above 65,536 latitude rings the sphere's area over
/// step^2: an estimate; above 65,535 candidates without the pinch twins, the
/// count without them), SIZE_MAX when above 1e18 or what size_t holds, and
/// nothing is meaningful in
/// out; the size without twins is found in closed form first, so a pool of
/// more than 65,535 candidates costs no loop, and a smaller one runs the
/// samplers, which count past out.size without writing), kInvalidArgument also for an ObjectFrame class outside the enum,
/// with a part that is not finite, or with axes that are no rotation
/// (is_rotation(); analyse_object() gives a right-handed orthonormal frame).
/// O(pool size).
Status generate_pool(const ObjectFrame& object, const GripperModel& gripper,
                     const PoolParams& params, Span<GraspCandidate> out,
                     std::size_t* count) noexcept;

}  // namespace slicegrasp
