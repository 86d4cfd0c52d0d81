#!/usr/bin/env bash
# Builds skillab with AddressSanitizer + UndefinedBehaviorSanitizer (the `asan` preset: build-asan/,
# SKILLAB_SANITIZE=address) and runs the in-process tests (the `unit` label) under them, with the
# LeakSanitizer suppressions for Debian's libOSMesa (tests/sanitizers/lsan.supp). Prints the wall
# time of the build and of the tests; exits with ctest's code (0: every test passed, nothing
# reported).
#
#   scripts/sanitize.sh            # build-asan/, ctest -L unit
#   scripts/sanitize.sh -j 1       # fewer build jobs (default: the number of CPUs)
#   SKILLAB_SANITIZE_LABEL=integration scripts/sanitize.sh   # another label
set -euo pipefail

cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)
if [[ "${1:-}" == "-j" && -n "${2:-}" ]]; then jobs=$2; fi
label=${SKILLAB_SANITIZE_LABEL:-unit}

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

start=$(date +%s)
cmake --preset asan "${launcher[@]}" >/dev/null
nice cmake --build build-asan -j "$jobs"
built=$(date +%s)

# halt_on_error: the first report fails its test; UBSan prints a stack and fails too.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/sanitizers/lsan.supp}

set +e
ctest --test-dir build-asan -L "$label" -j "$jobs" --output-on-failure
code=$?
set -e
done_at=$(date +%s)
echo "sanitize.sh: label '$label': build $((built - start)) s, tests $((done_at - built)) s," \
  "exit $code"
exit "$code"
