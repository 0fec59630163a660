/* test_proto_c99.c — firmware_proto compiles and works from C99 (-std=c99 -pedantic).
 * Returns 0 when every check passes; prints the first failure otherwise. */
#include <stdio.h>
#include <string.h>

#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"

static int failures = 0;
#define EXPECT(cond)                                                  \
  do {                                                                \
    if (!(cond)) {                                                    \
      printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                     \
    }                                                                 \
  } while (0)

int main(void) {
  static const uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  /* hand-computed: node 1 finger 0, prox 0x1234, distal 0x0ABC, magnet low / stale, sample 0x7F */
  static const uint8_t expect_bytes[8] = {0xCA, 0x05, 0x34, 0x12, 0xBC, 0x0A, 0x82, 0x7F};
  sgp_encoder e, d;
  sgp_frame f;
  sgp_e2e_receiver r;
  uint8_t finger = 9;

  EXPECT(sgp_crc8_j1850(check, 9) == 0x4B);
  e.alive = 5;
  e.raw[0] = 0x1234;
  e.raw[1] = 0x0ABC;
  e.flags[0] = SGP_ENC_MAGNET_LOW;
  e.flags[1] = SGP_ENC_STALE;
  e.sample = 0x7F;
  EXPECT(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
  EXPECT(f.id == 0x024 && f.len == 8);
  EXPECT(memcmp(f.data, expect_bytes, 8) == 0);
  EXPECT(sgp_unpack_encoder(&f, &finger, &d) == SGP_OK);
  EXPECT(finger == 0 && d.raw[0] == 0x1234 && d.raw[1] == 0x0ABC && d.sample == 0x7F);
  EXPECT(sgp_e2e_init(&r, 3) == SGP_OK);
  EXPECT(sgp_e2e_check(&r, &f) == SGP_E2E_OK);
  EXPECT(sgp_e2e_check(&r, &f) == SGP_E2E_REPEATED);
  f.data[7] ^= 1u;
  EXPECT(sgp_e2e_check(&r, &f) == SGP_E2E_WRONG_CRC);
  if (failures == 0) printf("firmware_proto from C99: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
