#!/usr/bin/env bash
# Sets up what is missing, builds, runs the default scene and says where its results are.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/setup.sh
./scripts/build.sh
scene=scenes/levee/levee.toml
out=results/levee
./build/bin/embank run "$scene" -o "$out" "$@"
echo "demo: results in $out/results.h5 (open $out/results.xdmf in ParaView), summary in $out/summary.json"
