#!/usr/bin/env bash
# The second command of the README: sets up, builds and runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 600
