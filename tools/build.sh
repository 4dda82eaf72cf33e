#!/usr/bin/env bash
# Installs the Debian packages (tools/setup.sh) and builds brickkit in Release into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(nproc)"
