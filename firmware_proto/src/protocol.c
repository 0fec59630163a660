/* protocol.c — pack/unpack of every gripper frame, the CRC and the E2E receiver.
 * C99, no heap, no library calls: builds unchanged for the node firmware. */
#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"

#include <string.h>

/* ---- ids ---------------------------------------------------------------- */

static const int8_t k_len[SGP_CMD_COUNT] = {
    SGP_LEN_STATE,       SGP_LEN_FAULT,          SGP_LEN_TENDON,         SGP_LEN_TENDON,
    SGP_LEN_ENCODER,     SGP_LEN_ENCODER,        SGP_LEN_GRASP,          SGP_LEN_NODE_HEARTBEAT,
    SGP_LEN_HOST_HEARTBEAT, SGP_LEN_MOTOR,       SGP_LEN_MOTOR,          SGP_LEN_PARAM_WRITE,
    SGP_LEN_PARAM_READ,  SGP_LEN_PARAM_RESP,     SGP_LEN_VERSION_REQ,    SGP_LEN_VERSION};

static const char* const k_name[SGP_CMD_COUNT] = {
    "STATE",          "FAULT",       "TENDON_F0",   "TENDON_F1",   "ENCODER_F0",  "ENCODER_F1",
    "GRASP",          "NODE_HEARTBEAT", "HOST_HEARTBEAT", "MOTOR_F0", "MOTOR_F1", "PARAM_WRITE",
    "PARAM_READ",     "PARAM_RESP",  "VERSION_REQ", "VERSION"};

uint16_t sgp_make_id(uint8_t node_id, uint8_t cmd) {
  if (node_id < SGP_NODE_ID_MIN || node_id > SGP_NODE_ID_MAX || cmd >= SGP_CMD_COUNT)
    return 0;
  return (uint16_t)((unsigned)node_id << SGP_CMD_BITS | cmd);
}

int sgp_split_id(uint16_t id, uint8_t* node_id, uint8_t* cmd) {
  unsigned node = (unsigned)id >> SGP_CMD_BITS;
  unsigned c = (unsigned)id & ((1u << SGP_CMD_BITS) - 1u);
  if (id > 0x7FFu || node < SGP_NODE_ID_MIN || node > SGP_NODE_ID_MAX || c >= SGP_CMD_COUNT)
    return 0;
  if (node_id) *node_id = (uint8_t)node;
  if (cmd) *cmd = (uint8_t)c;
  return 1;
}

int sgp_cmd_length(uint8_t cmd) { return cmd < SGP_CMD_COUNT ? k_len[cmd] : -1; }

const char* sgp_cmd_name(uint8_t cmd) { return cmd < SGP_CMD_COUNT ? k_name[cmd] : "?"; }

int sgp_cmd_e2e_layout(uint8_t cmd, uint8_t* crc_byte, uint8_t* counter_byte) {
  uint8_t crc = 0, ctr = 1;
  switch (cmd) {
    case SGP_CMD_FAULT: crc = 3; ctr = 4; break;
    case SGP_CMD_STATE: case SGP_CMD_TENDON_F0: case SGP_CMD_TENDON_F1:
    case SGP_CMD_ENCODER_F0: case SGP_CMD_ENCODER_F1: case SGP_CMD_GRASP:
    case SGP_CMD_NODE_HEARTBEAT: case SGP_CMD_HOST_HEARTBEAT:
    case SGP_CMD_PARAM_WRITE: case SGP_CMD_PARAM_READ: break;
    default: return 0;
  }
  if (crc_byte) *crc_byte = crc;
  if (counter_byte) *counter_byte = ctr;
  return 1;
}

int sgp_cmd_is_e2e(uint8_t cmd) { return sgp_cmd_e2e_layout(cmd, 0, 0); }

/* ---- CRC-8 SAE J1850 ------------------------------------------------------ */

uint8_t sgp_crc8_j1850_update(uint8_t crc, const uint8_t* data, uint32_t len) {
  uint32_t i;
  for (i = 0; i < len; ++i) {
    int b;
    crc = (uint8_t)(crc ^ data[i]);
    for (b = 0; b < 8; ++b)
      crc = (uint8_t)((crc & 0x80u) ? ((unsigned)crc << 1) ^ 0x1Du : (unsigned)crc << 1);
  }
  return crc;
}

