// slicegrasp/gripper/gripper_client.hpp — the host-side driver of one gripper node.
//
// Why it exists: between a plan (joint angles per finger) and the bus there is
// a protocol to walk: discover the node, check its protocol version, supervise
// its heartbeat, home it, enable it, command the tendons, decide when the grasp
// has settled, read back the joint angles, and stop it whatever happens.
//
// Explicit state machine (state()):
//   kDisconnected --connect()--> kDiscovering --VERSION ok--> kConfiguring
//   (FAULT_RESET if needed, DISABLE, HOME, read the four encoder zeros)
//   --> kEnabling --heartbeat ENABLED--> kReady --execute()--> kExecuting
//   --> kReady (result) ; any --node heartbeat lost / node FAULT--> kFault ;
//   quick_stop() --> kStopped. A state command or a parameter read is retried
//   at most `retries` times, `request_timeout` each; VERSION_REQ is repeated
//   until connect()'s deadline, and nothing in connect() waits past it. On a
//   lossy bus raise `retries`: with a fraction q of the frames lost each way,
//   one attempt of a parameter read fails with p = 1 - (1 - q)^2, a given read
//   with p^(retries+1) (q = 0.1: 1.3e-3 at the default 3).
//
// Heartbeat supervision: the node's heartbeat (10 Hz) must arrive within
// node_timeout (default 0.6 s) or the client enters kFault (node lost).
// The client sends its own heartbeat every heartbeat_period while connected
// (set_heartbeat(false) stops it: used to test the node's watchdog), and the
// tendon command every command_period while executing.
//
// Joint angles: theta = open angle + wrap(raw - zero raw) * 2 pi / 16384, the
// zero raw read after HOME (which the client sends with the fingers open); the
// zeros read back must lie within 4 counts of the streamed encoder counts, or
// HOME is sent again (a lost HOME frame would leave stale zeros).
// A plan's target per finger becomes a POSITION command on the tendon:
// x = tendon_displacement() (slicegrasp/tendon.hpp: r1 (theta1 - open1) +
// r2 (theta2 - open2)) + margin: the margin makes the
// finger press on the object (it stops at contact, pulling at most max tension).
//
// Host code: no heap; not thread-safe (one thread calls everything); all
// waits are bounded by the caller's timeouts. A wait whose time is up, and the
// supervision before it calls the node lost, first read the frames already
// queued (at most 4,096 of them, sending the host heartbeat meanwhile), so an
// answer or a heartbeat that arrived while the calling thread was not
// scheduled is not mistaken for a lost one. Limits: a heartbeat read from the
// queue counts as of its reading time (frames carry no timestamp on this
// clock), and a host that stays slower than the bus is not cured by it.
#pragma once
#include <cstdint>

#include "slicegrasp/gripper.hpp"
#include "slicegrasp/hal/can.hpp"
#include "slicegrasp/hal/clock.hpp"
#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace gripper {

enum class ClientState : std::uint8_t {
  kDisconnected, kDiscovering, kConfiguring, kEnabling, kReady, kExecuting, kFault, kStopped
};
const char* to_string(ClientState s) noexcept;

enum class ClientError : std::uint8_t {
  kOk = 0,
  kTimeout,          ///< a request got no answer after all retries, or execute() did not settle
  kVersionMismatch,  ///< the node speaks another protocol major (or an older minor)
  kNodeLost,         ///< node heartbeat missing for node_timeout
  kNodeFault,        ///< the node reports FAULT (faults() says which)
  kRejected,         ///< the node rejected a command (heartbeat last_reject says why)
  kBus,              ///< the CAN transceiver failed (network down, bus-off, ...)
  kInvalidArgument,  ///< a target outside the joint limits, or not connected
  kStopped           ///< quick_stop() was called
};
const char* to_string(ClientError e) noexcept;

/// The client's settings. config_problem() names the first one outside its
/// range; connect() then sends nothing and returns kInvalidArgument
/// (failure() says which field and its range). disable() needs only node_id
/// and retries in range, quick_stop() only node_id, so that no other field
/// keeps a stop from going out.
struct ClientConfig {
  std::uint8_t node_id = 1;  ///< the node to drive, 1..SGP_NODE_ID_MAX (3)
  int retries = 3;           ///< extra attempts per request, 0..kMaxRetries
  std::int64_t request_timeout_ns = 300000000;  ///< per attempt, ns, > 0 (> 2 node heartbeat periods)
  std::int64_t heartbeat_period_ns = 100000000;  ///< the host heartbeat, ns, > 0
  std::int64_t command_period_ns = 10000000;     ///< tendon commands while executing, ns, > 0
  std::int64_t node_timeout_ns = 600000000;  ///< ns, > 0; 6 heartbeat periods: a loaded host must not cry wolf
  double margin_m = 0.0015;          ///< tendon beyond the planned angles (press on the object), m, finite, >= 0
  double max_velocity_mps = 0.05;    ///< per tendon command, m/s, 1e-5..0.65535 (the protocol's field)
  double max_tension_n = 30.0;       ///< per tendon command, N, 0.01..655.35 (the field; node hard limit: parameter 5)
  std::int64_t settle_ns = 150000000;  ///< both fingers stopped (not MOVING) this long = done, ns, >= 0
};

