// canlog/log_stats.hpp — what a log says about the gripper: counts, gaps, E2E faults, decoded samples.
//
// Why it exists: the recorder (`slicegrasp log IFACE`) and the offline decoder
// (`slicegrasp log decode`) must count the same way, so both feed every frame
// through one LogStats. It decodes with firmware_proto (the single source of
// truth for ids and layouts) and never re-defines a layout.
//
// Per frame, add():
//  * counts frames per CAN id (data, remote, error and FD frames counted apart),
//    earliest and latest receive time per id (rates), in integer microseconds;
//    frames stamped earlier than the one before are counted (out_of_order());
//  * protocol frames (ids 0x020..0x07F, node 1..3): node ids seen; VERSION
//    frames (protocol and firmware version per node); PARAM_RESP of the
//    read-only encoder zeros (parameters 9..12, set by HOME) as calibration;
//  * E2E-protected commands: one sgp_e2e_receiver per id (max delta 3, the
//    node's default) classifies the frame (ok / some lost / wrong CRC /
//    repeated / wrong sequence); frames of the right id but wrong DLC are
//    counted as decode errors (once) and not decoded; frames the check
//    refuses are decoded (Decoded::usable false) but feed nothing below;
//  * ENCODER_F0/F1: the 8-bit sample counter per (node, finger): a step of 1 is
//    contiguous, 0 a repeat, k > 1 a gap of k - 1 missing samples (a loss of
//    256 samples or more in a row aliases: it is then undercounted by a
//    multiple of 256); sensor flag counts per joint;
//  * returns the decoded encoder / motor sample for CSV and plots.
// Angles: sensor angle = raw * 2 pi / 16384 rad (0..2 pi); joint angle =
// open angle of default_gripper() + wrap(raw - zero) * 2 pi / 16384, where
// wrap() maps to -8192..8191 counts, only once this node's zeros were seen in
// the log (the host reads them after HOME).
// Several interfaces in one log (candump -l any): everything above is kept
// per interface (bus), so two grippers that are both node 1 on can0 and can1
// do not break each other's E2E sequence or sample counter.
// Host code; not thread-safe (one per log); O(1) per frame after an id is seen
// (O(interfaces) to find the frame's bus).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "candump_line.hpp"
#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace canlog {

inline constexpr double kRadPerCount = 6.283185307179586 / 16384.0;

/// A count difference wrapped into -8192..8191 (the shorter way round the circle).
int wrap_counts(int d) noexcept;

struct IdCount {
  std::uint64_t frames = 0;
  std::int64_t first_us = 0, last_us = 0;  ///< earliest and latest receive time (us since the epoch)
};

/// Sample-counter continuity of one finger's encoder stream.
struct SampleStream {
  std::uint64_t frames = 0;
  std::uint64_t gaps = 0;      ///< places where the counter jumped by more than 1
  std::uint64_t missing = 0;   ///< samples missing in those gaps
  std::uint64_t repeated = 0;  ///< counter unchanged
  /// Frames of this stream the E2E check refused (not in `frames`): each
  /// arrived, but its sample is unusable and falls in a gap when it was not
  /// a repeat, so `missing` minus these is at least what never arrived.
  std::uint64_t refused = 0;
  std::uint64_t flagged[2] = {0, 0};  ///< frames with any sensor flag set, per joint
  bool have_last = false;
  std::uint8_t last = 0;
};

struct NodeInfo {
  bool have_version = false;
  sgp_version version{};
  bool have_zero[2][2] = {{false, false}, {false, false}};
  std::uint16_t zero[2][2] = {{0, 0}, {0, 0}};
  bool calibrated() const noexcept {
    return have_zero[0][0] && have_zero[0][1] && have_zero[1][0] && have_zero[1][1];
  }
};