uint8_t sgp_crc8_j1850(const uint8_t* data, uint32_t len) {
  return (uint8_t)(sgp_crc8_j1850_update(0xFFu, data, len) ^ 0xFFu);
}

uint8_t sgp_e2e_crc(const sgp_frame* f, uint8_t crc_byte) {
  uint8_t id[2];
  uint8_t crc;
  const uint8_t len = f->len <= SGP_MAX_DLC ? f->len : (uint8_t)SGP_MAX_DLC;
  id[0] = (uint8_t)(f->id & 0xFFu);
  id[1] = (uint8_t)(f->id >> 8);
  crc = sgp_crc8_j1850_update(0xFFu, id, 2);
  if (crc_byte < len) {
    crc = sgp_crc8_j1850_update(crc, f->data, crc_byte);
    crc = sgp_crc8_j1850_update(crc, f->data + crc_byte + 1, (uint32_t)(len - crc_byte - 1));
  } else {
    crc = sgp_crc8_j1850_update(crc, f->data, len);
  }
  return (uint8_t)(crc ^ 0xFFu);
}

sgp_status sgp_e2e_protect(sgp_frame* f, uint8_t alive) {
  uint8_t node, cmd, crc_byte, ctr_byte;
  if (!f) return SGP_ERR_NULL;
  if (!sgp_split_id(f->id, &node, &cmd) || !sgp_cmd_e2e_layout(cmd, &crc_byte, &ctr_byte))
    return SGP_ERR_ID;
  if (f->len != (uint8_t)k_len[cmd]) return SGP_ERR_LENGTH;
  f->data[ctr_byte] = (uint8_t)((f->data[ctr_byte] & 0xF0u) | (alive & 0x0Fu));
  f->data[crc_byte] = sgp_e2e_crc(f, crc_byte);
  return SGP_OK;
}

/* ---- field helpers ------------------------------------------------------- */

static void put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}
static uint16_t get_u16(const uint8_t* p) { return (uint16_t)(p[0] | (unsigned)p[1] << 8); }
static void put_i16(uint8_t* p, int16_t v) { put_u16(p, (uint16_t)v); }
static int16_t get_i16(const uint8_t* p) {
  uint16_t u = get_u16(p);
  return u >= 0x8000u ? (int16_t)((int32_t)u - 65536) : (int16_t)u;
}
static void put_f32(uint8_t* p, float v) {
  uint32_t u;
  memcpy(&u, &v, 4);
  p[0] = (uint8_t)u; p[1] = (uint8_t)(u >> 8); p[2] = (uint8_t)(u >> 16); p[3] = (uint8_t)(u >> 24);
}
static float get_f32(const uint8_t* p) {
  uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
  float v;
  memcpy(&v, &u, 4);
  return v;
}
static int is_finite_f(float v) { return v == v && v - v == 0.0f; }

/* Rounds v / scale to the nearest integer and checks lo <= r <= hi. */
static int to_raw(float v, double scale, long lo, long hi, long* out) {
  double x;
  if (!is_finite_f(v)) return 0;
  x = (double)v / scale;
  if (x < (double)lo - 0.5 || x >= (double)hi + 0.5) return 0;
  x = x >= 0 ? x + 0.5 : x - 0.5;
  *out = (long)x;
  if (*out < lo) *out = lo; /* only reachable by x == lo - 0.5 exactly, which rounds to lo */
  return 1;
}

static sgp_status begin(uint8_t node_id, uint8_t cmd, sgp_frame* f, const void* m) {
  if (!f || !m) return SGP_ERR_NULL;
  memset(f, 0, sizeof *f);
  f->id = sgp_make_id(node_id, cmd);
  if (f->id == 0) return SGP_ERR_ID;
  f->len = (uint8_t)k_len[cmd];
  return SGP_OK;
}

