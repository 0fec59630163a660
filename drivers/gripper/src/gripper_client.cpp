// gripper_client.cpp — the host-side gripper driver (see gripper_client.hpp).
#include "slicegrasp/gripper/gripper_client.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include "slicegrasp/tendon.hpp"

namespace slicegrasp {
namespace gripper {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kLsb = 2 * kPi / SGP_ENCODER_COUNTS;
constexpr int kHomeToleranceCounts = 4;  // resting open finger: noise and quantisation only

// Same major; a node's minor at least the host's (a newer minor only adds).
bool protocol_compatible(unsigned major, unsigned minor) {
  const unsigned host_minor = SGP_PROTOCOL_MINOR;
  return major == SGP_PROTOCOL_MAJOR && minor + 1 > host_minor;
}

int wrap_counts(int d) {
  d %= static_cast<int>(SGP_ENCODER_COUNTS);
  if (d >= 8192) d -= 16384;
  if (d < -8192) d += 16384;
  return d;
}
}  // namespace

const char* to_string(ClientState s) noexcept {
  switch (s) {
    case ClientState::kDisconnected: return "disconnected";
    case ClientState::kDiscovering: return "discovering";
    case ClientState::kConfiguring: return "configuring";
    case ClientState::kEnabling: return "enabling";
    case ClientState::kReady: return "ready";
    case ClientState::kExecuting: return "executing";
    case ClientState::kFault: return "fault";
    case ClientState::kStopped: return "stopped";
  }
  return "?";
}

const char* to_string(ClientError e) noexcept {
  switch (e) {
    case ClientError::kOk: return "ok";
    case ClientError::kTimeout: return "timeout";
    case ClientError::kVersionMismatch: return "protocol version mismatch";
    case ClientError::kNodeLost: return "node heartbeat lost";
    case ClientError::kNodeFault: return "node in FAULT";
    case ClientError::kRejected: return "command rejected by the node";
    case ClientError::kBus: return "CAN bus error";
    case ClientError::kInvalidArgument: return "invalid argument";
    case ClientError::kStopped: return "quick-stopped";
  }
  return "?";
}

static_assert(kMaxRetries == 1000 && SGP_NODE_ID_MAX == 3u, "config_problem()'s messages state these limits");

namespace {
const char* node_id_problem(const ClientConfig& c) noexcept {
  return c.node_id < 1 || c.node_id > SGP_NODE_ID_MAX ? "ClientConfig::node_id must be 1..3" : nullptr;
}
const char* retries_problem(const ClientConfig& c) noexcept {
  return c.retries < 0 || c.retries > kMaxRetries ? "ClientConfig::retries must be 0..1000" : nullptr;
}
}  // namespace

const char* config_problem(const ClientConfig& c) noexcept {
  if (const char* p = node_id_problem(c)) return p;
  if (const char* p = retries_problem(c)) return p;
  if (c.request_timeout_ns <= 0) return "ClientConfig::request_timeout_ns must be > 0";
  if (c.heartbeat_period_ns <= 0) return "ClientConfig::heartbeat_period_ns must be > 0";
  if (c.command_period_ns <= 0) return "ClientConfig::command_period_ns must be > 0";
  if (c.node_timeout_ns <= 0) return "ClientConfig::node_timeout_ns must be > 0";
  if (!(c.margin_m >= 0) || !std::isfinite(c.margin_m)) return "ClientConfig::margin_m must be finite and >= 0 m";
  // the TENDON command's fields: 1..65535 steps of 1e-5 m/s and of 0.01 N
  if (!(c.max_velocity_mps >= 1e-5 && c.max_velocity_mps <= 0.65535)) {
    return "ClientConfig::max_velocity_mps must be 1e-5..0.65535 m/s (the TENDON command's field)";
  }
  if (!(c.max_tension_n >= 0.01 && c.max_tension_n <= 655.35)) {
    return "ClientConfig::max_tension_n must be 0.01..655.35 N (the TENDON command's field)";
  }
  if (c.settle_ns < 0) return "ClientConfig::settle_ns must be >= 0";
  return nullptr;
}

GripperClient::GripperClient(const GripperModel& g, const ClientConfig& c, hal::CanTransceiver& can,
                             hal::Clock& clock) noexcept
    : g_(g), cfg_(c), can_(can), clock_(clock), config_problem_(config_problem(c)) {
  for (auto& r : c_.encoder) sgp_e2e_init(&r, 3);
  sgp_e2e_init(&c_.grasp, 3);
  sgp_e2e_init(&c_.heartbeat, 3);
  sgp_e2e_init(&c_.fault, 3);
}

double GripperClient::joint(int f, int j) const noexcept {
  const double open = j == 0 ? static_cast<double>(g_.finger.open_proximal)
                             : static_cast<double>(g_.finger.open_distal);
  return open + wrap_counts(int(raw_[f & 1][j & 1]) - int(zero_[f & 1][j & 1])) * kLsb;
}

std::int64_t GripperClient::node_heartbeat_age_ns() const noexcept {
  return have_hb_ ? clock_.now_ns() - last_node_hb_ns_ : -1;
}

bool GripperClient::send(const sgp_frame& f) noexcept {
  hal::CanFrame c;
  c.id = f.id;
  c.len = f.len;
  std::memcpy(c.data, f.data, 8);
  if (can_.send(c, 2000000) == hal::Status::kOk) return true;
  ++c_.send_errors;
  return false;
}

bool GripperClient::send_state(std::uint8_t command) noexcept {
  sgp_state_cmd m{sgp_e2e_next(&tx_state_), command};
  sgp_frame f;
  return sgp_pack_state_cmd(cfg_.node_id, &m, &f) == SGP_OK && send(f);
}

bool GripperClient::pack_tendon(int finger, std::uint8_t mode, double setpoint, sgp_frame* f) noexcept {
  // the alive counter is taken only when sent: a check must not skip one
  sgp_e2e_sender tx = tx_tendon_[finger];
  sgp_tendon_cmd m{sgp_e2e_next(&tx), mode, static_cast<float>(setpoint), static_cast<float>(cfg_.max_velocity_mps),
                   static_cast<float>(cfg_.max_tension_n)};
  return sgp_pack_tendon_cmd(cfg_.node_id, static_cast<std::uint8_t>(finger), &m, f) == SGP_OK;
}

bool GripperClient::send_tendon(int finger, std::uint8_t mode, double setpoint) noexcept {
  sgp_frame f;
  if (!pack_tendon(finger, mode, setpoint, &f)) return false;
  (void)sgp_e2e_next(&tx_tendon_[finger]);
  return send(f);
}

void GripperClient::handle(const hal::CanFrame& hf) noexcept {
  std::uint8_t node = 0, cmd = 0;
  if (hf.extended || !sgp_split_id(static_cast<std::uint16_t>(hf.id), &node, &cmd)) {
    ++c_.other_frames;
    return;
  }
  if (node != cfg_.node_id) {
    ++c_.foreign_frames;
    return;
  }
  sgp_frame f;
  f.id = static_cast<std::uint16_t>(hf.id);
  f.len = hf.len;
  std::memcpy(f.data, hf.data, 8);
  switch (cmd) {
    case SGP_CMD_ENCODER_F0: case SGP_CMD_ENCODER_F1: {
      const int k = cmd - SGP_CMD_ENCODER_F0;
      if (!sgp_e2e_accepted(sgp_e2e_check(&c_.encoder[k], &f))) return;
      sgp_encoder e;
      if (sgp_unpack_encoder(&f, nullptr, &e) != SGP_OK) { ++c_.decode_errors; return; }
      raw_[k][0] = e.raw[0];
      raw_[k][1] = e.raw[1];
      ++encoder_seq_[k];
      ++c_.encoder_frames;
      return;
    }
    case SGP_CMD_GRASP: {
      if (!sgp_e2e_accepted(sgp_e2e_check(&c_.grasp, &f))) return;
      sgp_grasp g;
      if (sgp_unpack_grasp(&f, &g) != SGP_OK) { ++c_.decode_errors; return; }
      for (int k = 0; k < 2; ++k) {
        grasp_[k] = g.state[k];
        stalled_[k] = g.stalled[k] != 0;
      }
      ++grasp_seq_;
      return;
    }
    case SGP_CMD_NODE_HEARTBEAT: {
      if (!sgp_e2e_accepted(sgp_e2e_check(&c_.heartbeat, &f))) return;
      sgp_node_heartbeat h;
      if (sgp_unpack_node_heartbeat(&f, &h) != SGP_OK) { ++c_.decode_errors; return; }
      node_state_ = h.state;
      node_faults_ = h.faults;
      last_reject_ = h.last_reject;
      rejected_ = h.rejected;
      last_node_hb_ns_ = clock_.now_ns();
      have_hb_ = true;
      ++hb_seq_;
      return;
    }
    case SGP_CMD_FAULT: {
      if (!sgp_e2e_accepted(sgp_e2e_check(&c_.fault, &f))) return;
      sgp_fault x;
      if (sgp_unpack_fault(&f, &x) != SGP_OK) { ++c_.decode_errors; return; }
      last_fault_code_ = x.code;
      ++c_.fault_frames;
      return;
    }
    case SGP_CMD_VERSION: {
      sgp_version v;
      if (sgp_unpack_version(&f, &v) != SGP_OK) { ++c_.decode_errors; return; }
      version_ = v;
      have_version_ = true;
      return;
    }
    case SGP_CMD_PARAM_RESP: {
      sgp_param_resp r;
      if (sgp_unpack_param_resp(&f, &r) != SGP_OK) { ++c_.decode_errors; return; }
      if (param_pending_ && r.index == param_index_) {
        param_resp_ = r;
        param_done_ = true;
      }
      return;
    }
    case SGP_CMD_MOTOR_F0: case SGP_CMD_MOTOR_F1: ++c_.motor_frames; return;
    default: ++c_.other_frames; return;  // host-to-node ids (another host): ignored
  }
}

template <typename Stop>
void GripperClient::read_queued(Stop stop) noexcept {
  for (int n = 0; n < kDrainFrames && !stop(); ++n) {
    hal::CanFrame f;
    if (can_.receive(&f, 0) != hal::Status::kOk) return;
    handle(f);
    // a slow host may read for a while: the node's watchdog still gets its heartbeat
    if ((n & 63) == 63) send_heartbeat_if_due(clock_.now_ns());
  }
}

void GripperClient::send_heartbeat_if_due(std::int64_t now) noexcept {
  if (heartbeat_on_ && state_ != ClientState::kDisconnected && now >= next_heartbeat_ns_) {
    next_heartbeat_ns_ = now + cfg_.heartbeat_period_ns;
    sgp_host_heartbeat h{sgp_e2e_next(&tx_hb_), 1};
    sgp_frame f;
    if (sgp_pack_host_heartbeat(cfg_.node_id, &h, &f) == SGP_OK) (void)send(f);
  }
}

ClientError GripperClient::supervise(std::int64_t now) noexcept {
  send_heartbeat_if_due(now);
  if (have_hb_ && now - last_node_hb_ns_ > cfg_.node_timeout_ns && state_ != ClientState::kDisconnected &&
      state_ != ClientState::kDiscovering) {
    // The heartbeat may be queued behind frames that came while this thread
    // was not scheduled: read what is queued before calling the node lost.
    const std::uint64_t seq = hb_seq_;
    if (state_ != ClientState::kFault) read_queued([&] { return hb_seq_ != seq; });
    if (hb_seq_ == seq) {
      if (state_ != ClientState::kFault) ++c_.node_lost;
      state_ = ClientState::kFault;
      return ClientError::kNodeLost;
    }
  }
  if (have_hb_ && node_state_ == SGP_NODE_FAULT &&
      (state_ == ClientState::kReady || state_ == ClientState::kExecuting || state_ == ClientState::kEnabling)) {
    state_ = ClientState::kFault;
    return ClientError::kNodeFault;
  }
  return ClientError::kOk;
}

ClientError GripperClient::service(std::int64_t wait_ns) noexcept {
  const std::int64_t deadline = clock_.now_ns() + wait_ns;
  ClientError result = ClientError::kOk;
  std::int64_t now = clock_.now_ns();
  for (;;) {
    hal::CanFrame f;
    const std::int64_t left = deadline - now;
    const hal::Status s = can_.receive(&f, left > 0 ? (left < 2000000 ? left : 2000000) : 0);
    if (s == hal::Status::kOk) handle(f);
    now = clock_.now_ns();  // one clock read per frame
    const ClientError e = supervise(now);
    if (e != ClientError::kOk && result == ClientError::kOk) result = e;
    // network down / bus-off: keep servicing until the deadline (the driver reconnects)
    if (s != hal::Status::kOk && s != hal::Status::kTimeout && result == ClientError::kOk) result = ClientError::kBus;
    if (now >= deadline) return result;
  }
}

template <typename Pred>
bool GripperClient::wait_for(Pred pred, std::int64_t timeout_ns) noexcept {
  const std::int64_t deadline = hal::deadline_after(clock_.now_ns(), timeout_ns);
  while (!pred()) {
    if (clock_.now_ns() >= deadline) {
      read_queued(pred);
      return pred();
    }
    if (service(1000000) != ClientError::kOk && state_ == ClientState::kFault) return pred();
  }
  return true;
}

std::int64_t GripperClient::bounded(std::int64_t wait_ns) noexcept {
  const std::int64_t left = request_deadline_ns_ - clock_.now_ns();
  return wait_ns < left ? wait_ns : left;
}

bool GripperClient::past_deadline() noexcept { return clock_.now_ns() >= request_deadline_ns_; }

bool GripperClient::request_state(std::uint8_t command, std::uint8_t want) noexcept {
  for (int attempt = 0; attempt <= cfg_.retries; ++attempt) {
    if (past_deadline()) break;
    const std::int64_t wait = bounded(cfg_.request_timeout_ns);
    if (attempt > 0) ++c_.retries;
    const std::uint64_t seq = hb_seq_;
    send_state(command);
    // the state must be seen in a heartbeat sent after the command
    if (wait_for([&] { return hb_seq_ > seq + 1 || (hb_seq_ > seq && node_state_ == want); }, wait) &&
        node_state_ == want)
      return true;
  }
  ++c_.timeouts;
  return false;
}

bool GripperClient::read_param(std::uint16_t index, float* value) noexcept {
  for (int attempt = 0; attempt <= cfg_.retries; ++attempt) {
    if (past_deadline()) break;
    const std::int64_t wait = bounded(cfg_.request_timeout_ns);
    if (attempt > 0) ++c_.retries;
    param_pending_ = true;
    param_done_ = false;
    param_index_ = index;
    sgp_param_read m{sgp_e2e_next(&tx_param_), index};
    sgp_frame f;
    if (sgp_pack_param_read(cfg_.node_id, &m, &f) != SGP_OK) return false;
    send(f);
    if (wait_for([&] { return param_done_; }, wait)) {
      param_pending_ = false;
      if (param_resp_.status != SGP_PARAM_OK) return false;
      *value = param_resp_.value;
      return true;
    }
  }
  param_pending_ = false;
  ++c_.timeouts;
  return false;
}

ClientError GripperClient::connect(std::int64_t timeout_ns) noexcept {
  if (config_problem_ != nullptr) {
    failure_ = config_problem_;
    return ClientError::kInvalidArgument;
  }
  const std::int64_t now = clock_.now_ns();
  const std::int64_t t = timeout_ns > 0 ? timeout_ns : 0;
  request_deadline_ns_ = hal::deadline_after(now, t);  // saturates at kNoDeadline
  const ClientError e = connect_steps();
  if ((e == ClientError::kTimeout || e == ClientError::kNodeLost) && past_deadline()) {
    std::snprintf(failure_buf_, sizeof failure_buf_, "%s (connect timeout)", failure_);
    failure_ = failure_buf_;
  }
  request_deadline_ns_ = kNoDeadline;
  return e;
}

ClientError GripperClient::connect_steps() noexcept {
  state_ = ClientState::kDiscovering;
  have_version_ = false;
  // what the node said before (perhaps before it was lost) is no answer now,
  // and a node that restarted counts its alive counters from 0 again
  have_hb_ = false;
  for (auto& r : c_.encoder) sgp_e2e_resync(&r);
  sgp_e2e_resync(&c_.grasp);
  sgp_e2e_resync(&c_.heartbeat);
  sgp_e2e_resync(&c_.fault);
  node_state_ = SGP_NODE_BOOT;
  node_faults_ = 0;
  bool found = false;
  while (!found && !past_deadline()) {
    sgp_frame f;
    sgp_pack_version_req(cfg_.node_id, &f);
    send(f);
    found = wait_for([&] { return have_version_; }, bounded(cfg_.request_timeout_ns));
    if (!found) ++c_.retries;
  }
  if (!found) {
    ++c_.timeouts;
    state_ = ClientState::kDisconnected;
    failure_ = "no VERSION answer";
    return ClientError::kTimeout;
  }
  if (!protocol_compatible(version_.protocol_major, version_.protocol_minor)) {
    state_ = ClientState::kDisconnected;
    failure_ = "protocol version mismatch";
    return ClientError::kVersionMismatch;
  }
  state_ = ClientState::kConfiguring;
  next_heartbeat_ns_ = 0;
  if (!wait_for([&] { return have_hb_; }, bounded(cfg_.node_timeout_ns))) {
    failure_ = "no node heartbeat";
    return ClientError::kNodeLost;
  }
  if (node_state_ == SGP_NODE_FAULT && !request_state(SGP_STATE_CMD_FAULT_RESET, SGP_NODE_DISABLED)) {
    failure_ = "FAULT_RESET did not reach DISABLED";
    return ClientError::kNodeFault;
  }
  if (node_state_ != SGP_NODE_DISABLED && !request_state(SGP_STATE_CMD_DISABLE, SGP_NODE_DISABLED)) {
    failure_ = "DISABLE did not reach DISABLED";
    return ClientError::kTimeout;
  }
  // HOME has no state change to observe: the zero counts read back must match
  // the encoders of the resting, open fingers (a lost HOME frame leaves old zeros)
  bool homed = false;
  for (int attempt = 0; attempt <= cfg_.retries && !homed && !past_deadline(); ++attempt) {
    if (attempt > 0) ++c_.retries;
    const std::uint8_t rejected_before = rejected_;
    send_state(SGP_STATE_CMD_HOME);
    const std::int64_t settle = bounded(50000000);
    service(settle > 0 ? settle : 0);
    if (rejected_ != rejected_before) {
      failure_ = "HOME rejected";
      return ClientError::kRejected;
    }
    homed = true;
    for (int i = 0; i < 4; ++i) {
      float v = 0;
      if (!read_param(static_cast<std::uint16_t>(SGP_PARAM_ZERO_RAW_F0P + i), &v)) {
        failure_ = "no answer to the encoder zero reads";
        return ClientError::kTimeout;
      }
      if (!(v >= 0.0f && v < static_cast<float>(SGP_ENCODER_COUNTS))) {  // NaN too
        failure_ = "an encoder zero read back is not a count 0..16383";
        return ClientError::kRejected;
      }
      zero_[i / 2][i % 2] = static_cast<std::uint16_t>(v);
      if (std::abs(wrap_counts(int(raw_[i / 2][i % 2]) - int(zero_[i / 2][i % 2]))) > kHomeToleranceCounts)
        homed = false;
    }
  }
  if (!homed) {
    failure_ = "encoder zeros after HOME do not match the open fingers";
    return ClientError::kTimeout;
  }
  state_ = ClientState::kEnabling;
  if (!request_state(SGP_STATE_CMD_ENABLE, SGP_NODE_ENABLED)) {
    failure_ = "ENABLE did not reach ENABLED";
    return ClientError::kTimeout;
  }
  state_ = ClientState::kReady;
  failure_ = "";
  return ClientError::kOk;
}

ClientError GripperClient::run_tendons(const double target[2], std::int64_t timeout_ns,
                                       ExecuteResult* out) noexcept {
  for (int k = 0; k < 2; ++k) {
    sgp_frame f;
    if (!pack_tendon(k, SGP_MODE_POSITION, target[k], &f)) {
      // never "done" with commands the node cannot have received
      failure_ = "tendon command outside the protocol's fields (setpoint +-32.767 mm, max velocity 0.65535 m/s, "
                 "max tension 655.35 N)";
      return ClientError::kInvalidArgument;
    }
  }
  const std::int64_t t0 = clock_.now_ns();
  const std::int64_t deadline = hal::deadline_after(t0, timeout_ns);
  state_ = ClientState::kExecuting;
  const std::uint16_t start_raw[2] = {raw_[0][0], raw_[1][0]};
  std::int64_t next_cmd = 0, settled_since = -1;
  std::uint64_t hb_at_settle = 0;
  const std::uint64_t grasp_start = grasp_seq_, faults_start = c_.fault_frames;
  std::uint8_t rejected_before = rejected_;
  while (clock_.now_ns() < deadline) {
    if (rejected_ != rejected_before) {
      // an E2E rejection (a lost-frame gap beyond max delta) heals with the next
      // command; any other reason (range, state, decode) ends the execution
      if (last_reject_ != SGP_REJECT_E2E) {
        state_ = ClientState::kReady;
        return ClientError::kRejected;
      }
      ++c_.e2e_rejections_seen;
      rejected_before = rejected_;
    }
    const std::int64_t now = clock_.now_ns();
    if (now >= next_cmd) {
      next_cmd = now + cfg_.command_period_ns;
      for (int k = 0; k < 2; ++k) send_tendon(k, SGP_MODE_POSITION, target[k]);
    }
    const ClientError e = service(1000000);
    if (e != ClientError::kOk) return e;
    if (state_ == ClientState::kStopped) return ClientError::kStopped;
    if (c_.fault_frames != faults_start && last_fault_code_ != SGP_EMCY_NONE) {
      // an EMCY: the node is in FAULT, whether or not a heartbeat said so yet
      state_ = ClientState::kFault;
      return ClientError::kNodeFault;
    }
    if (out && out->first_motion_latency_s < 0)
      for (int k = 0; k < 2; ++k)
        if (std::abs(wrap_counts(int(raw_[k][0]) - int(start_raw[k]))) >= 2)
          out->first_motion_latency_s = static_cast<double>(clock_.now_ns() - t0) * 1e-9;
    // settled: grasp frames sent after the command (5 of them) say nobody is MOVING
    const bool fresh = grasp_seq_ > grasp_start + 5;
    const bool still = fresh && grasp_[0] != SGP_GRASP_MOVING && grasp_[1] != SGP_GRASP_MOVING;
    if (!still) {
      settled_since = -1;
    } else if (settled_since < 0) {
      settled_since = clock_.now_ns();
      hb_at_settle = hb_seq_;
    }
    // Outside ENABLED the node reports every finger AT_TARGET: only a node
    // heartbeat sent after the settling began, saying ENABLED with no fault,
    // makes "not MOVING" mean "settled" (a fault with its heartbeats lost
    // must not look like a finished grasp).
    const bool node_ok = hb_seq_ > hb_at_settle && node_state_ == SGP_NODE_ENABLED && node_faults_ == 0;
    if (settled_since >= 0 && clock_.now_ns() - settled_since >= cfg_.settle_ns && node_ok) {
      state_ = ClientState::kReady;
      if (out) {
        for (int k = 0; k < 2; ++k) {
          for (int j = 0; j < 2; ++j) out->theta[k][j] = joint(k, j);
          out->grasp[k] = grasp_[k];
          out->contact[k] = grasp_[k] == SGP_GRASP_CONTACT_CLOSING;
          out->stalled[k] = stalled_[k];
          out->tendon_target_m[k] = target[k];
        }
        out->duration_s = static_cast<double>(clock_.now_ns() - t0) * 1e-9;
      }
      return ClientError::kOk;
    }
  }
  state_ = ClientState::kReady;
  ++c_.timeouts;
  return ClientError::kTimeout;
}

ClientError GripperClient::execute(const double theta[2][2], std::int64_t timeout_ns,
                                   ExecuteResult* out) noexcept {
  if (state_ != ClientState::kReady) return ClientError::kInvalidArgument;
  const FingerModel& fm = g_.finger;
  double target[2];
  for (int k = 0; k < 2; ++k) {
    const double t1 = theta[k][0], t2 = theta[k][1];
    if (!fm.proximal_limits.contains(t1) || !fm.distal_limits.contains(t2)) return ClientError::kInvalidArgument;
    target[k] = static_cast<double>(tendon_displacement(g_, static_cast<Real>(t1), static_cast<Real>(t2))) +
                cfg_.margin_m;
  }
  if (out) *out = ExecuteResult{};
  return run_tendons(target, timeout_ns, out);
}

ClientError GripperClient::open_fingers(std::int64_t timeout_ns) noexcept {
  if (state_ != ClientState::kReady) return ClientError::kInvalidArgument;
  const double target[2] = {0.0, 0.0};
  return run_tendons(target, timeout_ns, nullptr);
}

ClientError GripperClient::quick_stop() noexcept {
  // an emergency stop needs only the node id: no other field may keep it from going out
  if (const char* p = node_id_problem(cfg_)) {
    failure_ = p;
    return ClientError::kInvalidArgument;
  }
  for (int i = 0; i < 3; ++i) send_state(SGP_STATE_CMD_QUICK_STOP);
  state_ = ClientState::kStopped;
  return ClientError::kOk;
}

ClientError GripperClient::disable(std::int64_t timeout_ns) noexcept {
  // needs the node id and the retry count (which divides the time); no other field may keep it from going out
  const char* p = node_id_problem(cfg_);
  if (p == nullptr) p = retries_problem(cfg_);
  if (p != nullptr) {
    failure_ = p;
    return ClientError::kInvalidArgument;
  }
  ClientConfig saved = cfg_;
  cfg_.request_timeout_ns = timeout_ns / (cfg_.retries + 1);
  const bool ok = request_state(SGP_STATE_CMD_DISABLE, SGP_NODE_DISABLED);
  cfg_ = saved;
  if (ok) state_ = ClientState::kConfiguring;
  return ok ? ClientError::kOk : ClientError::kTimeout;
}

}  // namespace gripper
}  // namespace slicegrasp
