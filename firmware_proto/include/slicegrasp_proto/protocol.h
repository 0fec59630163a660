/* slicegrasp_proto/protocol.h — the gripper's CAN protocol: the one source of truth.
 *
 * Why it exists: the node firmware (C99 or C++17 on a microcontroller), the host
 * driver and the mock gripper must agree bit for bit on every frame. This header
 * and protocol.c are that agreement; docs/can.md tabulates it and
 * firmware_proto/slicegrasp.dbc describes the same layouts for DBC tools (a test
 * checks the DBC against this codec signal by signal).
 *
 * Plain C99, no heap, no global state, no floating-point library calls beyond
 * arithmetic; every function is re-entrant and O(1) (the CRC is O(length)).
 *
 * Bus: classic CAN 2.0A, 11-bit ids, 1 Mbit/s, no RTR frames.
 *
 * Identifiers: id = node_id << 5 | cmd (5-bit command, ODrive's scheme), node
 * ids 1..3, so every id lies in 0x020..0x07F. CANopen's predefined connection
 * set (CiA 301) leaves 0x001..0x07F unused (NMT 0x000, SYNC/EMCY 0x080+n, TIME
 * 0x100, PDOs 0x180..0x57F, SDOs 0x580..0x67F, heartbeat 0x700+n), so a gripper
 * shares a bus with CANopen devices; the low ids also win arbitration over all of
 * them. Within a node, lower command numbers win: state commands (quick stop)
 * first, then faults, tendon commands, safety telemetry, diagnostics.
 *
 * Byte order: little-endian for every multi-byte field. Scaled fields are
 * integers: physical = raw * scale (SI units, named in each field). Packing a
 * value that does not fit its field is SGP_ERR_RANGE, never a silent clamp;
 * unpacking checks the length, every enumeration and the reserved bits.
 *
 * E2E (AUTOSAR profile-1 style): protected frames carry a CRC-8 SAE J1850
 * (polynomial 0x1D, initial 0xFF, final XOR 0xFF; check value 0x4B over
 * "123456789") computed over the data id (the 11-bit CAN id, low byte then high
 * byte, not transmitted) followed by every payload byte except the CRC byte,
 * and a 4-bit alive counter that the sender increments by 1 (mod 16) per frame
 * of that id. The pack functions compute the CRC; sgp_e2e_check() (e2e.h)
 * verifies and classifies on reception.
 */
#ifndef SLICEGRASP_PROTO_PROTOCOL_H
#define SLICEGRASP_PROTO_PROTOCOL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Compile-time checks that work in C99 (no _Static_assert) and C++17. */
#ifdef __cplusplus
#define SGP_STATIC_ASSERT(cond, name) static_assert(cond, #name)
#else
#define SGP_STATIC_ASSERT(cond, name) typedef char sgp_static_assert_##name[(cond) ? 1 : -1]
#endif

/** Protocol version. The host refuses a node whose major differs, or whose
 *  minor is lower than the host's (a newer minor only adds messages/fields). */
#define SGP_PROTOCOL_MAJOR 1u
#define SGP_PROTOCOL_MINOR 0u

#define SGP_NODE_ID_MIN 1u
#define SGP_NODE_ID_MAX 3u
#define SGP_CMD_BITS 5u
#define SGP_MAX_DLC 8u

/** Command numbers (the low 5 bits of the id). Direction: H = host to node,
 *  N = node to host. E = E2E protected. */