/* Checks the frame is command `cmd` (or `cmd + 1` when pair) of a valid node with the right DLC. */
static sgp_status expect(const sgp_frame* f, const void* m, uint8_t cmd, int pair, uint8_t* index) {
  uint8_t node, c;
  if (!f || !m) return SGP_ERR_NULL;
  if (!sgp_split_id(f->id, &node, &c) || c < cmd || c > cmd + (pair ? 1 : 0)) return SGP_ERR_ID;
  if (f->len != (uint8_t)k_len[c]) return SGP_ERR_LENGTH;
  if (index) *index = (uint8_t)(c - cmd);
  return SGP_OK;
}

static sgp_status finish_e2e(sgp_frame* f, uint8_t alive) {
  if (alive > 15u) return SGP_ERR_RANGE;
  return sgp_e2e_protect(f, alive);
}

/* Upper nibble of the counter byte must be zero in messages that do not use it. */
static int counter_byte_clean(const sgp_frame* f) { return (f->data[1] & 0xF0u) == 0; }

/* ---- STATE --------------------------------------------------------------- */

sgp_status sgp_pack_state_cmd(uint8_t node_id, const sgp_state_cmd* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_STATE, f, m);
  if (s != SGP_OK) return s;
  if (m->command < SGP_STATE_CMD_ENABLE || m->command > SGP_STATE_CMD_REBOOT) return SGP_ERR_RANGE;
  f->data[2] = m->command;
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_state_cmd(const sgp_frame* f, sgp_state_cmd* m) {
  sgp_status s = expect(f, m, SGP_CMD_STATE, 0, 0);
  if (s != SGP_OK) return s;
  if (!counter_byte_clean(f) || f->data[3] != 0 || f->data[2] < SGP_STATE_CMD_ENABLE ||
      f->data[2] > SGP_STATE_CMD_REBOOT)
    return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->command = f->data[2];
  return SGP_OK;
}

/* ---- FAULT --------------------------------------------------------------- */

sgp_status sgp_pack_fault(uint8_t node_id, const sgp_fault* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_FAULT, f, m);
  if (s != SGP_OK) return s;
  if (m->source > 3u) return SGP_ERR_RANGE;
  put_u16(f->data, m->code);
  f->data[2] = m->error_register;
  f->data[5] = m->source;
  put_u16(f->data + 6, m->detail);
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_fault(const sgp_frame* f, sgp_fault* m) {
  sgp_status s = expect(f, m, SGP_CMD_FAULT, 0, 0);
  if (s != SGP_OK) return s;
  if ((f->data[4] & 0xF0u) != 0 || f->data[5] > 3u) return SGP_ERR_RANGE;
  m->code = get_u16(f->data);
  m->error_register = f->data[2];
  m->alive = f->data[4] & 0x0Fu;
  m->source = f->data[5];
  m->detail = get_u16(f->data + 6);
  return SGP_OK;
}

/* ---- TENDON -------------------------------------------------------------- */

