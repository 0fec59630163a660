// canlog/candump_line.hpp — one line of a can-utils `candump -l` log file, both ways.
//
// Why it exists: people who debug the gripper already read and replay logs
// with can-utils (candump, canplayer, log2asc) and python-can
// (can.CanutilsLogReader). `slicegrasp log` writes exactly the bytes
// `candump -l` writes for the same frames, and `slicegrasp log decode` reads
// both, so this formatter/parser pair is the one place the format lives.
//
// Line format (can-utils lib.c sprint_canframe with no separator, as
// candump.c writes it in log-file mode):
//   (SSSSSSSSSS.UUUUUU) IFACE FRAME\n        or, with candump -x:  ... FRAME R\n
//   seconds since the epoch, at least 10 digits zero padded; microseconds, 6 digits.
//   IFACE: when candump records several interfaces it right-aligns the names
//   to the longest, so more than one space may precede a name (read as padding;
//   format_line() writes one space, as candump does for one interface).
//   " R" / " T" (candump -x): received, or sent by this host (LogFrame::direction).
//   FRAME, hex digits upper case:
//     standard data     123#DEADBEEF         3 digits of the 11-bit id, 0..8 data bytes
//     extended data     12345678#00          8 digits of the 29-bit id
//     remote (RTR)      123#R  or 123#R4     the requested DLC when not zero
//     error frame       20000004#0000...     8 digits: CAN_ERR_FLAG | error class; 8 bytes as
//                                          the kernel sends them (0..8 read, as candump writes any)
//     CAN FD            123##1AABB           '##', one digit of FD flags (BRS 1, ESI 2), 0..64 bytes
//     raw DLC           123#0011223344556677_C   8 data bytes sent with a DLC of 9..15 (len8_dlc;
//                                          can-utils 2021.08 on; remote frames too: 123#R8_9)
// Timestamps come from the kernel (SO_TIMESTAMPNS truncated to microseconds:
// the same value SO_TIMESTAMP, which candump uses, reports).
//
// Limits: seconds of at most 12 digits (kMaxSecondsDigits: up to the year
// 33658, so a time in microseconds fits an int64); interface names of 1..15
// characters (IFNAMSIZ - 1); classic frames
// 0..8 bytes, FD frames one of 0..8, 12, 16, 20, 24, 32, 48, 64 bytes. The
// parser accepts upper or lower case hex and nothing else: no other trailing
// text, no comments (python-can would trip on them). candump -d's
// "DROPCOUNT: ..." lines are no frames: offline.hpp's reader handles them.
// Host code (std::string); no global state; thread-safe (pure functions).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace slicegrasp {
namespace canlog {

/// Linux can_id flag bits (linux/can.h values, repeated so the header stands alone).
inline constexpr std::uint32_t kEffFlag = 0x80000000u;  ///< CAN_EFF_FLAG: 29-bit id
inline constexpr std::uint32_t kRtrFlag = 0x40000000u;  ///< CAN_RTR_FLAG: remote frame
inline constexpr std::uint32_t kErrFlag = 0x20000000u;  ///< CAN_ERR_FLAG: error frame
inline constexpr std::uint32_t kSffMask = 0x000007FFu;
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;
inline constexpr std::size_t kMaxIfaceLen = 15;
inline constexpr std::size_t kMaxSecondsDigits = 12;

/// One logged frame.
struct LogFrame {
  std::int64_t sec = 0;      ///< receive time, seconds since 1970-01-01 UTC (0 .. 10^12 - 1)
  std::int32_t usec = 0;     ///< microseconds, 0..999999
  std::string iface;         ///< interface name, 1..15 characters, no white space
  std::uint32_t can_id = 0;  ///< id with the kEffFlag / kRtrFlag / kErrFlag bits, as struct can_frame
  bool fd = false;           ///< CAN FD frame (then can_id has no RTR bit)
  std::uint8_t fd_flags = 0; ///< CANFD_BRS 0x1, CANFD_ESI 0x2 (0..15)
  std::uint8_t len = 0;      ///< data bytes (RTR: the requested DLC, 0..8)
  /// Classic frames of len 8 only: the DLC on the wire when it was 9..15
  /// (struct can_frame's len8_dlc, CAN_CTRLMODE_CC_LEN8_DLC); otherwise 0.
  std::uint8_t len8_dlc = 0;
  std::uint8_t data[64] = {};
  /// candump -x's last field: 'R' received, 'T' sent from this host (the
  /// socket's own frame, MSG_DONTROUTE); 0 when the log does not say.
  char direction = 0;

  bool is_error() const noexcept { return (can_id & kErrFlag) != 0; }
  bool is_rtr() const noexcept { return !fd && (can_id & kRtrFlag) != 0; }
  bool is_extended() const noexcept { return (can_id & kEffFlag) != 0; }
  /// The identifier without flags (11 or 29 bits; the error class for error frames).
  std::uint32_t id() const noexcept {
    return is_error() ? (can_id & kEffMask) : is_extended() ? (can_id & kEffMask) : (can_id & kSffMask);
  }
  double time_s() const noexcept { return static_cast<double>(sec) + static_cast<double>(usec) * 1e-6; }
  /// The receive time in microseconds since the epoch (exact: below 10^18 for sec < 10^12).
  std::int64_t time_us() const noexcept { return sec * 1000000 + usec; }
};

/// Longest line format_line() writes, newline and terminating NUL included:
/// "(" + 20-digit seconds + "." + 6 + ") " + 15 + " " + 8 + "##" + 1 + 128 + " R" + "\n".
inline constexpr std::size_t kMaxLineChars = 1 + 20 + 1 + 6 + 2 + kMaxIfaceLen + 1 + 8 + 2 + 1 + 128 + 2 + 1 + 1;

/// Writes `f` as one candump -l line (with the trailing '\n') into `out`,
/// which holds at least kMaxLineChars; returns the characters written
/// (without the NUL). Precondition: `f` valid as parse_line() would accept it.
std::size_t format_line(const LogFrame& f, char* out) noexcept;
/// The same as a string (tests, tools).
std::string format_line(const LogFrame& f);

/// Why a line was refused: the column (1-based) and what was wrong there.
struct ParseError {
  std::size_t column = 0;
  std::string message;
};

/// Parses one line (without its newline; one trailing '\r' is tolerated).
/// Returns true and fills `out`, or false and fills `err`. Never throws on
/// malformed input (only std::bad_alloc can escape).
bool parse_line(std::string_view line, LogFrame* out, ParseError* err);

/// A classic frame of 8 bytes that carries a raw DLC of 9..15 (written "_X").
bool has_raw_dlc(const LogFrame& f) noexcept;

/// Data lengths a CAN FD frame may have (0..8, 12, 16, 20, 24, 32, 48, 64).
bool valid_fd_length(std::size_t len) noexcept;

}  // namespace canlog
}  // namespace slicegrasp