typedef enum sgp_cmd {
  SGP_CMD_STATE = 0x00,          /**< H E  state command (enable, quick stop, ...) */
  SGP_CMD_FAULT = 0x01,          /**< N E  fault event, CANopen-EMCY shaped */
  SGP_CMD_TENDON_F0 = 0x02,      /**< H E  tendon command, finger 0 */
  SGP_CMD_TENDON_F1 = 0x03,      /**< H E  tendon command, finger 1 */
  SGP_CMD_ENCODER_F0 = 0x04,     /**< N E  joint encoders, finger 0 */
  SGP_CMD_ENCODER_F1 = 0x05,     /**< N E  joint encoders, finger 1 */
  SGP_CMD_GRASP = 0x06,          /**< N E  grasp state of both fingers */
  SGP_CMD_NODE_HEARTBEAT = 0x07, /**< N E  node heartbeat / status */
  SGP_CMD_HOST_HEARTBEAT = 0x08, /**< H E  host heartbeat */
  SGP_CMD_MOTOR_F0 = 0x09,       /**< N    motor telemetry, finger 0 */
  SGP_CMD_MOTOR_F1 = 0x0A,       /**< N    motor telemetry, finger 1 */
  SGP_CMD_PARAM_WRITE = 0x0B,    /**< H E  parameter write */
  SGP_CMD_PARAM_READ = 0x0C,     /**< H E  parameter read request */
  SGP_CMD_PARAM_RESP = 0x0D,     /**< N    parameter value / write result */
  SGP_CMD_VERSION_REQ = 0x0E,    /**< H    version request (DLC 0) */
  SGP_CMD_VERSION = 0x0F         /**< N    version, sent at boot-up and on request */
} sgp_cmd;
#define SGP_CMD_COUNT 16u

/** Results of every pack/unpack function. */
typedef enum sgp_status {
  SGP_OK = 0,
  SGP_ERR_NULL = -1,    /**< a pointer argument was null */
  SGP_ERR_ID = -2,      /**< the frame's id is not this message (or node id out of 1..3) */
  SGP_ERR_LENGTH = -3,  /**< the frame's DLC is not this message's */
  SGP_ERR_RANGE = -4,   /**< a field (enum, scaled value, reserved bits) is out of range */
  SGP_ERR_E2E = -5      /**< E2E check failed (returned by the receivers in e2e.h) */
} sgp_status;

/** A classic CAN data frame as the protocol sees it. */
typedef struct sgp_frame {
  uint16_t id;   /**< 11-bit identifier */
  uint8_t len;   /**< DLC, 0..8 */
  uint8_t data[SGP_MAX_DLC];
} sgp_frame;

/** id of `cmd` for `node_id`; 0 when node_id is outside 1..3 or cmd is not a
 *  protocol command (cmd >= SGP_CMD_COUNT), as sgp_split_id() judges ids. */
uint16_t sgp_make_id(uint8_t node_id, uint8_t cmd);
/** Splits an id; returns 1 when it is a protocol id (at most 0x7FF, node
 *  1..3, cmd < SGP_CMD_COUNT), else 0 (the outputs, which may be null, are
 *  then left as they were). */
int sgp_split_id(uint16_t id, uint8_t* node_id, uint8_t* cmd);
/** 1 when frames of this command carry E2E protection. */
int sgp_cmd_is_e2e(uint8_t cmd);
/** DLC of this command's frames; -1 for an unknown command. */
int sgp_cmd_length(uint8_t cmd);
/** Byte offsets of the CRC and alive counter (low nibble) of an E2E command;
 *  returns 0 (and leaves the outputs) when the command is not E2E protected. */
int sgp_cmd_e2e_layout(uint8_t cmd, uint8_t* crc_byte, uint8_t* counter_byte);
/** Name of a command, e.g. "ENCODER_F0"; "?" when unknown. */
const char* sgp_cmd_name(uint8_t cmd);

/* ---- CRC and E2E protection of a frame ---------------------------------- */

/** CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF) of `len` bytes. */
uint8_t sgp_crc8_j1850(const uint8_t* data, uint32_t len);
/** Continues a CRC-8 J1850 over more bytes: start with crc = 0xFF and apply
 *  the final XOR 0xFF yourself (sgp_crc8_j1850 does both). */
uint8_t sgp_crc8_j1850_update(uint8_t crc, const uint8_t* data, uint32_t len);
/** The E2E CRC of a frame: over data id (frame id, LE 2 bytes) and every
 *  payload byte except byte `crc_byte`. `f` not null; a len above
 *  SGP_MAX_DLC is taken as SGP_MAX_DLC (nothing past data[] is read);
 *  sgp_e2e_check() refuses a frame of the wrong length before this. */
uint8_t sgp_e2e_crc(const sgp_frame* f, uint8_t crc_byte);
/** Writes counter (mod 16) and the CRC into a frame of an E2E command whose
 *  id and payload are set. SGP_ERR_ID when the id is not an E2E command. */
sgp_status sgp_e2e_protect(sgp_frame* f, uint8_t alive);