sgp_status sgp_pack_tendon_cmd(uint8_t node_id, uint8_t finger, const sgp_tendon_cmd* m,
                               sgp_frame* f) {
  long sp = 0, v = 0, t = 0;
  double scale;
  sgp_status s;
  if (finger > 1u) return SGP_ERR_RANGE;
  s = begin(node_id, (uint8_t)(SGP_CMD_TENDON_F0 + finger), f, m);
  if (s != SGP_OK) return s;
  switch (m->mode) {
    case SGP_MODE_IDLE: scale = 1.0; if (m->setpoint != 0.0f) return SGP_ERR_RANGE; break;
    case SGP_MODE_POSITION: scale = SGP_TENDON_POSITION_SCALE_M; break;
    case SGP_MODE_VELOCITY: scale = SGP_TENDON_VELOCITY_SCALE_MPS; break;
    case SGP_MODE_TENSION: scale = SGP_TENDON_TENSION_SCALE_N; break;
    default: return SGP_ERR_RANGE;
  }
  if (!to_raw(m->setpoint, scale, m->mode == SGP_MODE_IDLE ? 0 : -32768, m->mode == SGP_MODE_IDLE ? 0 : 32767, &sp) ||
      !to_raw(m->max_velocity_mps, SGP_TENDON_VELOCITY_SCALE_MPS, 0, 65535, &v) ||
      !to_raw(m->max_tension_n, SGP_TENDON_TENSION_SCALE_N, 0, 65535, &t))
    return SGP_ERR_RANGE;
  if (m->mode != SGP_MODE_IDLE && (v == 0 || t == 0)) return SGP_ERR_RANGE;
  if (m->mode == SGP_MODE_TENSION && (sp < 0 || sp > t)) return SGP_ERR_RANGE;
  f->data[1] = (uint8_t)(m->mode << 4);
  put_i16(f->data + 2, (int16_t)sp);
  put_u16(f->data + 4, (uint16_t)v);
  put_u16(f->data + 6, (uint16_t)t);
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_tendon_cmd(const sgp_frame* f, uint8_t* finger, sgp_tendon_cmd* m) {
  uint8_t idx = 0, mode;
  int16_t sp;
  uint16_t v, t;
  double scale;
  sgp_status s = expect(f, m, SGP_CMD_TENDON_F0, 1, &idx);
  if (s != SGP_OK) return s;
  mode = (uint8_t)(f->data[1] >> 4);
  sp = get_i16(f->data + 2);
  v = get_u16(f->data + 4);
  t = get_u16(f->data + 6);
  switch (mode) {
    case SGP_MODE_IDLE: scale = 1.0; if (sp != 0) return SGP_ERR_RANGE; break;
    case SGP_MODE_POSITION: scale = SGP_TENDON_POSITION_SCALE_M; break;
    case SGP_MODE_VELOCITY: scale = SGP_TENDON_VELOCITY_SCALE_MPS; break;
    case SGP_MODE_TENSION: scale = SGP_TENDON_TENSION_SCALE_N; if (sp < 0 || sp > (int32_t)t) return SGP_ERR_RANGE; break;
    default: return SGP_ERR_RANGE;
  }
  if (mode != SGP_MODE_IDLE && (v == 0 || t == 0)) return SGP_ERR_RANGE;
  if (finger) *finger = idx;
  m->alive = f->data[1] & 0x0Fu;
  m->mode = mode;
  m->setpoint = (float)(sp * scale);
  m->max_velocity_mps = (float)(v * SGP_TENDON_VELOCITY_SCALE_MPS);
  m->max_tension_n = (float)(t * SGP_TENDON_TENSION_SCALE_N);
  return SGP_OK;
}

/* ---- ENCODER ------------------------------------------------------------- */

sgp_status sgp_pack_encoder(uint8_t node_id, uint8_t finger, const sgp_encoder* m, sgp_frame* f) {
  sgp_status s;
  if (finger > 1u) return SGP_ERR_RANGE;
  s = begin(node_id, (uint8_t)(SGP_CMD_ENCODER_F0 + finger), f, m);
  if (s != SGP_OK) return s;
  if (m->raw[0] >= SGP_ENCODER_COUNTS || m->raw[1] >= SGP_ENCODER_COUNTS || m->flags[0] > 15u ||
      m->flags[1] > 15u)
    return SGP_ERR_RANGE;
  put_u16(f->data + 2, m->raw[0]);
  put_u16(f->data + 4, m->raw[1]);
  f->data[6] = (uint8_t)(m->flags[0] | m->flags[1] << 4);
  f->data[7] = m->sample;
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_encoder(const sgp_frame* f, uint8_t* finger, sgp_encoder* m) {
  uint8_t idx = 0;
  uint16_t p, d;
  sgp_status s = expect(f, m, SGP_CMD_ENCODER_F0, 1, &idx);
  if (s != SGP_OK) return s;
  p = get_u16(f->data + 2);
  d = get_u16(f->data + 4);
  if (!counter_byte_clean(f) || p >= SGP_ENCODER_COUNTS || d >= SGP_ENCODER_COUNTS) return SGP_ERR_RANGE;
  if (finger) *finger = idx;
  m->alive = f->data[1] & 0x0Fu;
  m->raw[0] = p;
  m->raw[1] = d;
  m->flags[0] = f->data[6] & 0x0Fu;
  m->flags[1] = (uint8_t)(f->data[6] >> 4);
  m->sample = f->data[7];
  return SGP_OK;
}

/* ---- GRASP --------------------------------------------------------------- */

sgp_status sgp_pack_grasp(uint8_t node_id, const sgp_grasp* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_GRASP, f, m);
  if (s != SGP_OK) return s;
  if (m->state[0] > 3u || m->state[1] > 3u || m->stalled[0] > 1u || m->stalled[1] > 1u)
    return SGP_ERR_RANGE;
  f->data[2] = (uint8_t)(m->state[0] | m->state[1] << 2 | m->stalled[0] << 4 | m->stalled[1] << 5);
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_grasp(const sgp_frame* f, sgp_grasp* m) {
  sgp_status s = expect(f, m, SGP_CMD_GRASP, 0, 0);
  if (s != SGP_OK) return s;
  if (!counter_byte_clean(f) || (f->data[2] & 0xC0u) != 0) return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->state[0] = f->data[2] & 0x3u;
  m->state[1] = (uint8_t)(f->data[2] >> 2 & 0x3u);
  m->stalled[0] = (uint8_t)(f->data[2] >> 4 & 0x1u);
  m->stalled[1] = (uint8_t)(f->data[2] >> 5 & 0x1u);
  return SGP_OK;
}

/* ---- HEARTBEATS ---------------------------------------------------------- */

sgp_status sgp_pack_node_heartbeat(uint8_t node_id, const sgp_node_heartbeat* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_NODE_HEARTBEAT, f, m);
  if (s != SGP_OK) return s;
  if (m->state > SGP_NODE_FAULT || (m->faults & ~SGP_FAULT_ALL) != 0 || m->mode[0] > 3u ||
      m->mode[1] > 3u || m->last_reject > SGP_REJECT_FAULT_ACTIVE)
    return SGP_ERR_RANGE;
  f->data[2] = m->state;
  put_u16(f->data + 3, m->faults);
  f->data[5] = (uint8_t)(m->mode[0] | m->mode[1] << 4);
  f->data[6] = m->rejected;
  f->data[7] = m->last_reject;
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_node_heartbeat(const sgp_frame* f, sgp_node_heartbeat* m) {
  uint16_t faults;
  sgp_status s = expect(f, m, SGP_CMD_NODE_HEARTBEAT, 0, 0);
  if (s != SGP_OK) return s;
  faults = get_u16(f->data + 3);
  if (!counter_byte_clean(f) || f->data[2] > SGP_NODE_FAULT || (faults & ~SGP_FAULT_ALL) != 0 ||
      (f->data[5] & 0x0Fu) > 3u || (f->data[5] >> 4) > 3u || f->data[7] > SGP_REJECT_FAULT_ACTIVE)
    return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->state = f->data[2];
  m->faults = faults;
  m->mode[0] = f->data[5] & 0x0Fu;
  m->mode[1] = (uint8_t)(f->data[5] >> 4);
  m->rejected = f->data[6];
  m->last_reject = f->data[7];
  return SGP_OK;
}

sgp_status sgp_pack_host_heartbeat(uint8_t node_id, const sgp_host_heartbeat* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_HOST_HEARTBEAT, f, m);
  if (s != SGP_OK) return s;
  if (m->host_state > 1u) return SGP_ERR_RANGE;
  f->data[2] = m->host_state;
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_host_heartbeat(const sgp_frame* f, sgp_host_heartbeat* m) {
  sgp_status s = expect(f, m, SGP_CMD_HOST_HEARTBEAT, 0, 0);
  if (s != SGP_OK) return s;
  if (!counter_byte_clean(f) || f->data[2] > 1u) return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->host_state = f->data[2];
  return SGP_OK;
}

/* ---- MOTOR --------------------------------------------------------------- */

sgp_status sgp_pack_motor(uint8_t node_id, uint8_t finger, const sgp_motor* m, sgp_frame* f) {
  long p, v, c, t, u;
  sgp_status s;
  if (finger > 1u) return SGP_ERR_RANGE;
  s = begin(node_id, (uint8_t)(SGP_CMD_MOTOR_F0 + finger), f, m);
  if (s != SGP_OK) return s;
  if (!to_raw(m->position_m, 1e-6, -32768, 32767, &p) ||
      !to_raw(m->velocity_mps, 1e-5, -32768, 32767, &v) ||
      !to_raw(m->current_a, 1e-3, -32768, 32767, &c) ||
      !to_raw(m->temperature_c, 1.0, -128, 127, &t) || !to_raw(m->supply_v, 0.1, 0, 255, &u))
    return SGP_ERR_RANGE;
  put_i16(f->data, (int16_t)p);
  put_i16(f->data + 2, (int16_t)v);
  put_i16(f->data + 4, (int16_t)c);
  f->data[6] = (uint8_t)(int8_t)t;
  f->data[7] = (uint8_t)u;
  return SGP_OK;
}

sgp_status sgp_unpack_motor(const sgp_frame* f, uint8_t* finger, sgp_motor* m) {
  uint8_t idx = 0;
  int t;
  sgp_status s = expect(f, m, SGP_CMD_MOTOR_F0, 1, &idx);
  if (s != SGP_OK) return s;
  if (finger) *finger = idx;
  t = f->data[6] >= 128u ? (int)f->data[6] - 256 : (int)f->data[6];
  m->position_m = (float)(get_i16(f->data) * 1e-6);
  m->velocity_mps = (float)(get_i16(f->data + 2) * 1e-5);
  m->current_a = (float)(get_i16(f->data + 4) * 1e-3);
  m->temperature_c = (float)t;
  m->supply_v = (float)(f->data[7] * 0.1);
  return SGP_OK;
}

/* ---- PARAMETERS ---------------------------------------------------------- */

sgp_status sgp_pack_param_write(uint8_t node_id, const sgp_param_write* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_PARAM_WRITE, f, m);
  if (s != SGP_OK) return s;
  if (!is_finite_f(m->value)) return SGP_ERR_RANGE;
  put_u16(f->data + 2, m->index);
  put_f32(f->data + 4, m->value);
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_param_write(const sgp_frame* f, sgp_param_write* m) {
  float v;
  sgp_status s = expect(f, m, SGP_CMD_PARAM_WRITE, 0, 0);
  if (s != SGP_OK) return s;
  v = get_f32(f->data + 4);
  if (!counter_byte_clean(f) || !is_finite_f(v)) return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->index = get_u16(f->data + 2);
  m->value = v;
  return SGP_OK;
}

sgp_status sgp_pack_param_read(uint8_t node_id, const sgp_param_read* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_PARAM_READ, f, m);
  if (s != SGP_OK) return s;
  put_u16(f->data + 2, m->index);
  return finish_e2e(f, m->alive);
}

sgp_status sgp_unpack_param_read(const sgp_frame* f, sgp_param_read* m) {
  sgp_status s = expect(f, m, SGP_CMD_PARAM_READ, 0, 0);
  if (s != SGP_OK) return s;
  if (!counter_byte_clean(f)) return SGP_ERR_RANGE;
  m->alive = f->data[1] & 0x0Fu;
  m->index = get_u16(f->data + 2);
  return SGP_OK;
}

sgp_status sgp_pack_param_resp(uint8_t node_id, const sgp_param_resp* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_PARAM_RESP, f, m);
  if (s != SGP_OK) return s;
  if (m->status > SGP_PARAM_WRONG_STATE) return SGP_ERR_RANGE;
  put_u16(f->data, m->index);
  f->data[2] = m->status;
  put_f32(f->data + 4, m->value);
  return SGP_OK;
}