/// The most extra attempts a request may make (a larger count only postpones
/// a timeout, and `retries + 1` must not overflow).
constexpr int kMaxRetries = 1000;  // config_problem() names it in its message

/// Null when every field of `c` is in its range; otherwise a static string
/// naming the first field that is not and the range it must lie in (for
/// example "ClientConfig::retries must be 0..1000").
const char* config_problem(const ClientConfig& c) noexcept;

/// Everything the client counts (monotonic since construction).
struct ClientCounters {
  sgp_e2e_receiver encoder[2];   ///< per finger: ok / lost / wrong CRC / ...
  sgp_e2e_receiver grasp, heartbeat, fault;
  std::uint64_t encoder_frames = 0, motor_frames = 0, fault_frames = 0, other_frames = 0;
  std::uint64_t decode_errors = 0, retries = 0, timeouts = 0, node_lost = 0, send_errors = 0;
  std::uint64_t foreign_frames = 0;  ///< frames of other node ids
  std::uint64_t e2e_rejections_seen = 0;  ///< node heartbeats reporting commands it rejected for E2E
};

struct ExecuteResult {
  double theta[2][2] = {{0, 0}, {0, 0}};  ///< final joint angles, rad [finger][proximal, distal]
  std::uint8_t grasp[2] = {0, 0};         ///< sgp_grasp_state per finger
  bool contact[2] = {false, false};       ///< stopped before the target while closing
  bool stalled[2] = {false, false};       ///< pulling at max tension without motion
  double tendon_target_m[2] = {0, 0};
  double duration_s = 0;
  /// Time from the first tendon command to the first encoder frame whose angle
  /// differs from the start by >= 2 counts, s (-1: never seen).
  double first_motion_latency_s = -1;
};

class GripperClient {
 public:
  GripperClient(const GripperModel& g, const ClientConfig& c, hal::CanTransceiver& can,
                hal::Clock& clock) noexcept;
  // One client per node connection (failure() may point into this object).
  GripperClient(const GripperClient&) = delete;
  GripperClient& operator=(const GripperClient&) = delete;

  /// Discovery, version check, FAULT_RESET / DISABLE, HOME, zeros, ENABLE.
  /// Returns by `timeout_ns` (ns from the call; <= 0: no time) plus about
  /// 1 ms (the client's polling slice) and the reading of what is queued then
  /// (at most two reads of 4,096 frames; microseconds on an idle host): no
  /// wait and no retry of its steps starts past that deadline, and the step
  /// still unanswered then fails (failure() names it, with " (connect
  /// timeout)" when it timed out at the deadline). VERSION_REQ is repeated
  /// until the deadline; the other requests are also bounded by `retries`.
  /// Precondition: the fingers are open (HOME takes this pose as the reference).
  ClientError connect(std::int64_t timeout_ns) noexcept;
  /// Closes to the planned angles `theta[finger][joint]` and waits until both
  /// fingers have settled (or timeout). Precondition: state kReady.
  /// Settled: GRASP frames sent after the command say no finger is MOVING for
  /// settle_ns, and a node heartbeat sent after that began says ENABLED with
  /// no fault (outside ENABLED the node reports AT_TARGET). An EMCY (FAULT
  /// frame) during the run ends it with kNodeFault at once. kInvalidArgument,
  /// with nothing sent, for angles outside the joint limits or a tendon
  /// command the protocol cannot carry (setpoint beyond +-32.767 mm,
  /// max_velocity_mps above 0.65535, max_tension_n above 655.35; failure()
  /// says so). `timeout_ns` up to INT64_MAX (no limit).
  ClientError execute(const double theta[2][2], std::int64_t timeout_ns, ExecuteResult* out) noexcept;
  /// Opens both fingers (tendon position 0) and waits until settled.
  ClientError open_fingers(std::int64_t timeout_ns) noexcept;
  /// Sends QUICK_STOP (three times, no waiting for an answer): always possible.
  ClientError quick_stop() noexcept;
  /// Sends DISABLE and waits for the node to report DISABLED: up to
  /// retries + 1 times, timeout_ns / (retries + 1) each. timeout_ns <= 0: sends
  /// it retries + 1 times without waiting (kTimeout, unless frames already
  /// queued show the node DISABLED).
  ClientError disable(std::int64_t timeout_ns) noexcept;

