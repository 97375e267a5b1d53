#!/usr/bin/env bash
# `make stress`: the main job as a stranger meets it, on a busy machine. From a fresh clone of this
# checkout (its committed HEAD), with a busy loop pinned on core 0 the whole time:
#   1. `make reproduce FORCE=1` three times in a row (STRESS_RUNS); each must pass;
#   2. the results of two of them compared (tools/compare_results.py: identical apart from the columns
#      that time the computer);
#   3. `timeout -s INT 40 make reproduce FORCE=1` (Ctrl-C to the whole process group after 40 s), then a
#      plain `make reproduce`, which must complete.
# It prints one line per step and exits non-zero at the first one that fails; each step's log is kept in
# STRESS_DIR (default: a new directory under /tmp), named in the output.
set -uo pipefail

SOURCE="$(cd "$(dirname "$0")/.." && pwd)"
RUNS="${STRESS_RUNS:-3}"
INTERRUPT_AFTER_S="${STRESS_INTERRUPT_S:-40}"
WORK="${STRESS_DIR:-$(mktemp -d /tmp/parking-stress.XXXXXX)}"
mkdir -p "$WORK"
CLONE="$WORK/clone"

say() { printf '%s  %s\n' "$(date -u +%H:%M:%S)" "$*"; }
fail() { say "FAILED: $*"; exit 1; }

command -v taskset >/dev/null || fail "taskset (util-linux) is needed to pin the busy loop"
rm -rf "$CLONE"
git clone --quiet "$SOURCE" "$CLONE" || fail "git clone $SOURCE"
say "fresh clone of $(git -C "$CLONE" rev-parse --short HEAD) in $CLONE; logs in $WORK"
cd "$CLONE" || exit 1

# The load: one core kept busy by another process for the whole run (ended however this script ends).
taskset -c 0 python3 -c 'while True: pass' &
BUSY=$!
trap 'kill "$BUSY" 2>/dev/null' EXIT
say "busy loop pid $BUSY pinned on core 0"

step() {  # step NAME COMMAND...: run, time, log; 0 or the command's status
    local name="$1"; shift
    local t0=$SECONDS
    "$@" >"$WORK/$name.log" 2>&1
    local status=$?
    say "$name: exit $status in $((SECONDS - t0)) s ($*)"
    return $status
}

step setup make setup || fail "make setup (see $WORK/setup.log)"
for i in $(seq 1 "$RUNS"); do
    step "reproduce_$i" make reproduce FORCE=1 || fail "run $i of $RUNS (see $WORK/reproduce_$i.log)"
    grep -E '^[0-9]+ ran' "$WORK/reproduce_$i.log" | tail -1 | sed 's/^/          /'
    rm -rf "$WORK/results_$i" && cp -r data/results "$WORK/results_$i"
done
if [ "$RUNS" -ge 2 ]; then
    step compare .venv/bin/python tools/compare_results.py "$WORK/results_1" "$WORK/results_2" \
        || fail "the results of runs 1 and 2 differ (see $WORK/compare.log)"
    echo "          $(grep -c '^ok' "$WORK/compare.log") CSV files identical apart from the timing columns"
fi
step interrupt timeout -s INT "$INTERRUPT_AFTER_S" make reproduce FORCE=1
status=$?
[ "$status" -ne 0 ] || fail "the interrupted run finished within ${INTERRUPT_AFTER_S} s: nothing was interrupted"
grep -E 'interrupted|not run' "$WORK/interrupt.log" | tail -3 | sed 's/^/          /'
step after_interrupt make reproduce || fail "make reproduce after the interrupt (see $WORK/after_interrupt.log)"
grep -E '^[0-9]+ ran|up to date' "$WORK/after_interrupt.log" | tail -1 | sed 's/^/          /'
say "passed: $RUNS of $RUNS forced runs under load, results identical apart from timings, interrupted run completed"
