#!/usr/bin/env bash
# fuji's final-gathered photon maps against Mitsuba 3's path tracer on the golden Cornell box,
# one core each (taskset -c 1), errors against the same reference (fuji's path tracer with
# interreflection, `integrator=gi`, at REFERENCE_SPP samples):
#   tools/peers/cornell.sh [REFERENCE_SPP] [MITSUBA_SPP ...]     (defaults: 8192; 16 64 256 1024)
# Sets up target/peers-venv (PyPI: mitsuba 3.9.1, numpy, OpenEXR) the first time. The reference
# is rendered once on every core and cached under target/peers/cornell (the thread count changes
# no bit); then fuji's study runs on one core and Mitsuba renders on one core. Prints fuji's study
# table, then Mitsuba's: time, RMSE and PSNR for each sample count.
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/peers/setup.sh
peers_setup mitsuba,OpenEXR "mitsuba==3.9.1" "numpy<3" "OpenEXR>=3.3,<4"
reference_spp=${1:-8192}
shift || true
mitsuba_spp=("$@")
[ ${#mitsuba_spp[@]} -gt 0 ] || mitsuba_spp=(16 64 256 1024)
out=target/peers/cornell
study=(study golden/cornell.toml --reference "spp=$reference_spp" -o "$out" --runs 1)
# The reference alone, on every core: a study of one cheap setting of the same knobs caches it.
"$fuji" "${study[@]}" --vary final_gather=off --vary gather_rays=8 --vary spp=1 > /dev/null
$pin "$fuji" "${study[@]}" --threads 1 \
  --vary final_gather=off,precomputed,estimate --vary gather_rays=8,32 --vary spp=4,16
reference=$(ls -t "$out"/cache/*.exr | head -1)
$pin "$venv/bin/python" tools/peers/mitsuba_cornell.py "$reference" "${mitsuba_spp[@]}"