  /// Receives and handles frames for `wait_ns`, sends due heartbeats; returns
  /// the first problem seen meanwhile (kNodeLost / kNodeFault when supervision
  /// trips, kBus when the transceiver failed), kOk otherwise. Always waits the
  /// whole time.
  ClientError service(std::int64_t wait_ns) noexcept;
  void set_heartbeat(bool on) noexcept { heartbeat_on_ = on; }

  ClientState state() const noexcept { return state_; }
  const ClientCounters& counters() const noexcept { return c_; }
  /// Last node heartbeat fields.
  std::uint8_t node_state() const noexcept { return node_state_; }
  std::uint16_t node_faults() const noexcept { return node_faults_; }
  std::uint8_t last_reject() const noexcept { return last_reject_; }
  std::uint16_t last_fault_code() const noexcept { return last_fault_code_; }
  const sgp_version& version() const noexcept { return version_; }
  /// Latest decoded joint angle (rad) and its raw count.
  double joint(int finger, int j) const noexcept;
  std::uint16_t raw(int finger, int j) const noexcept { return raw_[finger & 1][j & 1]; }
  std::int64_t node_heartbeat_age_ns() const noexcept;
  /// Which step of the last failed connect() failed ("" after a success), or
  /// the configuration's problem (config_problem()); valid until the next
  /// connect() or the client's end.
  const char* failure() const noexcept { return failure_; }

 private:
  bool send(const sgp_frame& f) noexcept;
  bool send_state(std::uint8_t command) noexcept;
  bool pack_tendon(int finger, std::uint8_t mode, double setpoint, sgp_frame* f) noexcept;
  bool send_tendon(int finger, std::uint8_t mode, double setpoint) noexcept;
  void handle(const hal::CanFrame& f) noexcept;
  template <typename Pred>
  bool wait_for(Pred pred, std::int64_t timeout_ns) noexcept;
  // Handles the frames already queued, without waiting, until stop() (at most kDrainFrames).
  template <typename Stop>
  void read_queued(Stop stop) noexcept;
  void send_heartbeat_if_due(std::int64_t now) noexcept;
  // `wait_ns`, cut to what is left before request_deadline_ns_ (<= 0: none left).
  std::int64_t bounded(std::int64_t wait_ns) noexcept;
  bool past_deadline() noexcept;
  // connect()'s steps, against request_deadline_ns_.
  ClientError connect_steps() noexcept;
  bool request_state(std::uint8_t command, std::uint8_t want_state) noexcept;
  bool read_param(std::uint16_t index, float* value) noexcept;
  ClientError supervise(std::int64_t now) noexcept;
  ClientError run_tendons(const double target[2], std::int64_t timeout_ns, ExecuteResult* out) noexcept;

  GripperModel g_;
  ClientConfig cfg_;
  hal::CanTransceiver& can_;
  hal::Clock& clock_;
  ClientState state_ = ClientState::kDisconnected;
  ClientCounters c_;
  bool heartbeat_on_ = true;
  std::int64_t next_heartbeat_ns_ = 0, last_node_hb_ns_ = 0;
  sgp_e2e_sender tx_state_{0}, tx_tendon_[2] = {{0}, {0}}, tx_hb_{0}, tx_param_{0};
  bool have_version_ = false, have_hb_ = false;
  sgp_version version_{};
  std::uint8_t node_state_ = SGP_NODE_BOOT, last_reject_ = 0, rejected_ = 0;
  std::uint16_t node_faults_ = 0, last_fault_code_ = 0;
  std::uint16_t raw_[2][2] = {{0, 0}, {0, 0}};
  std::uint16_t zero_[2][2] = {{0, 0}, {0, 0}};
  std::uint64_t encoder_seq_[2] = {0, 0};
  std::uint8_t grasp_[2] = {0, 0};
  bool stalled_[2] = {false, false};
  std::uint64_t grasp_seq_ = 0, hb_seq_ = 0;
  bool param_pending_ = false, param_done_ = false;
  std::uint16_t param_index_ = 0;
  sgp_param_resp param_resp_{};
  const char* failure_ = "";
  const char* config_problem_ = nullptr;  // config_problem() of the configuration
  static constexpr std::int64_t kNoDeadline = INT64_MAX;
  // Frames a wait reads from the queue, without waiting, once its time is up:
  // 4,096, about 1.7 s of the node's traffic at its default rates (2 x 1 kHz
  // encoders, 2 x 200 Hz motor, 50 Hz grasp, 10 Hz heartbeat). The host
  // heartbeat goes out meanwhile when due, for the node's watchdog.
  static constexpr int kDrainFrames = 4096;
  char failure_buf_[96] = {};
  // Set by connect() for its duration: no request waits or retries past it.
  std::int64_t request_deadline_ns_ = kNoDeadline;
};

}  // namespace gripper
}  // namespace slicegrasp