/// What add() decoded from one frame.
struct Decoded {
  enum Kind { kNone, kEncoder, kMotor } kind = kNone;
  int bus = 0;  ///< index of the frame's interface in LogStats::buses()
  std::uint8_t node = 0, finger = 0;
  sgp_encoder encoder{};
  sgp_motor motor{};
  sgp_e2e_class e2e = SGP_E2E_NOT_PROTECTED;
  /// false when the E2E check refused the frame (wrong CRC, repeated, out of
  /// sequence): the protocol says not to use it, so LogStats and the plot skip
  /// it; the CSV still lists it with its class.
  bool usable = true;
  bool joint_valid = false;     ///< node calibrated: joint_rad is meaningful
  double sensor_rad[2] = {0, 0};
  double joint_rad[2] = {0, 0};
};

class LogStats {
 public:
  LogStats();
  /// Accounts one frame and decodes it; see the file comment.
  Decoded add(const LogFrame& f);

  std::uint64_t total() const noexcept { return total_; }
  std::uint64_t data_frames() const noexcept { return data_; }
  std::uint64_t rtr_frames() const noexcept { return rtr_; }
  std::uint64_t error_frames() const noexcept { return err_; }
  std::uint64_t fd_frames() const noexcept { return fd_; }
  std::uint64_t decode_errors() const noexcept { return decode_errors_; }
  /// The interfaces seen, in order of their first frame; every map below is
  /// keyed by (index in this list, ...): a log of several buses (candump -l
  /// any) keeps each bus's E2E counters, sample streams and nodes apart.
  const std::vector<std::string>& buses() const noexcept { return buses_; }
  /// Frames per (bus, id key) (see id_key()).
  const std::map<std::pair<int, std::string>, IdCount>& by_id() const noexcept { return by_id_; }
  /// E2E receivers per (bus, protocol id) (standard ids only).
  const std::map<std::pair<int, std::uint16_t>, sgp_e2e_receiver>& e2e() const noexcept { return e2e_; }
  /// Sample streams keyed (bus, node * 2 + finger).
  const std::map<std::pair<int, int>, SampleStream>& streams() const noexcept { return streams_; }
  /// Nodes keyed (bus, node id).
  const std::map<std::pair<int, int>, NodeInfo>& nodes() const noexcept { return nodes_; }
  /// "" for a log of one interface, else the bus's interface name and a space
  /// (the prefix of its lines in the summary and of its keys in the JSON).
  std::string label(int bus) const;
  /// Earliest and latest receive time of all frames (us since the epoch; 0 before the first).
  std::int64_t first_us() const noexcept { return first_us_; }
  std::int64_t last_us() const noexcept { return last_us_; }
  double first_s() const noexcept { return static_cast<double>(first_us_) * 1e-6; }
  /// Frames stamped earlier than the frame before them (a log put together
  /// from several, or a clock step): the span still runs from the earliest
  /// to the latest stamp.
  std::uint64_t out_of_order() const noexcept { return out_of_order_; }
  /// Frames the kernel dropped before the logger read them, as candump -d's
  /// DROPCOUNT lines in the log report them (the recorder's own count of
  /// socket drops goes to its sidecar instead).
  void add_kernel_drops(std::uint64_t n) noexcept { kernel_drops_ += n; ++drop_reports_; }
  std::uint64_t kernel_drops() const noexcept { return kernel_drops_; }
  std::uint64_t drop_reports() const noexcept { return drop_reports_; }

  /// "0x024" (standard), "0x12345678x" (extended), "err:0x00000004" (error
  /// class), with "rtr:" / "fd:" prefixes for remote and FD frames.
  static std::string id_key(const LogFrame& f);

 private:
  std::uint64_t total_ = 0, data_ = 0, rtr_ = 0, err_ = 0, fd_ = 0, decode_errors_ = 0, out_of_order_ = 0;
  int bus_of(const std::string& iface);
  std::vector<std::string> buses_;
  std::map<std::pair<int, std::string>, IdCount> by_id_;
  std::map<std::pair<int, std::uint16_t>, sgp_e2e_receiver> e2e_;
  std::map<std::pair<int, int>, SampleStream> streams_;
  std::map<std::pair<int, int>, NodeInfo> nodes_;
  std::int64_t first_us_ = 0, last_us_ = 0, prev_us_ = 0;
  std::uint64_t kernel_drops_ = 0, drop_reports_ = 0;
};

}  // namespace canlog
}  // namespace slicegrasp