/* ---- Messages ----------------------------------------------------------- *
 * Each message has a struct of decoded fields in SI units (or enumerations),
 * sgp_pack_X(node_id, [finger,] const X*, sgp_frame*) and
 * sgp_unpack_X(const sgp_frame*, X*). E2E messages carry `alive` (0..15): pack
 * writes it and the CRC; unpack returns it but does not check the CRC (the
 * receiver in e2e.h does). Unpack fills the struct only on SGP_OK.
 */

/* STATE (0x00), DLC 4: [0] CRC, [1] alive (bits 0-3, 4-7 zero), [2] command, [3] zero. */
typedef enum sgp_state_command {
  SGP_STATE_CMD_ENABLE = 1,       /**< DISABLED -> ENABLED (setpoints zeroed first) */
  SGP_STATE_CMD_DISABLE = 2,      /**< ENABLED / QUICK_STOP -> DISABLED */
  SGP_STATE_CMD_QUICK_STOP = 3,   /**< ENABLED -> QUICK_STOP (motor held, then released) */
  SGP_STATE_CMD_FAULT_RESET = 4,  /**< FAULT -> DISABLED (clears the latched faults) */
  SGP_STATE_CMD_HOME = 5,         /**< in DISABLED: current joint angles become the home pose */
  SGP_STATE_CMD_REBOOT = 6        /**< any state -> BOOT (the node re-sends VERSION) */
} sgp_state_command;
#define SGP_LEN_STATE 4u
typedef struct sgp_state_cmd {
  uint8_t alive;
  uint8_t command; /**< sgp_state_command */
} sgp_state_cmd;
sgp_status sgp_pack_state_cmd(uint8_t node_id, const sgp_state_cmd* m, sgp_frame* f);
sgp_status sgp_unpack_state_cmd(const sgp_frame* f, sgp_state_cmd* m);

/* FAULT (0x01), DLC 8, CANopen EMCY shape: [0-1] error code (0 = cleared),
 * [2] error register, [3] CRC, [4] alive (bits 0-3), [5] source, [6-7] detail. */
#define SGP_LEN_FAULT 8u
typedef enum sgp_emcy_code {
  SGP_EMCY_NONE = 0x0000,            /**< all faults cleared */
  SGP_EMCY_OVERCURRENT = 0x2310,     /**< motor current above its limit (stall) */
  SGP_EMCY_UNDERVOLTAGE = 0x3220,
  SGP_EMCY_OVERTEMP = 0x4210,
  SGP_EMCY_SENSOR = 0x7300,          /**< joint encoder: N bad reads in a row (detail: sensor, flags) */
  SGP_EMCY_BUS_OFF_RECOVERED = 0x8140,
  SGP_EMCY_WATCHDOG = 0x8130,        /**< no valid command or host heartbeat in time */
  SGP_EMCY_PROTOCOL = 0x8200,        /**< E2E errors on commands above their threshold */
  SGP_EMCY_SOFTWARE = 0x6100
} sgp_emcy_code;
/** Error register bits (CiA 301 object 0x1001). */
#define SGP_ERRREG_GENERIC 0x01u
#define SGP_ERRREG_CURRENT 0x02u
#define SGP_ERRREG_VOLTAGE 0x04u
#define SGP_ERRREG_TEMPERATURE 0x08u
#define SGP_ERRREG_COMMUNICATION 0x10u
#define SGP_ERRREG_PROFILE 0x20u
#define SGP_ERRREG_MANUFACTURER 0x80u
typedef struct sgp_fault {
  uint8_t alive;
  uint16_t code;           /**< sgp_emcy_code (any value is accepted on unpack) */
  uint8_t error_register;  /**< SGP_ERRREG_* bits */
  uint8_t source;          /**< 0 node, 1 finger 0, 2 finger 1, 3 bus; <= 3 */
  uint16_t detail;         /**< code-specific (sensor index and flags, command id, ...) */
} sgp_fault;
sgp_status sgp_pack_fault(uint8_t node_id, const sgp_fault* m, sgp_frame* f);
sgp_status sgp_unpack_fault(const sgp_frame* f, sgp_fault* m);

