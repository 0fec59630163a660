// gripper_node.cpp — the node firmware's logic (see gripper_node.hpp).
#include "slicegrasp/node/gripper_node.hpp"

#include <cstring>

namespace slicegrasp {
namespace node {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;
constexpr std::int64_t kGraspPeriodNs = 20000000;  // 50 Hz
constexpr std::int64_t kQuickStopBrakeNs = 200000000;

float clampf(float v, float lo, float hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }
float absf(float v) noexcept { return v < 0 ? -v : v; }
std::int64_t period_ns(float hz) noexcept { return static_cast<std::int64_t>(1e9f / hz); }

bool finite(float v) noexcept { return v - v == 0.0f; }  // false for NaN and +-inf

bool finite_reading(const hal::MotorReading& r) noexcept {
  return finite(r.spool_angle_rad) && finite(r.spool_velocity_rad_s) && finite(r.current_a) &&
         finite(r.temperature_c) && finite(r.supply_v);
}

constexpr std::uint8_t kBadEncoderFlags = SGP_ENC_PARITY | SGP_ENC_MAGNET_LOW | SGP_ENC_MAGNET_HIGH | SGP_ENC_STALE;

sgp_frame to_sgp(const hal::CanFrame& f) noexcept {
  sgp_frame s;
  s.id = static_cast<std::uint16_t>(f.id);
  s.len = f.len;
  std::memcpy(s.data, f.data, 8);
  return s;
}

}  // namespace

GripperNode::GripperNode(const NodeConfig& config, hal::CanTransceiver& can, hal::TendonMotor& motor0,
                         hal::TendonMotor& motor1, hal::JointEncoders& encoders,
                         hal::Clock& clock) noexcept
    : cfg_(config), can_(can), motor_{&motor0, &motor1}, enc_(encoders), clock_(clock) {
  valid_ = config.node_id >= SGP_NODE_ID_MIN && config.node_id <= SGP_NODE_ID_MAX &&
           config.spool_radius_m > 0.0f;
  for (auto& r : rx_) sgp_e2e_init(&r, 3);
  enter(SGP_NODE_BOOT, SGP_BOOT_POWER_ON);
}

sgp_e2e_receiver* GripperNode::receiver(std::uint8_t cmd) noexcept {
  switch (cmd) {
    case SGP_CMD_STATE: return &rx_[0];
    case SGP_CMD_TENDON_F0: return &rx_[1];
    case SGP_CMD_TENDON_F1: return &rx_[2];
    case SGP_CMD_HOST_HEARTBEAT: return &rx_[3];
    case SGP_CMD_PARAM_WRITE: return &rx_[4];
    case SGP_CMD_PARAM_READ: return &rx_[5];
    default: return nullptr;
  }
}

void GripperNode::enter(std::uint8_t state, std::uint8_t boot_reason) noexcept {
  state_ = state;
  for (int f = 0; f < 2; ++f) {
    fingers_[f].mode = SGP_MODE_IDLE;
    fingers_[f].setpoint = 0.0f;
    fingers_[f].integral = 0.0f;
  }
  if (state == SGP_NODE_BOOT) {
    boot_reason_ = boot_reason;
    for (auto& r : rx_) sgp_e2e_init(&r, static_cast<std::uint8_t>(params_.e2e_max_delta));
  }
  if (state == SGP_NODE_ENABLED) last_valid_rx_ns_ = clock_.now_ns();
  if (state == SGP_NODE_QUICK_STOP) quick_stop_ns_ = clock_.now_ns();
  if (state != SGP_NODE_ENABLED && state != SGP_NODE_QUICK_STOP)
    for (int k = 0; k < 2; ++k) unpower(k);
}

void GripperNode::step() noexcept {
  if (!valid_) return;
  const std::int64_t now = clock_.now_ns();
  if (state_ == SGP_NODE_BOOT) {
    send_version(boot_reason_);
    // faults stay latched through REBOOT: only FAULT_RESET clears them
    state_ = faults_ != 0 ? SGP_NODE_FAULT : SGP_NODE_DISABLED;
    next_heartbeat_ns_ = now;
  }
  hal::CanFrame f;
  for (int i = 0; i < 256 && can_.receive(&f, 0) == hal::Status::kOk; ++i) handle(f);

  // watchdog
  if ((state_ == SGP_NODE_ENABLED || state_ == SGP_NODE_QUICK_STOP) &&
      now - last_valid_rx_ns_ > static_cast<std::int64_t>(params_.watchdog_s * 1e9f)) {
    ++counters_.watchdog_trips;
    raise_fault(SGP_FAULT_WATCHDOG, SGP_EMCY_WATCHDOG, SGP_ERRREG_GENERIC | SGP_ERRREG_COMMUNICATION,
                0, static_cast<std::uint16_t>((now - last_valid_rx_ns_) / 1000000));
  }
  const float dt = last_control_ns_ == 0 ? 0.001f : static_cast<float>(now - last_control_ns_) * 1e-9f;
  last_control_ns_ = now;
  control(now, clampf(dt, 0.0f, 0.01f));
  telemetry(now);
}

void GripperNode::handle(const hal::CanFrame& hf) noexcept {
  std::uint8_t node = 0, cmd = 0;
  if (hf.extended || !sgp_split_id(static_cast<std::uint16_t>(hf.id), &node, &cmd) ||
      node != cfg_.node_id) {
    ++counters_.rx_other;
    return;
  }
  ++counters_.rx_frames;
  const sgp_frame f = to_sgp(hf);
  if (sgp_cmd_length(cmd) != f.len) {
    ++counters_.rx_decode_errors;
    reject(SGP_REJECT_DECODE);
    return;
  }
  if (sgp_e2e_receiver* r = receiver(cmd)) {
    const std::uint32_t lost_before = r->lost;
    const sgp_e2e_class c = sgp_e2e_check(r, &f);
    counters_.e2e_lost += r->lost - lost_before;
    if (!sgp_e2e_accepted(c)) {
      ++counters_.e2e_rejected;
      reject(SGP_REJECT_E2E);
      return;
    }
  }
  switch (cmd) {
    case SGP_CMD_STATE: handle_state(f); break;
    case SGP_CMD_TENDON_F0: case SGP_CMD_TENDON_F1: handle_tendon(f); break;
    case SGP_CMD_HOST_HEARTBEAT: {
      sgp_host_heartbeat hb;
      if (sgp_unpack_host_heartbeat(&f, &hb) != SGP_OK) {
        ++counters_.rx_decode_errors;
        reject(SGP_REJECT_DECODE);
      } else {
        last_valid_rx_ns_ = clock_.now_ns();
      }
      break;
    }
    case SGP_CMD_PARAM_WRITE: handle_param_write(f); break;
    case SGP_CMD_PARAM_READ: handle_param_read(f); break;
    case SGP_CMD_VERSION_REQ: send_version(SGP_BOOT_ON_REQUEST); break;
    default: break;  // node-to-host ids (another node impersonating us): ignored
  }
}

void GripperNode::reject(std::uint8_t reason) noexcept {
  ++counters_.commands_rejected;
  ++rejected_;
  last_reject_ = reason;
}

void GripperNode::handle_state(const sgp_frame& f) noexcept {
  sgp_state_cmd m;
  if (sgp_unpack_state_cmd(&f, &m) != SGP_OK) {
    ++counters_.rx_decode_errors;
    reject(SGP_REJECT_DECODE);
    return;
  }
  switch (m.command) {
    case SGP_STATE_CMD_ENABLE:
      if (state_ == SGP_NODE_DISABLED && faults_ == 0) enter(SGP_NODE_ENABLED, 0);
      else if (state_ != SGP_NODE_ENABLED) reject(SGP_REJECT_WRONG_STATE);
      break;
    case SGP_STATE_CMD_DISABLE:
      if (state_ == SGP_NODE_ENABLED || state_ == SGP_NODE_QUICK_STOP || state_ == SGP_NODE_DISABLED)
        enter(SGP_NODE_DISABLED, 0);
      else reject(SGP_REJECT_WRONG_STATE);
      break;
    case SGP_STATE_CMD_QUICK_STOP:
      if (state_ == SGP_NODE_ENABLED) enter(SGP_NODE_QUICK_STOP, 0);
      else if (state_ != SGP_NODE_QUICK_STOP && state_ != SGP_NODE_FAULT) reject(SGP_REJECT_WRONG_STATE);
      break;  // in FAULT the motors are already unpowered: nothing to do, not an error
    case SGP_STATE_CMD_FAULT_RESET:
      if (state_ != SGP_NODE_FAULT) {
        reject(SGP_REJECT_WRONG_STATE);
      } else if (cause_persists()) {
        reject(SGP_REJECT_FAULT_ACTIVE);  // stays in FAULT, faults latched
      } else {
        faults_ = 0;
        fingers_[0].bad_reads[0] = fingers_[0].bad_reads[1] = 0;
        fingers_[1].bad_reads[0] = fingers_[1].bad_reads[1] = 0;
        enter(SGP_NODE_DISABLED, 0);
        sgp_fault cleared{sgp_e2e_next(&tx_fault_), SGP_EMCY_NONE, 0, 0, 0};
        sgp_frame out;
        if (sgp_pack_fault(cfg_.node_id, &cleared, &out) == SGP_OK) send(out);
      }
      break;
    case SGP_STATE_CMD_HOME:
      if (state_ != SGP_NODE_DISABLED) {
        reject(SGP_REJECT_WRONG_STATE);
      } else {
        for (int i = 0; i < hal::kEncoderCount; ++i) params_.zero_raw[i] = last_sample_.raw[i];
        for (int k = 0; k < 2; ++k) fingers_[k].home_angle = reading_[k].spool_angle_rad;
      }
      break;
    case SGP_STATE_CMD_REBOOT: enter(SGP_NODE_BOOT, SGP_BOOT_REBOOT_CMD); break;
    default: reject(SGP_REJECT_DECODE); break;
  }
}

void GripperNode::handle_tendon(const sgp_frame& f) noexcept {
  sgp_tendon_cmd m;
  std::uint8_t k = 0;
  if (sgp_unpack_tendon_cmd(&f, &k, &m) != SGP_OK) {
    ++counters_.rx_decode_errors;
    reject(SGP_REJECT_DECODE);
    return;
  }
  if (state_ != SGP_NODE_ENABLED) {
    reject(SGP_REJECT_WRONG_STATE);
    return;
  }
  if (m.max_tension_n > params_.max_tension_n + 1e-3f ||
      m.max_velocity_mps > params_.max_velocity_mps + 1e-6f ||
      (m.mode == SGP_MODE_VELOCITY && absf(m.setpoint) > m.max_velocity_mps + 1e-6f)) {
    reject(SGP_REJECT_RANGE);
    return;
  }
  last_valid_rx_ns_ = clock_.now_ns();
  Finger& fi = fingers_[k];
  if (fi.mode != m.mode || fi.setpoint != m.setpoint) fi.command_ns = last_valid_rx_ns_;
  if (fi.mode != m.mode) fi.integral = 0.0f;
  fi.mode = m.mode;
  fi.setpoint = m.setpoint;
  fi.max_velocity = m.max_velocity_mps;
  fi.max_tension = m.max_tension_n;
}

bool GripperNode::param_value(std::uint16_t index, float* v) const noexcept {
  switch (index) {
    case SGP_PARAM_WATCHDOG_S: *v = params_.watchdog_s; return true;
    case SGP_PARAM_ENCODER_RATE_HZ: *v = params_.encoder_rate_hz; return true;
    case SGP_PARAM_MOTOR_RATE_HZ: *v = params_.motor_rate_hz; return true;
    case SGP_PARAM_HEARTBEAT_RATE_HZ: *v = params_.heartbeat_rate_hz; return true;
    case SGP_PARAM_MAX_TENSION_N: *v = params_.max_tension_n; return true;
    case SGP_PARAM_MAX_VELOCITY_MPS: *v = params_.max_velocity_mps; return true;
    case SGP_PARAM_POSITION_KP: *v = params_.position_kp_per_s; return true;
    case SGP_PARAM_POSITION_TOL_M: *v = params_.position_tol_m; return true;
    case SGP_PARAM_ZERO_RAW_F0P: case SGP_PARAM_ZERO_RAW_F0D:
    case SGP_PARAM_ZERO_RAW_F1P: case SGP_PARAM_ZERO_RAW_F1D:
      *v = static_cast<float>(params_.zero_raw[index - SGP_PARAM_ZERO_RAW_F0P]);
      return true;
    case SGP_PARAM_E2E_MAX_DELTA: *v = params_.e2e_max_delta; return true;
    case SGP_PARAM_ENCODER_FAULT_READS: *v = params_.encoder_fault_reads; return true;
    default: return false;
  }
}

std::uint8_t GripperNode::set_param(std::uint16_t index, float v) noexcept {
  struct Range { float lo, hi; float* dst; bool whole = false; };
  Range r{0, 0, nullptr};
  switch (index) {
    case SGP_PARAM_WATCHDOG_S: r = {0.01f, 10.0f, &params_.watchdog_s}; break;
    case SGP_PARAM_ENCODER_RATE_HZ: r = {1.0f, 1000.0f, &params_.encoder_rate_hz}; break;
    case SGP_PARAM_MOTOR_RATE_HZ: r = {1.0f, 1000.0f, &params_.motor_rate_hz}; break;
    case SGP_PARAM_HEARTBEAT_RATE_HZ: r = {1.0f, 100.0f, &params_.heartbeat_rate_hz}; break;
    case SGP_PARAM_MAX_TENSION_N: r = {0.1f, 600.0f, &params_.max_tension_n}; break;
    case SGP_PARAM_MAX_VELOCITY_MPS: r = {0.001f, 0.6f, &params_.max_velocity_mps}; break;
    case SGP_PARAM_POSITION_KP: r = {1.0f, 1000.0f, &params_.position_kp_per_s}; break;
    case SGP_PARAM_POSITION_TOL_M: r = {1e-6f, 1e-3f, &params_.position_tol_m}; break;
    case SGP_PARAM_E2E_MAX_DELTA: r = {1.0f, 14.0f, &params_.e2e_max_delta, true}; break;
    case SGP_PARAM_ENCODER_FAULT_READS: r = {1.0f, 1000.0f, &params_.encoder_fault_reads, true}; break;
    case SGP_PARAM_ZERO_RAW_F0P: case SGP_PARAM_ZERO_RAW_F0D:
    case SGP_PARAM_ZERO_RAW_F1P: case SGP_PARAM_ZERO_RAW_F1D:
      return SGP_PARAM_READ_ONLY;
    default: return SGP_PARAM_UNKNOWN;
  }
  if (state_ != SGP_NODE_DISABLED && state_ != SGP_NODE_BOOT) return SGP_PARAM_WRONG_STATE;
  if (!(v >= r.lo && v <= r.hi)) return SGP_PARAM_OUT_OF_RANGE;
  // a count is used as an integer: a fraction would be answered OK, used cut
  // down and read back as written
  if (r.whole && v != static_cast<float>(static_cast<int>(v))) return SGP_PARAM_OUT_OF_RANGE;
  *r.dst = v;
  if (index == SGP_PARAM_E2E_MAX_DELTA)
    for (auto& x : rx_) x.max_delta = static_cast<std::uint8_t>(v);
  return SGP_PARAM_OK;
}

void GripperNode::handle_param_write(const sgp_frame& f) noexcept {
  sgp_param_write m;
  if (sgp_unpack_param_write(&f, &m) != SGP_OK) {
    ++counters_.rx_decode_errors;
    reject(SGP_REJECT_DECODE);
    return;
  }
  const std::uint8_t st = set_param(m.index, m.value);
  if (st != SGP_PARAM_OK) reject(st == SGP_PARAM_WRONG_STATE ? SGP_REJECT_WRONG_STATE : SGP_REJECT_RANGE);
  send_param(m.index, st);
}

void GripperNode::handle_param_read(const sgp_frame& f) noexcept {
  sgp_param_read m;
  if (sgp_unpack_param_read(&f, &m) != SGP_OK) {
    ++counters_.rx_decode_errors;
    reject(SGP_REJECT_DECODE);
    return;
  }
  float v = 0;
  send_param(m.index, param_value(m.index, &v) ? SGP_PARAM_OK : SGP_PARAM_UNKNOWN);
}

void GripperNode::send_param(std::uint16_t index, std::uint8_t status) noexcept {
  sgp_param_resp r{index, status, 0.0f};
  (void)param_value(index, &r.value);
  sgp_frame out;
  if (sgp_pack_param_resp(cfg_.node_id, &r, &out) == SGP_OK) send(out);
}

void GripperNode::send_version(std::uint8_t reason) noexcept {
  sgp_version v{SGP_PROTOCOL_MAJOR, SGP_PROTOCOL_MINOR,
                {cfg_.firmware[0], cfg_.firmware[1], cfg_.firmware[2]}, cfg_.hardware,
                cfg_.node_id, reason};
  sgp_frame out;
  if (sgp_pack_version(cfg_.node_id, &v, &out) == SGP_OK) send(out);
}

bool GripperNode::cause_persists() const noexcept {
  // The causes of the latched faults only, judged on the latest control
  // cycle's readings (control() runs in FAULT too): a sensor that glitches now
  // and then without latching anything must not block the reset of, say, a
  // watchdog fault. The watchdog's cause ends with the command asking for it.
  for (int k = 0; k < 2; ++k) {
    const std::uint16_t bit = k == 0 ? SGP_FAULT_ENCODER_F0 : SGP_FAULT_ENCODER_F1;
    if ((faults_ & bit) == 0) continue;
    if (!encoder_read_ok_) return true;
    if ((last_sample_.flags[2 * k] | last_sample_.flags[2 * k + 1]) & kBadEncoderFlags) return true;
  }
  return (faults_ & SGP_FAULT_MOTOR) != 0 && (!motor_read_ok_[0] || !motor_read_ok_[1]);
}

// A driver that refuses 0 A keeps its previous current (TendonMotor's
// contract): the separate disable path is all that is left.
void GripperNode::unpower(int k) noexcept {
  if (motor_[k]->set_current(0.0f) != hal::Status::kOk) (void)motor_[k]->disable();
}

void GripperNode::raise_fault(std::uint16_t bit, std::uint16_t emcy, std::uint8_t errreg,
                              std::uint8_t source, std::uint16_t detail) noexcept {
  const bool fresh = (faults_ & bit) == 0;
  faults_ = static_cast<std::uint16_t>(faults_ | bit);
  // in BOOT (motors unpowered) the node still sends VERSION first; the next
  // step then goes to FAULT because a fault is latched
  if (state_ != SGP_NODE_FAULT && state_ != SGP_NODE_BOOT) enter(SGP_NODE_FAULT, 0);
  if (!fresh) return;
  sgp_fault m{sgp_e2e_next(&tx_fault_), emcy, errreg, source, detail};
  sgp_frame out;
  if (sgp_pack_fault(cfg_.node_id, &m, &out) == SGP_OK) send(out);
}

float GripperNode::current_limit(int k) noexcept {
  const float kt = motor_[k]->torque_constant_nm_per_a();
  const float hw = motor_[k]->current_limit_a();
  const float tension = fingers_[k].max_tension > 0 ? fingers_[k].max_tension : params_.max_tension_n;
  const float lim = kt > 0 ? tension * cfg_.spool_radius_m / kt : 0.0f;
  return lim < hw ? lim : hw;
}

void GripperNode::control(std::int64_t now, float dt) noexcept {
  ++counters_.control_cycles;
  // sensors
  hal::EncoderSample s;
  encoder_read_ok_ = enc_.read(&s) == hal::Status::kOk;
  if (encoder_read_ok_) {
    last_sample_ = s;
    ++sample_counter_;
  } else {
    // no fresh reading: the angles sent are the last ones, flagged STALE, and
    // the read counts as a bad read of every sensor (N in a row latch a fault)
    ++counters_.encoder_read_failures;
    for (int i = 0; i < hal::kEncoderCount; ++i)
      last_sample_.flags[i] = static_cast<std::uint8_t>(last_sample_.flags[i] | SGP_ENC_STALE);
    s = last_sample_;
  }
  for (int i = 0; i < hal::kEncoderCount; ++i) {
    std::uint16_t& bad = fingers_[i / 2].bad_reads[i % 2];
    if (s.flags[i] & kBadEncoderFlags) {
      ++counters_.encoder_bad_reads;
      if (bad < 65535u) ++bad;
      if (bad >= static_cast<std::uint16_t>(params_.encoder_fault_reads))
        raise_fault(i < 2 ? SGP_FAULT_ENCODER_F0 : SGP_FAULT_ENCODER_F1, SGP_EMCY_SENSOR,
                    SGP_ERRREG_GENERIC | SGP_ERRREG_MANUFACTURER, static_cast<std::uint8_t>(1 + i / 2),
                    static_cast<std::uint16_t>(i << 8 | s.flags[i]));
    } else {
      bad = 0;
    }
  }
  for (int k = 0; k < 2; ++k) {
    Finger& fi = fingers_[k];
    FingerStatus& st = finger_[k];
    hal::MotorReading& rd = reading_[k];
    motor_read_ok_[k] = motor_[k]->read(&rd) == hal::Status::kOk && finite_reading(rd);
    if (!motor_read_ok_[k]) {
      // a failed read, or NaN / inf in it (which would pass every clamp below)
      unpower(k);
      raise_fault(SGP_FAULT_MOTOR, SGP_EMCY_SOFTWARE, SGP_ERRREG_GENERIC, static_cast<std::uint8_t>(1 + k), 0);
      continue;
    }
    const float x = cfg_.spool_radius_m * (rd.spool_angle_rad - fi.home_angle);
    const float v = cfg_.spool_radius_m * rd.spool_velocity_rad_s;
    float amps = 0.0f;
    const float ilim = current_limit(k);
    std::uint8_t mode = fi.mode;
    float vmax = fi.max_velocity;
    float vstar = 0.0f;
    if (state_ == SGP_NODE_QUICK_STOP) {
      // brake to rest with the velocity loop, then unpower
      mode = now - quick_stop_ns_ < kQuickStopBrakeNs ? SGP_MODE_VELOCITY : SGP_MODE_IDLE;
      vmax = params_.max_velocity_mps;
    } else if (state_ != SGP_NODE_ENABLED) {
      mode = SGP_MODE_IDLE;
    }
    if (mode == SGP_MODE_POSITION || mode == SGP_MODE_VELOCITY) {
      vstar = mode == SGP_MODE_POSITION ? params_.position_kp_per_s * (fi.setpoint - x)
                                        : (state_ == SGP_NODE_QUICK_STOP ? 0.0f : fi.setpoint);
      vstar = clampf(vstar, -vmax, vmax);
      const float err = vstar - v;
      // anti-windup: integrate only while the output is not saturated in that direction
      const float trial = cfg_.velocity_kp_a_per_mps * err + cfg_.velocity_ki_a_per_m * (fi.integral + err * dt);
      if (trial < ilim && trial > -ilim) fi.integral += err * dt;
      amps = clampf(cfg_.velocity_kp_a_per_mps * err + cfg_.velocity_ki_a_per_m * fi.integral, -ilim, ilim);
    } else if (mode == SGP_MODE_TENSION) {
      const float kt = motor_[k]->torque_constant_nm_per_a();
      amps = kt > 0 ? fi.setpoint * cfg_.spool_radius_m / kt : 0.0f;
      if (v > fi.max_velocity) amps -= cfg_.velocity_kp_a_per_mps * (v - fi.max_velocity);
      amps = clampf(amps, -ilim, ilim);
    }
    if (mode == SGP_MODE_IDLE) fi.integral = 0.0f;
    if (motor_[k]->set_current(amps) != hal::Status::kOk) {
      // the driver keeps its previous current: nothing may keep driving on it
      motor_read_ok_[k] = false;
      unpower(k);
      raise_fault(SGP_FAULT_MOTOR, SGP_EMCY_SOFTWARE, SGP_ERRREG_GENERIC, static_cast<std::uint8_t>(1 + k), 1);
    }

    // grasp state (Robotiq gOBJ semantics) and stall
    const bool moving = absf(v) > cfg_.moving_threshold_mps;
    if (moving || now - fi.command_ns < cfg_.settle_ns) fi.last_moving_ns = now;
    const bool still = now - fi.last_moving_ns >= cfg_.settle_ns;
    std::uint8_t g = SGP_GRASP_AT_TARGET;
    if (fi.mode == SGP_MODE_POSITION && state_ == SGP_NODE_ENABLED) {
      const float e = fi.setpoint - x;
      if (absf(e) <= params_.position_tol_m && still) g = SGP_GRASP_AT_TARGET;
      else if (!still) g = SGP_GRASP_MOVING;
      else g = e > 0 ? SGP_GRASP_CONTACT_CLOSING : SGP_GRASP_CONTACT_OPENING;
    } else if ((fi.mode == SGP_MODE_VELOCITY || fi.mode == SGP_MODE_TENSION) && state_ == SGP_NODE_ENABLED) {
      g = !still ? SGP_GRASP_MOVING : (fi.setpoint >= 0 ? SGP_GRASP_CONTACT_CLOSING : SGP_GRASP_CONTACT_OPENING);
    }
    st.mode = fi.mode;
    st.setpoint = fi.setpoint;
    st.position_m = x;
    st.velocity_mps = v;
    st.current_a = rd.current_a;
    st.grasp = g;
    st.stalled = still && ilim > 0 && absf(amps) >= cfg_.stall_current_fraction * ilim;
  }
}

void GripperNode::telemetry(std::int64_t now) noexcept {
  sgp_frame out;
  if (now >= next_encoder_ns_) {
    next_encoder_ns_ = (now - next_encoder_ns_ > kNsPerS ? now : next_encoder_ns_) + period_ns(params_.encoder_rate_hz);
    for (int k = 0; k < 2; ++k) {
      sgp_encoder e{sgp_e2e_next(&tx_enc_[k]),
                    {last_sample_.raw[2 * k], last_sample_.raw[2 * k + 1]},
                    {last_sample_.flags[2 * k], last_sample_.flags[2 * k + 1]},
                    sample_counter_};
      if (sgp_pack_encoder(cfg_.node_id, static_cast<std::uint8_t>(k), &e, &out) == SGP_OK) send(out);
    }
  }
  if (now >= next_motor_ns_) {
    next_motor_ns_ = (now - next_motor_ns_ > kNsPerS ? now : next_motor_ns_) + period_ns(params_.motor_rate_hz);
    for (int k = 0; k < 2; ++k) {
      sgp_motor m{clampf(finger_[k].position_m, -0.032768f, 0.032767f),
                  clampf(finger_[k].velocity_mps, -0.32768f, 0.32767f),
                  clampf(reading_[k].current_a, -32.768f, 32.767f),
                  clampf(reading_[k].temperature_c, -128.0f, 127.0f),
                  clampf(reading_[k].supply_v, 0.0f, 25.5f)};
      if (sgp_pack_motor(cfg_.node_id, static_cast<std::uint8_t>(k), &m, &out) == SGP_OK) send(out);
    }
  }
  if (now >= next_grasp_ns_) {
    next_grasp_ns_ = now + kGraspPeriodNs;
    sgp_grasp g{sgp_e2e_next(&tx_grasp_), {finger_[0].grasp, finger_[1].grasp},
                {static_cast<std::uint8_t>(finger_[0].stalled), static_cast<std::uint8_t>(finger_[1].stalled)}};
    if (sgp_pack_grasp(cfg_.node_id, &g, &out) == SGP_OK) send(out);
  }
  if (now >= next_heartbeat_ns_) {
    next_heartbeat_ns_ = now + period_ns(params_.heartbeat_rate_hz);
    sgp_node_heartbeat hb{sgp_e2e_next(&tx_hb_), state_, faults_, {fingers_[0].mode, fingers_[1].mode},
                          rejected_, last_reject_};
    if (sgp_pack_node_heartbeat(cfg_.node_id, &hb, &out) == SGP_OK) send(out);
  }
}

void GripperNode::send(const sgp_frame& f) noexcept {
  hal::CanFrame c;
  c.id = f.id;
  c.len = f.len;
  std::memcpy(c.data, f.data, 8);
  if (can_.send(c, 0) == hal::Status::kOk) ++counters_.tx_frames;
  else ++counters_.tx_failed;
}

}  // namespace node
}  // namespace slicegrasp