sgp_status sgp_unpack_param_resp(const sgp_frame* f, sgp_param_resp* m) {
  sgp_status s = expect(f, m, SGP_CMD_PARAM_RESP, 0, 0);
  if (s != SGP_OK) return s;
  if (f->data[2] > SGP_PARAM_WRONG_STATE || f->data[3] != 0) return SGP_ERR_RANGE;
  m->index = get_u16(f->data);
  m->status = f->data[2];
  m->value = get_f32(f->data + 4);
  return SGP_OK;
}

/* ---- VERSION ------------------------------------------------------------- */

sgp_status sgp_pack_version_req(uint8_t node_id, sgp_frame* f) {
  return begin(node_id, SGP_CMD_VERSION_REQ, f, f);
}

sgp_status sgp_unpack_version_req(const sgp_frame* f) {
  return expect(f, f, SGP_CMD_VERSION_REQ, 0, 0);
}

sgp_status sgp_pack_version(uint8_t node_id, const sgp_version* m, sgp_frame* f) {
  sgp_status s = begin(node_id, SGP_CMD_VERSION, f, m);
  if (s != SGP_OK) return s;
  if (m->node_id != node_id || m->boot_reason > SGP_BOOT_ON_REQUEST) return SGP_ERR_RANGE;
  f->data[0] = m->protocol_major;
  f->data[1] = m->protocol_minor;
  memcpy(f->data + 2, m->firmware, 3);
  f->data[5] = m->hardware;
  f->data[6] = m->node_id;
  f->data[7] = m->boot_reason;
  return SGP_OK;
}

