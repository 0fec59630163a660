#!/usr/bin/env bash
# Installs slicegrasp's build and test dependencies from Debian's archive.
# Idempotent: packages already present are skipped, so a warm machine pays nothing.
# Runs apt-get as root, or through sudo when not root.
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config   # compiler and build system (CMake >= 3.25 on Debian 12)
  libeigen3-dev                      # fixed-size linear algebra in core/
  doctest-dev                        # unit tests
  libassimp-dev assimp-testmodels    # mesh loading in host_tools/, real test objects
  nlohmann-json3-dev                 # JSON output of host tools
  libcli11-dev                       # command-line parsing of host tools
  libqhull-dev                       # reference convex hulls, tests and benchmarks only
  libccd-dev                         # mesh refinement (core/refine): GJK/MPR collision tests
  python3                            # build step: the on-board image's sample (firmware/onboard_plan)
  gcc-arm-none-eabi binutils-arm-none-eabi          # Cortex-M7 / M4F cross compiler (toolchains/)
  libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib  # its C library (libm) and C++ headers
  qemu-system-arm                    # runs the on-board images (mps2-an500, mps2-an386)
  g++-aarch64-linux-gnu binutils-aarch64-linux-gnu libc6-dev-arm64-cross  # aarch64 Linux cross build
  qemu-user                          # qemu-aarch64: runs the aarch64 test suites
  user-mode-linux kmod iproute2      # HIL tests: a kernel with vcan when the host's has none
  can-utils python3-can              # HIL tests: independent CAN peers (cansend/candump, python-can)
  chromium                           # host.render.html_screenshot: headless screenshot of the 3-D view page
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
