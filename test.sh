#!/usr/bin/env bash
# Sets up what is missing, builds, and runs every test through ctest.
# Idempotent: a second run with nothing changed only re-runs the tests.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/setup.sh
./scripts/build.sh
export EMBANK_SHARED="${EMBANK_SHARED:-$(cd .. && pwd)/shared}"
cd build
OMP_NUM_THREADS=1 ctest --output-on-failure -j2 "$@"