/* TENDON_F0/F1 (0x02/0x03), DLC 8: [0] CRC, [1] alive (0-3) | mode (4-7),
 * [2-3] setpoint i16, [4-5] max velocity u16 (1e-5 m/s), [6-7] max tension u16
 * (0.01 N). The setpoint's unit depends on the mode (DBC: multiplexed):
 *   POSITION: tendon displacement from home, 1e-6 m (-32.768..+32.767 mm), positive closes;
 *   VELOCITY: tendon velocity, 1e-5 m/s (+-0.32767 m/s);
 *   TENSION:  tendon tension, 0.01 N, 0..max tension.
 * IDLE has setpoint 0 (motor unpowered). Limits must be > 0 except in IDLE. */
typedef enum sgp_tendon_mode {
  SGP_MODE_IDLE = 0,
  SGP_MODE_POSITION = 1,
  SGP_MODE_VELOCITY = 2,
  SGP_MODE_TENSION = 3
} sgp_tendon_mode;
#define SGP_LEN_TENDON 8u
#define SGP_TENDON_POSITION_SCALE_M 1e-6
#define SGP_TENDON_VELOCITY_SCALE_MPS 1e-5
#define SGP_TENDON_TENSION_SCALE_N 0.01
typedef struct sgp_tendon_cmd {
  uint8_t alive;
  uint8_t mode;              /**< sgp_tendon_mode */
  float setpoint;            /**< m, m/s or N per mode */
  float max_velocity_mps;    /**< 0 < v <= 0.65535 (0 only in IDLE) */
  float max_tension_n;       /**< 0 < T <= 655.35 (0 only in IDLE) */
} sgp_tendon_cmd;
sgp_status sgp_pack_tendon_cmd(uint8_t node_id, uint8_t finger, const sgp_tendon_cmd* m,
                               sgp_frame* f);
/** `finger` receives 0 or 1 from the id (may be null). */
sgp_status sgp_unpack_tendon_cmd(const sgp_frame* f, uint8_t* finger, sgp_tendon_cmd* m);

/* ENCODER_F0/F1 (0x04/0x05), DLC 8: [0] CRC, [1] alive (0-3), [2-3] proximal
 * raw angle, [4-5] distal raw angle (14-bit counts, 0..16383, 2 pi / 16384 rad
 * per count, as the AS5048/AS5047 report them), [6] flags (proximal bits 0-3,
 * distal bits 4-7: SGP_ENC_*), [7] sample counter (+1 per encoder sample, mod 256). */
#define SGP_LEN_ENCODER 8u
#define SGP_ENCODER_COUNTS 16384u
#define SGP_ENC_PARITY 0x1u      /**< SPI parity / frame error on the last read */
#define SGP_ENC_MAGNET_LOW 0x2u  /**< field too weak (AGC at maximum) */
#define SGP_ENC_MAGNET_HIGH 0x4u /**< field too strong (AGC at minimum) */
#define SGP_ENC_STALE 0x8u       /**< no fresh reading since the last frame: angle repeated */
typedef struct sgp_encoder {
  uint8_t alive;
  uint16_t raw[2];     /**< [0] proximal, [1] distal, counts 0..16383 */
  uint8_t flags[2];    /**< SGP_ENC_* of each sensor, 0..15 */
  uint8_t sample;      /**< sample counter */
} sgp_encoder;
sgp_status sgp_pack_encoder(uint8_t node_id, uint8_t finger, const sgp_encoder* m, sgp_frame* f);
sgp_status sgp_unpack_encoder(const sgp_frame* f, uint8_t* finger, sgp_encoder* m);

/* GRASP (0x06), DLC 3: [0] CRC, [1] alive (0-3), [2] finger 0 state bits 0-1,
 * finger 1 state bits 2-3, finger 0 stalled bit 4, finger 1 stalled bit 5,
 * bits 6-7 zero. States as Robotiq's gOBJ. Stalled: current at its limit and
 * no motion (the tendon pulls at max tension against an object or a limit). */
