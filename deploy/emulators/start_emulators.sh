#!/usr/bin/env bash
# Start N headless AndroidWorld emulators, wait until each has booted, print the device pool spec.
#
#   deploy/emulators/start_emulators.sh --count 4            # start, wait, adb root, print the spec
#   deploy/emulators/start_emulators.sh --count 4 --dry-run  # only print the commands
#
# Every other option goes to plan.py (--avd, --emulator, --adb, --base-port, --grpc-base, --extra).
# Environment: PYTHON (python3), LOG_DIR (emulator logs), BOOT_TIMEOUT (seconds, default 600).
# Untested in this repository's CI: there is no emulator there; plan.py's commands are unit-tested.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
PY=${PYTHON:-python3}
LOG_DIR=${LOG_DIR:-${TMPDIR:-/tmp}/openmobile-emulators}
BOOT_TIMEOUT=${BOOT_TIMEOUT:-600}
DRY_RUN=0
ARGS=()
for arg in "$@"; do
  case "$arg" in
    --dry-run) DRY_RUN=1 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) ARGS+=("$arg") ;;
  esac
done

plan() { "$PY" "$HERE/plan.py" ${ARGS[@]+"${ARGS[@]}"} "$@"; }

if [ "$DRY_RUN" = 1 ]; then
  plan --emit all
  exit 0
fi

mkdir -p "$LOG_DIR"
i=0
while IFS= read -r cmd; do
  echo "+ $cmd" >&2
  eval "nohup $cmd >\"$LOG_DIR/emulator-$i.log\" 2>&1 &"
  i=$((i + 1))
done < <(plan --emit start)

TIMEOUT=""
command -v timeout >/dev/null 2>&1 && TIMEOUT="timeout 30"  # coreutils; absent on stock macOS
deadline=$((SECONDS + BOOT_TIMEOUT))
while IFS= read -r probe; do
  echo "+ waiting: $probe" >&2
  until [ "$(eval "$TIMEOUT $probe" 2>/dev/null | tr -d '\r[:space:]')" = "1" ]; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      echo "error: not booted after ${BOOT_TIMEOUT}s: $probe (logs in $LOG_DIR)" >&2
      exit 1
    fi
    sleep 2
  done
done < <(plan --emit wait)

while IFS= read -r cmd; do
  echo "+ $cmd" >&2
  eval "$cmd" >&2 || echo "warning: '$cmd' failed: app_data resets need root (use pm_clear instead)" >&2
done < <(plan --emit root)

plan --emit spec
