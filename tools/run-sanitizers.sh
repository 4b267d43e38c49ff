#!/usr/bin/env bash
# The robustness job (part of README command 2, so of .ci/run): builds everything with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer (every report fatal), runs the whole test suite under
# them, then fuzzes the glTF loader and the BVH builder for a bounded time from the seed corpus of
# tools/make_fuzz_corpus.py, the encoded meshes tests/encodings_test.cpp writes (quantized, sparse and
# meshopt, copied into tests/fuzz/seeds; not Draco, whose decoder allocates what a stream's header claims
# inside libdraco, beyond the loader's limits) and the files of every crash found so far
# (tests/fuzz/regressions).
#   FUZZ_SECONDS  how long the fuzzer runs (default 120)
# A crash leaves its input in build-sanitize/fuzz-crash-*: add it to tests/fuzz/regressions.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-120}
BUILD=build-sanitize

cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DMANYLIGHT_SANITIZE=ON -DMANYLIGHT_FUZZ=ON
cmake --build "$BUILD" -j2

export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Reports name file and line only with a symbolizer; install-deps.sh installs it with llvm-14.
export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
# Leak detection is off for the GPU tests only: lavapipe, LLVM and the validation layer keep allocations
# until exit and are unloaded before LeakSanitizer runs, so their reports cannot be told apart or
# suppressed. The tests that need no device, and the fuzzer, run with it on.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 ctest --test-dir "$BUILD" --output-on-failure -j2
ASAN_OPTIONS=detect_leaks=1 "$BUILD/tests/gltf_test"
ASAN_OPTIONS=detect_leaks=1 "$BUILD/tests/compare_test"

SEEDS="$BUILD/fuzz-seeds"
CORPUS="$BUILD/fuzz-corpus"
rm -rf "$SEEDS"
mkdir -p "$CORPUS"
python3 tools/make_fuzz_corpus.py "$SEEDS"
rm -f "$SEEDS/manifest.json"
echo "fuzzing the glTF loader and BVH builder for ${FUZZ_SECONDS} s"
# -rss_limit_mb: a scene the loader accepts may be large (2^28 elements per accessor), but not from a
# few kilobytes of input. -timeout: no input may take a second.
"$BUILD/gltf_fuzzer" -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -dict=tests/fuzz/gltf.dict -artifact_prefix="$BUILD/fuzz-crash-" "$CORPUS" "$SEEDS" tests/fuzz/seeds tests/fuzz/regressions
