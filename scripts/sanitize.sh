#!/usr/bin/env bash
# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer: a build with
# -DEMBANK_SANITIZE=ON in build-sanitize/ (RelWithDebInfo), then `ctest -L unit`. Any
# report ends its test's process with a non-zero status, so the test fails.
#   scripts/sanitize.sh                 # every unit test
#   scripts/sanitize.sh -R 'Scene|cli'  # extra ctest arguments select a subset
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
if [ ! -f build-sanitize/CMakeCache.txt ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMBANK_SANITIZE=ON >/dev/null
fi
cmake --build build-sanitize -j"$(nproc)"
export EMBANK_SHARED="${EMBANK_SHARED:-$(cd .. && pwd)/shared}"
cd build-sanitize
ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}" \
LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$(cd .. && pwd)/scripts/lsan.supp}" \
UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
OMP_NUM_THREADS=1 ctest -L unit --output-on-failure -j2 "$@"
