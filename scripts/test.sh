#!/usr/bin/env bash
# Runs the whole test suite from a clean checkout: installs what is missing, builds, runs CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test-deps
ctest --test-dir build -j "$(nproc 2>/dev/null || echo 2)" --output-on-failure --timeout 900
