/* slicegrasp_proto/e2e.h — the E2E receiver: classifies every protected frame.
 *
 * Why it exists: a CRC alone cannot tell a frozen sender (the same frame again)
 * or lost frames from good ones; the alive counter can. One receiver per
 * (sender, id) stream keeps the last counter and counts each class. Modelled on
 * AUTOSAR E2E profile 1's check.
 *
 * Classification of a frame of an E2E command (protocol.h), in this order:
 *   WRONG_CRC       the CRC over data id + payload does not match (counter unused,
 *                   state unchanged);
 *   OK              first frame since init/reset (any counter), or delta == 1;
 *   REPEATED        delta == 0 (same counter again; state unchanged);
 *   OK_SOME_LOST    2 <= delta <= max_delta: delta - 1 frames were lost
 *                   (added to `lost`); accepted;
 *   WRONG_SEQUENCE  delta > max_delta: too many lost, or a restarted sender;
 *                   rejected, and the receiver resynchronises to this counter, so
 *                   the next frame in order is OK again.
 * where delta = (counter - last counter) mod 16. A frame is to be used only when
 * sgp_e2e_accepted() says so (OK or OK_SOME_LOST).
 *
 * No heap; O(length) per frame; not thread-safe per receiver (one per stream).
 */
#ifndef SLICEGRASP_PROTO_E2E_H
#define SLICEGRASP_PROTO_E2E_H

#include "slicegrasp_proto/protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sgp_e2e_class {
  SGP_E2E_OK = 0,
  SGP_E2E_OK_SOME_LOST = 1,
  SGP_E2E_WRONG_CRC = 2,
  SGP_E2E_REPEATED = 3,
  SGP_E2E_WRONG_SEQUENCE = 4,
  SGP_E2E_NOT_PROTECTED = 5  /**< the frame's id is not an E2E command, or its DLC is wrong */
} sgp_e2e_class;

typedef struct sgp_e2e_receiver {
  uint8_t max_delta;   /**< 1..14: largest counter jump still accepted */
  uint8_t synced;      /**< 0 until the first frame with a good CRC */
  uint8_t last;        /**< last accepted counter */
  uint32_t ok;         /**< frames classified OK */
  uint32_t some_lost;  /**< frames classified OK_SOME_LOST */
  uint32_t lost;       /**< frames inferred lost (sum of delta - 1 over OK_SOME_LOST) */
  uint32_t wrong_crc;
  uint32_t repeated;
  uint32_t wrong_sequence;
  uint32_t not_protected;
} sgp_e2e_receiver;

/** Resets all state and counters. max_delta outside 1..14: SGP_ERR_RANGE and
 *  the receiver is still initialised, with max_delta clamped into 1..14. */
sgp_status sgp_e2e_init(sgp_e2e_receiver* r, uint8_t max_delta);
/** Forgets the last counter (next good frame is OK); keeps the counters. */
void sgp_e2e_resync(sgp_e2e_receiver* r);
/** Classifies `f` and updates the receiver's state and counters. */
sgp_e2e_class sgp_e2e_check(sgp_e2e_receiver* r, const sgp_frame* f);
/** 1 for OK and OK_SOME_LOST. */
int sgp_e2e_accepted(sgp_e2e_class c);
/** "ok", "some lost", "wrong crc", "repeated", "wrong sequence", "not protected". */
const char* sgp_e2e_class_name(sgp_e2e_class c);

/** Sender side: one per id; next() returns 0, 1, ..., 15, 0, ... */
typedef struct sgp_e2e_sender {
  uint8_t next;
} sgp_e2e_sender;
uint8_t sgp_e2e_next(sgp_e2e_sender* s); /* s not null */

#ifdef __cplusplus
}
#endif

#endif /* SLICEGRASP_PROTO_E2E_H */
