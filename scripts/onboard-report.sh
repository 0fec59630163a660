#!/usr/bin/env bash
# Prints the on-board images' bill: section sizes, static RAM, stack, and the
# cost of one plan in executed instructions and at 480 MHz.
#
# Usage: scripts/onboard-report.sh [HOST_BUILD_DIR]   (default: build)
# The images are those the host build made under HOST_BUILD_DIR/onboard/ (see
# firmware/onboard_plan/CMakeLists.txt). Each runs once under qemu-system-arm
# with -icount shift=0 (one instruction per virtual nanosecond, deterministic);
# the image converts its SysTick ticks to instructions with a calibration loop
# of known length. Time at 480 MHz assumes one instruction per cycle: a
# Cortex-M7 can dual-issue but also stalls on memory, so take it as an estimate.
# Exit status 1 when an image is missing or fails to run; targets that are
# missed are reported, not failed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
ram_target_kib=256
insn_target=50000000
mhz=480

# sizes ELF: prints ".text(+exidx) .data .bss .stack" of an image.
sizes() {
  arm-none-eabi-size -A "$1" | awk '
    $1==".text"{t=$2} $1==".ARM.exidx"{t+=$2} $1==".data"{d=$2} $1==".bss"{b=$2} $1==".stack"{s=$2}
    END{print t+0, d+0, b+0, s+0}'
}
# run MACHINE CPU ELF: runs an image as the CTest entries do (RunOnboard.cmake)
# and prints its report; non-zero when it is missing or fails.
run() {
  local machine=$1 cpu=$2 elf=$3 txt
  if [ ! -f "$elf" ]; then
    echo "onboard-report: $elf not found (build the host preset first: cmake --build --preset release)" >&2
    return 1
  fi
  txt=$(mktemp)
  if ! cmake -DQEMU="$(command -v qemu-system-arm)" -DMACHINE="$machine" -DCPU="$cpu" -DIMAGE="$elf" \
         -DOUT="$txt" -DTIMEOUT=900 -P "$root/firmware/onboard_plan/RunOnboard.cmake" >/dev/null 2>&1; then
    echo "onboard-report: $elf failed under QEMU:" >&2; cat "$txt" >&2; rm -f "$txt"; return 1
  fi
  cat "$txt"
  rm -f "$txt"
}

# load ELF MACHINE CPU: runs an image and sets out (its report), text, data,
# bss, stack and ram (static RAM, bytes); non-zero when it is missing or fails.
load() {
  out=$(run "$2" "$3" "$1") || return 1
  read -r text data bss stack < <(sizes "$1")
  ram=$((stack + data + bss))
}
# get KEY: the value of KEY=... in the last loaded image's report.
get() { sed -n "s/^$1=//p" <<<"$out"; }

printf '| image | board | .text | .data | .bss | stack reserved | static RAM | stack used | plan instructions | at %d MHz | grasps (found / evaluated / skipped for facets) |\n' "$mhz"
printf '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n'
status=0
notes=()
for spec in cortex-m7:mps2-an500:cortex-m7 cortex-m4f:mps2-an386:cortex-m4; do
  IFS=: read -r name machine cpu <<<"$spec"
  elf="$build/onboard/$name/firmware/onboard_plan/onboard_plan.elf"
  load "$elf" "$machine" "$cpu" || { status=1; continue; }
  insns=$(get plan_instructions)
  ms=$(awk -v i="$insns" -v m="$mhz" 'BEGIN{printf "%.1f ms", i / (m * 1e3)}')
  printf '| %s | %s | %d | %d | %d | %d | %d (%.1f KiB) | %d | %d | %s | %s / %s / %s |\n' \
    "$name" "$machine" "$text" "$data" "$bss" "$stack" "$ram" "$(awk -v r="$ram" 'BEGIN{print r/1024}')" \
    "$(get stack_used_bytes)" "$insns" "$ms" "$(get found)" "$(get evaluated)" "$(get hull_capacity_errors)"
  [ "$ram" -le $((ram_target_kib * 1024)) ] || notes+=("$name: static RAM $ram B is over the ${ram_target_kib} KiB target")
  [ "$insns" -le "$insn_target" ] || notes+=("$name: $insns instructions per plan, over the target of $insn_target")
done
for n in "${notes[@]+"${notes[@]}"}"; do echo "target missed: $n"; done

# The node images (firmware/node_mps2): the gripper node's logic with stub peripherals.
echo
printf '| node image | board | .text | .data | .bss | stack reserved | static RAM | stack used | frames sent in its scripted 1 s | check |\n'
printf '|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n'
for spec in cortex-m7:mps2-an500:cortex-m7 cortex-m4f:mps2-an386:cortex-m4; do
  IFS=: read -r name machine cpu <<<"$spec"
  elf="$build/onboard/$name/firmware/node_mps2/node_image.elf"
  load "$elf" "$machine" "$cpu" || { status=1; continue; }
  printf '| %s | %s | %d | %d | %d | %d | %d | %d | %d | %s |\n' "$name" "$machine" "$text" "$data" "$bss" \
    "$stack" "$ram" "$(get stack_used)" "$(get tx_frames)" "$(get node_check)"
done
exit $status
