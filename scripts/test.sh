#!/usr/bin/env bash
# Runs the whole test suite from a clean checkout: installs what is missing, builds everything into
# build/ (what scripts/setup.sh built is reused: the tests, benchmarks, the other plugins and the
# Python module are added), runs CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test-deps --all
ctest --test-dir build -j "$(nproc 2>/dev/null || echo 2)" --output-on-failure --timeout 900