sgp_status sgp_unpack_version(const sgp_frame* f, sgp_version* m) {
  uint8_t node = 0;
  sgp_status s = expect(f, m, SGP_CMD_VERSION, 0, 0);
  if (s != SGP_OK) return s;
  sgp_split_id(f->id, &node, 0);
  if (f->data[6] != node || f->data[7] > SGP_BOOT_ON_REQUEST) return SGP_ERR_RANGE;
  m->protocol_major = f->data[0];
  m->protocol_minor = f->data[1];
  memcpy(m->firmware, f->data + 2, 3);
  m->hardware = f->data[5];
  m->node_id = f->data[6];
  m->boot_reason = f->data[7];
  return SGP_OK;
}

/* ---- E2E receiver -------------------------------------------------------- */

sgp_status sgp_e2e_init(sgp_e2e_receiver* r, uint8_t max_delta) {
  sgp_status s = SGP_OK;
  if (!r) return SGP_ERR_NULL;
  memset(r, 0, sizeof *r);
  if (max_delta < 1u) { max_delta = 1u; s = SGP_ERR_RANGE; }
  if (max_delta > 14u) { max_delta = 14u; s = SGP_ERR_RANGE; }
  r->max_delta = max_delta;
  return s;
}

void sgp_e2e_resync(sgp_e2e_receiver* r) {
  if (r) r->synced = 0;
}

