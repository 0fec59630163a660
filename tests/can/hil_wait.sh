# Sourced by the HIL scripts (scripts/hil-inner.sh, tests/can/hil_canlog.sh).
# wait_for FILE PATTERN [TENTHS]: waits (up to TENTHS tenths of a second,
# default 10 s) until FILE contains PATTERN, e.g. a started logger's
# "recording" line, which it prints once its socket is bound. Non-zero on timeout.
wait_for() { i=0; while ! grep -q "$2" "$1" 2>/dev/null; do i=$((i + 1)); [ $i -gt "${3:-100}" ] && return 1; sleep 0.1; done; }
