#!/usr/bin/env bash
# Development build: C++ core, tests, apps and the Python module copied into python/freeswing,
# so `PYTHONPATH=python pytest tests/python` runs against this tree. BUILD_DIR overrides ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build/dev}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFREESWING_BUILD_TESTS=ON \
  -DFREESWING_DEV_INPLACE=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
