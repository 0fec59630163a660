#!/usr/bin/env bash
# Hardware-in-the-loop tests on a real vcan interface.
#
#   scripts/hil.sh BUILD_DIR SUITE        SUITE: tests (the HIL tests) | bench (the HIL benchmark)
#
# Where: if this kernel has vcan (vcan0 exists, or root can create it), the
# suite runs directly ("native vcan"). Otherwise it boots User-Mode Linux
# (Debian's user-mode-linux: /usr/bin/linux.uml) with the host's file system as
# root, loads can, can-raw, can-dev and vcan, creates vcan0 and runs the suite
# inside ("User-Mode Linux"). UML's exit status is not the suite's: the suite
# writes its exit code and log to a host directory that this script reads; the
# boot is wrapped in `timeout`. If neither is possible the script fails loudly
# (exit 1): HIL tests are never skipped.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 BUILD_DIR tests|bench" >&2; exit 2; }
build=$(cd "$1" && pwd)
suite=$2
src=$(cd "$(dirname "$0")/.." && pwd)
inner="$src/scripts/hil-inner.sh"
limit=${SLICEGRASP_HIL_TIMEOUT:-900}

native_vcan() {
  ip link show vcan0 >/dev/null 2>&1 && return 0
  [ "$(id -u)" -eq 0 ] || return 1
  modprobe vcan >/dev/null 2>&1 || true
  ip link add dev vcan0 type vcan >/dev/null 2>&1 && ip link set up vcan0
}

if native_vcan; then
  echo "hil: running on native vcan ($(uname -r))"
  SLICEGRASP_HIL_ENV="native vcan ($(uname -r))" exec timeout "$limit" "$inner" "$build" "$suite"
fi

uml=$(command -v linux.uml || true)
if [ -z "$uml" ]; then
  echo "hil: FAILED: this kernel has no vcan and User-Mode Linux is not installed" \
       "(apt-get install user-mode-linux kmod can-utils iproute2): the HIL tests cannot run" >&2
  exit 1
fi
moddir=$(ls -d /usr/lib/uml/modules/*/ 2>/dev/null | head -n 1)
[ -n "$moddir" ] || { echo "hil: FAILED: no UML modules under /usr/lib/uml/modules" >&2; exit 1; }
out=$(mktemp -d /tmp/slicegrasp-hil.XXXXXX)
trap 'rm -rf "$out"' EXIT
{
  echo '#!/bin/sh'
  echo 'PATH=/usr/sbin:/sbin:/usr/bin:/bin; export PATH'
  echo 'mount -t proc proc /proc; mount -t sysfs sysfs /sys'
  for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
    echo "insmod ${moddir}kernel/$m >>'$out/log' 2>&1 || echo 'insmod $m failed' >>'$out/log'"
  done
  echo 'ip link add dev vcan0 type vcan && ip link set up vcan0'
  echo "SLICEGRASP_HIL_TRIAL='${SLICEGRASP_HIL_TRIAL:-}' SLICEGRASP_HIL_ENV=\"User-Mode Linux \$(uname -r)\" '$inner' '$build' '$suite' >>'$out/log' 2>&1"
  echo "echo \$? > '$out/rc'"
  echo 'sync; halt -f'
} > "$out/init.sh"
chmod +x "$out/init.sh"
echo "hil: this kernel has no vcan: booting User-Mode Linux ($uml, modules $moddir)"
start=$(date +%s)
timeout "$limit" "$uml" mem=768M root=/dev/root rootfstype=hostfs rootflags=/ rw \
  init="$out/init.sh" con=null con0=null </dev/null >"$out/uml.log" 2>&1 || true
cat "$out/log" 2>/dev/null || true
if [ ! -f "$out/rc" ]; then
  echo "hil: FAILED: User-Mode Linux ended without a result after $(( $(date +%s) - start )) s; its console:" >&2
  tail -n 30 "$out/uml.log" >&2
  exit 1
fi
rc=$(cat "$out/rc")
echo "hil: suite '$suite' in User-Mode Linux exited $rc after $(( $(date +%s) - start )) s"
exit "$rc"