typedef enum sgp_grasp_state {
  SGP_GRASP_MOVING = 0,
  SGP_GRASP_CONTACT_OPENING = 1,  /**< stopped before the target while opening */
  SGP_GRASP_CONTACT_CLOSING = 2,  /**< stopped before the target while closing */
  SGP_GRASP_AT_TARGET = 3         /**< at the requested position (or idle) */
} sgp_grasp_state;
#define SGP_LEN_GRASP 3u
typedef struct sgp_grasp {
  uint8_t alive;
  uint8_t state[2];    /**< sgp_grasp_state per finger */
  uint8_t stalled[2];  /**< 0 / 1 per finger */
} sgp_grasp;
sgp_status sgp_pack_grasp(uint8_t node_id, const sgp_grasp* m, sgp_frame* f);
sgp_status sgp_unpack_grasp(const sgp_frame* f, sgp_grasp* m);

/* NODE_HEARTBEAT (0x07), DLC 8, 10 Hz: [0] CRC, [1] alive (0-3), [2] node
 * state, [3-4] latched fault bits (SGP_FAULT_*), [5] mode finger 0 (0-3) and
 * finger 1 (4-7), [6] rejected-command counter (mod 256), [7] last reject reason. */
typedef enum sgp_node_state {
  SGP_NODE_BOOT = 0,        /**< after power-up or REBOOT, until VERSION is sent */
  SGP_NODE_DISABLED = 1,    /**< motors unpowered; HOME and parameter writes allowed */
  SGP_NODE_ENABLED = 2,     /**< tendon commands executed; watchdog armed */
  SGP_NODE_QUICK_STOP = 3,  /**< motors braked to zero velocity then unpowered; watchdog armed */
  SGP_NODE_FAULT = 4        /**< safe state: motors unpowered; faults latched until FAULT_RESET */
} sgp_node_state;
#define SGP_FAULT_WATCHDOG 0x0001u
#define SGP_FAULT_ENCODER_F0 0x0002u
#define SGP_FAULT_ENCODER_F1 0x0004u
#define SGP_FAULT_OVERCURRENT 0x0008u
#define SGP_FAULT_E2E 0x0010u
#define SGP_FAULT_OVERTEMP 0x0020u
#define SGP_FAULT_UNDERVOLTAGE 0x0040u
#define SGP_FAULT_MOTOR 0x0080u
#define SGP_FAULT_ALL 0x00FFu
typedef enum sgp_reject_reason {
  SGP_REJECT_NONE = 0,
  SGP_REJECT_WRONG_STATE = 1,  /**< command not allowed in the current state */
  SGP_REJECT_RANGE = 2,        /**< field decoded but beyond the node's limits */
  SGP_REJECT_DECODE = 3,       /**< length / enum / reserved bits wrong */
  SGP_REJECT_E2E = 4,          /**< CRC wrong, repeated or out of sequence */
  SGP_REJECT_FAULT_ACTIVE = 5  /**< FAULT_RESET while a cause persists */
} sgp_reject_reason;
#define SGP_LEN_NODE_HEARTBEAT 8u
typedef struct sgp_node_heartbeat {
  uint8_t alive;
  uint8_t state;        /**< sgp_node_state */
  uint16_t faults;      /**< SGP_FAULT_* (bits above SGP_FAULT_ALL are reserved: range error) */
  uint8_t mode[2];      /**< sgp_tendon_mode per finger */
  uint8_t rejected;     /**< commands rejected since boot, mod 256 */
  uint8_t last_reject;  /**< sgp_reject_reason */
} sgp_node_heartbeat;
sgp_status sgp_pack_node_heartbeat(uint8_t node_id, const sgp_node_heartbeat* m, sgp_frame* f);
sgp_status sgp_unpack_node_heartbeat(const sgp_frame* f, sgp_node_heartbeat* m);

/* HOST_HEARTBEAT (0x08), DLC 3: [0] CRC, [1] alive (0-3), [2] host state (0 idle, 1 active). */
#define SGP_LEN_HOST_HEARTBEAT 3u
typedef struct sgp_host_heartbeat {
  uint8_t alive;
  uint8_t host_state;  /**< 0 idle, 1 active */
} sgp_host_heartbeat;
sgp_status sgp_pack_host_heartbeat(uint8_t node_id, const sgp_host_heartbeat* m, sgp_frame* f);
sgp_status sgp_unpack_host_heartbeat(const sgp_frame* f, sgp_host_heartbeat* m);

/* MOTOR_F0/F1 (0x09/0x0A), DLC 8: [0-1] tendon position i16 (1e-6 m), [2-3]
 * tendon velocity i16 (1e-5 m/s), [4-5] motor current i16 (1e-3 A), [6]
 * temperature i8 (1 degC), [7] supply voltage u8 (0.1 V). Not E2E (diagnostic). */