sgp_e2e_class sgp_e2e_check(sgp_e2e_receiver* r, const sgp_frame* f) {
  uint8_t node, cmd, crc_byte, ctr_byte, counter, delta;
  if (!r || !f) return SGP_E2E_NOT_PROTECTED;
  if (!sgp_split_id(f->id, &node, &cmd) || !sgp_cmd_e2e_layout(cmd, &crc_byte, &ctr_byte) ||
      f->len != (uint8_t)k_len[cmd]) {
    ++r->not_protected;
    return SGP_E2E_NOT_PROTECTED;
  }
  if (sgp_e2e_crc(f, crc_byte) != f->data[crc_byte]) {
    ++r->wrong_crc;
    return SGP_E2E_WRONG_CRC;
  }
  counter = f->data[ctr_byte] & 0x0Fu;
  if (!r->synced) {
    r->synced = 1;
    r->last = counter;
    ++r->ok;
    return SGP_E2E_OK;
  }
  delta = (uint8_t)((counter - r->last) & 0x0Fu);
  if (delta == 0) {
    ++r->repeated;
    return SGP_E2E_REPEATED;
  }
  r->last = counter;
  if (delta == 1) {
    ++r->ok;
    return SGP_E2E_OK;
  }
  if (delta <= r->max_delta) {
    ++r->some_lost;
    r->lost += (uint32_t)(delta - 1u);
    return SGP_E2E_OK_SOME_LOST;
  }
  ++r->wrong_sequence;
  return SGP_E2E_WRONG_SEQUENCE;
}

int sgp_e2e_accepted(sgp_e2e_class c) { return c == SGP_E2E_OK || c == SGP_E2E_OK_SOME_LOST; }

const char* sgp_e2e_class_name(sgp_e2e_class c) {
  switch (c) {
    case SGP_E2E_OK: return "ok";
    case SGP_E2E_OK_SOME_LOST: return "some lost";
    case SGP_E2E_WRONG_CRC: return "wrong crc";
    case SGP_E2E_REPEATED: return "repeated";
    case SGP_E2E_WRONG_SEQUENCE: return "wrong sequence";
    case SGP_E2E_NOT_PROTECTED: return "not protected";
  }
  return "?";
}

uint8_t sgp_e2e_next(sgp_e2e_sender* s) {
  uint8_t c = s->next & 0x0Fu;
  s->next = (uint8_t)((c + 1u) & 0x0Fu);
  return c;
}
