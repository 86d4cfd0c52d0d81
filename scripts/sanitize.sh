#!/usr/bin/env bash
# The sanitizer lanes: builds skillab under a sanitizer and runs tests under it.
#
#   asan  the `asan` preset (build-asan/, AddressSanitizer + UndefinedBehaviorSanitizer + the leak
#         check), all of it, then the `unit`, `integration` and `e2e` labels.
#   tsan  the `tsan` preset (build-tsan/, ThreadSanitizer), only the `threaded_tests` target (the
#         test binaries labelled `threads`) and the e2e binary, then the `threads` label and the
#         e2e tests that run with a render thread (EndToEnd.ThreadsDoNotChangeTheRun and, when the
#         Bullet world is built, EndToEnd.ToppleOnTheBulletWorld).
#
# Suppressions (tests/sanitizers/): lsan.supp for Debian's libOSMesa's own leaks, tsan.supp for
# what ThreadSanitizer reports inside uninstrumented Debian libraries. Each lane stops at the first
# report (halt_on_error) so a report fails its test. Prints the wall time of each lane's build and
# tests; exits non-zero when a lane failed (every lane asked for still runs).
#
#   scripts/sanitize.sh                    # both lanes
#   scripts/sanitize.sh --lane asan -j 2   # one lane, 2 build and test jobs (default: CPUs)
#   scripts/sanitize.sh --lane asan --labels unit      # fewer labels (a ctest -L regex)
#   scripts/sanitize.sh --lane tsan --tests 'World'    # a ctest -R regex instead of the lane's set
#   scripts/sanitize.sh --no-build         # the tests of builds made before
set -euo pipefail

cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)
lane=all
labels='^(unit|integration|e2e)$'
tests=
build=1

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case $1 in
    --lane) lane=${2:?--lane needs asan, tsan or all}; shift 2 ;;
    -j) jobs=${2:?-j needs a number}; shift 2 ;;
    --labels) labels=${2:?--labels needs a ctest label regex}; shift 2 ;;
    --tests) tests=${2:?--tests needs a ctest name regex}; shift 2 ;;
    --no-build) build=0; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "sanitize.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case $lane in asan | tsan | all) ;; *) echo "sanitize.sh: --lane is asan, tsan or all" >&2; exit 2 ;; esac
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "sanitize.sh: -j needs a positive number" >&2; exit 2; }

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
supp=$root/tests/sanitizers
summary=()
status=0

# run_ctest DIR ARGS...: ctest with the lane's environment; returns its code.
run_ctest() {
  local dir=$1
  shift
  ctest --test-dir "$dir" -j "$jobs" --output-on-failure --timeout 1800 "$@"
}

asan_lane() {
  local start built code
  start=$(date +%s)
  if ((build)); then
    cmake --preset asan "${launcher[@]}" >/dev/null
    nice cmake --build build-asan -j "$jobs"
  fi
  built=$(date +%s)
  # halt_on_error: the first report fails its test; UBSan prints a stack and fails too. The leak
  # check runs at exit, after the plugins were unloaded: the ASan build keeps a plugin's library
  # mapped (RTLD_NODELETE, core/src/loader.cpp), so a leak inside libOSMesa still has its frames
  # in libOSMesa.so and lsan.supp matches it.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$supp/lsan.supp:print_suppressions=0}
  set +e
  if [[ -n $tests ]]; then run_ctest build-asan -R "$tests"; else run_ctest build-asan -L "$labels"; fi
  code=$?
  set -e
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
  summary+=("asan: build $((built - start)) s, tests $(($(date +%s) - built)) s, exit $code")
  ((code == 0)) || status=1
}

tsan_lane() {
  local start built code code2=0
  start=$(date +%s)
  if ((build)); then
    cmake --preset tsan "${launcher[@]}" >/dev/null
    nice cmake --build build-tsan -j "$jobs" --target threaded_tests pipeline_e2e_test
  fi
  built=$(date +%s)
  # second_deadlock_stack: both stacks of a lock-order report. The suppressions are for Debian's
  # uninstrumented libraries only (tsan.supp says which and why).
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp}
  set +e
  if [[ -n $tests ]]; then
    run_ctest build-tsan -R "$tests"
    code=$?
  else
    # The kill-and-resume test runs three whole continual runs and their resumes: under TSan they
    # outlast its 600 s TIMEOUT property (which --timeout does not override), and its only thread
    # is the signal watcher, which RunCommand.Signals* exercise here.
    run_ctest build-tsan -L '^threads$' -E '^Resume\.KilledRunsResumeToTheUninterruptedFiles$'
    code=$?
    run_ctest build-tsan -R '^EndToEnd\.(ThreadsDoNotChangeTheRun|ToppleOnTheBulletWorld)$'
    code2=$?
  fi
  set -e
  unset TSAN_OPTIONS
  ((code != 0)) || code=$code2
  summary+=("tsan: build $((built - start)) s, tests $(($(date +%s) - built)) s, exit $code")
  ((code == 0)) || status=1
}

all_start=$(date +%s)
if [[ $lane == asan || $lane == all ]]; then asan_lane; fi
if [[ $lane == tsan || $lane == all ]]; then tsan_lane; fi
for line in "${summary[@]}"; do echo "sanitize.sh: $line"; done
echo "sanitize.sh: wall time $(($(date +%s) - all_start)) s, exit $status"
exit "$status"