#define SGP_LEN_MOTOR 8u
typedef struct sgp_motor {
  float position_m;
  float velocity_mps;
  float current_a;
  float temperature_c;  /**< -128..127 */
  float supply_v;       /**< 0..25.5 */
} sgp_motor;
sgp_status sgp_pack_motor(uint8_t node_id, uint8_t finger, const sgp_motor* m, sgp_frame* f);
sgp_status sgp_unpack_motor(const sgp_frame* f, uint8_t* finger, sgp_motor* m);

/* PARAM_WRITE (0x0B), DLC 8: [0] CRC, [1] alive, [2-3] index u16, [4-7] value (IEEE-754 float).
 * PARAM_READ  (0x0C), DLC 4: [0] CRC, [1] alive, [2-3] index u16.
 * PARAM_RESP  (0x0D), DLC 8: [0-1] index, [2] status, [3] zero, [4-7] value (float).
 * Parameters (all floats; unit in the name; the node checks each range): */
typedef enum sgp_param_index {
  SGP_PARAM_WATCHDOG_S = 1,        /**< command watchdog, 0.01..10 s (default 0.25) */
  SGP_PARAM_ENCODER_RATE_HZ = 2,   /**< encoder frames per finger, 1..1000 Hz (default 1000) */
  SGP_PARAM_MOTOR_RATE_HZ = 3,     /**< motor telemetry per finger, 1..1000 Hz (default 200) */
  SGP_PARAM_HEARTBEAT_RATE_HZ = 4, /**< node heartbeat, 1..100 Hz (default 10) */
  SGP_PARAM_MAX_TENSION_N = 5,     /**< hard tendon tension limit, 0.1..600 N (default 40) */
  SGP_PARAM_MAX_VELOCITY_MPS = 6,  /**< hard tendon velocity limit, 0.001..0.6 m/s (default 0.1) */
  SGP_PARAM_POSITION_KP = 7,       /**< position loop gain, 1..1000 1/s (default 40) */
  SGP_PARAM_POSITION_TOL_M = 8,    /**< at-target tolerance, 1e-6..1e-3 m (default 2e-5) */
  SGP_PARAM_ZERO_RAW_F0P = 9,      /**< encoder count of the home pose, read-only, set by HOME */
  SGP_PARAM_ZERO_RAW_F0D = 10,
  SGP_PARAM_ZERO_RAW_F1P = 11,
  SGP_PARAM_ZERO_RAW_F1D = 12,
  SGP_PARAM_E2E_MAX_DELTA = 13,    /**< largest alive-counter jump accepted, a whole number 1..14 (default 3) */
  SGP_PARAM_ENCODER_FAULT_READS = 14 /**< bad reads in a row that latch a sensor fault, a whole number 1..1000 (default 10) */
} sgp_param_index;
#define SGP_PARAM_FIRST 1u
#define SGP_PARAM_LAST 14u
typedef enum sgp_param_status {
  SGP_PARAM_OK = 0,
  SGP_PARAM_UNKNOWN = 1,
  SGP_PARAM_READ_ONLY = 2,
  SGP_PARAM_OUT_OF_RANGE = 3,  /**< outside the range, or a fraction for a whole-number parameter */
  SGP_PARAM_WRONG_STATE = 4  /**< writes only in DISABLED or BOOT */
} sgp_param_status;
#define SGP_LEN_PARAM_WRITE 8u
#define SGP_LEN_PARAM_READ 4u
#define SGP_LEN_PARAM_RESP 8u
typedef struct sgp_param_write {
  uint8_t alive;
  uint16_t index;
  float value;  /**< finite (NaN / infinity: SGP_ERR_RANGE) */
} sgp_param_write;
typedef struct sgp_param_read {
  uint8_t alive;
  uint16_t index;
} sgp_param_read;
typedef struct sgp_param_resp {
  uint16_t index;
  uint8_t status;  /**< sgp_param_status */
  float value;     /**< the parameter's value after the read / write */
} sgp_param_resp;
sgp_status sgp_pack_param_write(uint8_t node_id, const sgp_param_write* m, sgp_frame* f);
sgp_status sgp_unpack_param_write(const sgp_frame* f, sgp_param_write* m);
sgp_status sgp_pack_param_read(uint8_t node_id, const sgp_param_read* m, sgp_frame* f);
sgp_status sgp_unpack_param_read(const sgp_frame* f, sgp_param_read* m);
sgp_status sgp_pack_param_resp(uint8_t node_id, const sgp_param_resp* m, sgp_frame* f);
sgp_status sgp_unpack_param_resp(const sgp_frame* f, sgp_param_resp* m);

