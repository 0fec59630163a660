#!/usr/bin/env bash
# Runs every slicegrasp test: installs dependencies, then builds and tests the
# release configuration (with the on-board images under QEMU and the CAN
# hardware-in-the-loop tests hil.tests and hil.bench: scripts/hil.sh runs them
# on vcan, booting User-Mode Linux when this kernel has no CAN, about 2.5
# minutes), the AddressSanitizer + UBSan configuration, the core's suites with
# Real = float (as the Cortex-M4F runs them) and the aarch64 cross build.
# Exit status is non-zero when anything fails. Used verbatim by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/install-deps.sh

# release also builds the Cortex-M7 and M4F on-board images and runs them
# under qemu-system-arm (firmware/onboard_plan); float runs the core's suites
# and benchmarks with Real = float (no host tools); aarch64 runs the core's
# suites under qemu-aarch64.
for preset in release sanitize float aarch64; do
  echo "==== ${preset}: configure, build, test"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  ctest --preset "${preset}" -j "${jobs}"
done
echo "==== on-board report"
./scripts/onboard-report.sh build
echo "==== all test configurations passed"
