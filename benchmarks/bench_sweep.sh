#!/bin/bash
# Sweep throughput on this machine: 8 grid-world runs (seeds 0..7) one by one with `skillab run`, then
# the same 8 runs as `skillab sweep -j 1` and `-j 2`. Prints the wall times, the speed-up of -j 2 over
# -j 1 (goal: >= 1.8x on 2 cores) and the sweep's overhead per run against the one-by-one runs
# (process start, status files, results.csv/summary.csv/index.html; plots are off).
#
#   benchmarks/bench_sweep.sh [BUILD_DIR] [extra overrides...]
#   BENCH_CONFIG=configs/experiment/topple.yaml   the experiment (default)
#   BENCH_RUNS=8                                  number of runs (seeds 0 .. N-1)
#   BENCH_RUNNER=PROGRAM                          run jobs with PROGRAM instead of skillab (--runner)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift || true
SKILLAB=$(realpath "$BUILD/bin/skillab")
CONFIG=${BENCH_CONFIG:-configs/experiment/topple.yaml}
N=${BENCH_RUNS:-8}
RUNNER=${BENCH_RUNNER:-$SKILLAB}
OVERRIDES=(simulator=grid renderer=sketch roadmap=grid_trm "$@")
OUT=$(mktemp -d /tmp/bench_sweep.XXXXXX)
trap 'rm -rf "$OUT"' EXIT

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { print b - a }'; }
calc() { awk "BEGIN { print $1 }"; }

echo "config: $CONFIG ${OVERRIDES[*]}; $N runs; runner: $RUNNER; $(nproc) CPUs"
# One by one, exactly as the sweep would start them.
t0=$(now)
for ((s = 0; s < N; s++)); do
  "$RUNNER" run --out "$OUT/serial/$s" --no-progress "$CONFIG" "${OVERRIDES[@]}" "seed=$s" \
    > "$OUT/serial-$s.log" 2>&1 || { echo "run seed=$s failed:"; tail -3 "$OUT/serial-$s.log"; exit 1; }
done
t1=$(now)
serial=$(elapsed "$t0" "$t1")

sweep() {  # sweep NAME WORKERS
  local a b
  a=$(now)
  "$SKILLAB" sweep "$CONFIG" "${OVERRIDES[@]}" "seed=range(0,$N)" --out "$OUT" --name "$1" -j "$2" \
    --runner "$RUNNER" --no-plots --no-progress > "$OUT/$1.log" 2>&1 || { tail -5 "$OUT/$1.log"; exit 1; }
  b=$(now)
  elapsed "$a" "$b"
}
j1=$(sweep j1 1)
j2=$(sweep j2 2)

printf "%-28s %8.2f s  (%.3f s a run)\n" "skillab run, one by one" "$serial" "$(calc "$serial / $N")"
printf "%-28s %8.2f s\n" "skillab sweep -j 1" "$j1"
printf "%-28s %8.2f s\n" "skillab sweep -j 2" "$j2"
printf "speed-up -j 2 over -j 1:     %.2fx (goal >= 1.8x)\n" "$(calc "$j1 / $j2")"
printf "sweep overhead per run:      %.1f ms (-j 1 against one by one)\n" \
  "$(calc "($j1 - $serial) * 1000 / $N")"