/* VERSION_REQ (0x0E), DLC 0. VERSION (0x0F), DLC 8: [0] protocol major, [1]
 * protocol minor, [2-4] firmware major/minor/patch, [5] hardware revision,
 * [6] node id (must equal the id's), [7] boot reason. Sent once on entering
 * BOOT (boot-up message) and on every VERSION_REQ. */
#define SGP_LEN_VERSION_REQ 0u
#define SGP_LEN_VERSION 8u
typedef enum sgp_boot_reason {
  SGP_BOOT_POWER_ON = 0,
  SGP_BOOT_REBOOT_CMD = 1,
  SGP_BOOT_WATCHDOG = 2,
  SGP_BOOT_ON_REQUEST = 3  /**< not a boot: answer to VERSION_REQ */
} sgp_boot_reason;
typedef struct sgp_version {
  uint8_t protocol_major;
  uint8_t protocol_minor;
  uint8_t firmware[3];
  uint8_t hardware;
  uint8_t node_id;
  uint8_t boot_reason;  /**< sgp_boot_reason */
} sgp_version;
sgp_status sgp_pack_version_req(uint8_t node_id, sgp_frame* f);
sgp_status sgp_unpack_version_req(const sgp_frame* f);
sgp_status sgp_pack_version(uint8_t node_id, const sgp_version* m, sgp_frame* f);
sgp_status sgp_unpack_version(const sgp_frame* f, sgp_version* m);

/* Layout budget: every message fits a classic frame, and the E2E header takes
 * bytes 0-1 of every protected message except FAULT (EMCY shape keeps 0-2). */
SGP_STATIC_ASSERT(SGP_LEN_STATE == 1 + 1 + 1 + 1, state_layout);
SGP_STATIC_ASSERT(SGP_LEN_FAULT == 2 + 1 + 1 + 1 + 1 + 2, fault_layout);
SGP_STATIC_ASSERT(SGP_LEN_TENDON == 1 + 1 + 2 + 2 + 2, tendon_layout);
SGP_STATIC_ASSERT(SGP_LEN_ENCODER == 1 + 1 + 2 + 2 + 1 + 1, encoder_layout);
SGP_STATIC_ASSERT(SGP_LEN_GRASP == 1 + 1 + 1, grasp_layout);
SGP_STATIC_ASSERT(SGP_LEN_NODE_HEARTBEAT == 1 + 1 + 1 + 2 + 1 + 1 + 1, node_hb_layout);
SGP_STATIC_ASSERT(SGP_LEN_HOST_HEARTBEAT == 1 + 1 + 1, host_hb_layout);
SGP_STATIC_ASSERT(SGP_LEN_MOTOR == 2 + 2 + 2 + 1 + 1, motor_layout);
SGP_STATIC_ASSERT(SGP_LEN_PARAM_WRITE == 1 + 1 + 2 + 4, param_write_layout);
SGP_STATIC_ASSERT(SGP_LEN_PARAM_READ == 1 + 1 + 2, param_read_layout);
SGP_STATIC_ASSERT(SGP_LEN_PARAM_RESP == 2 + 1 + 1 + 4, param_resp_layout);
SGP_STATIC_ASSERT(SGP_LEN_VERSION == 1 + 1 + 3 + 1 + 1 + 1, version_layout);
SGP_STATIC_ASSERT(sizeof(float) == 4, float_is_ieee_single);
SGP_STATIC_ASSERT(sizeof(sgp_frame) == 12, frame_size);
SGP_STATIC_ASSERT((SGP_NODE_ID_MAX << SGP_CMD_BITS | (SGP_CMD_COUNT - 1u)) <= 0x07Fu,
                  ids_clear_of_canopen);

#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif /* SLICEGRASP_PROTO_PROTOCOL_H */
