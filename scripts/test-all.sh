#!/usr/bin/env bash
# Runs every slicegrasp test: installs dependencies, then builds and tests the
# release configuration and the AddressSanitizer + UBSan configuration. The
# release configuration includes the CAN hardware-in-the-loop tests (hil.tests,
# hil.bench): scripts/hil.sh runs them on vcan, booting User-Mode Linux when
# this kernel has no CAN (about 2.5 minutes).
# Exit status is non-zero when anything fails. Used verbatim by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/install-deps.sh

for preset in release sanitize; do
  echo "==== ${preset}: configure, build, test"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  ctest --preset "${preset}" -j "${jobs}"
done
echo "==== all test configurations passed"
