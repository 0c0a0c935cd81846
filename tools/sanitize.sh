#!/usr/bin/env bash
# The C++ test suite (default tier) built with AddressSanitizer and UndefinedBehaviorSanitizer
# (plus float-cast-overflow, which -fsanitize=undefined leaves out), at -O1 with debug info.
# Only the core library and the test binary are built (no Python module, apps or benchmarks), and
# without CasADi (the ocp controller: its prebuilt wheel libraries are not instrumented).
# Any report fails the run. .ci/run calls it (through tools/setup.sh test-sanitize) after the
# normal suite; BUILD_DIR overrides build/sanitize.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build/sanitize}
SAN="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O1 -g $SAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN" \
  -DFREESWING_BUILD_TESTS=ON -DFREESWING_BUILD_PYTHON=OFF -DFREESWING_BUILD_APPS=OFF \
  -DFREESWING_WITH_CASADI=OFF >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target freeswing_tests freeswing_examples
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1:strict_init_order=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" -LE slow
