#!/usr/bin/env bash
# fuji against Mitsuba 3 end to end on one core each (taskset -c 1): the bunny on a floor under
# one point light, direct light only, 512 x 512 (tools/peers/mitsuba_bunny.toml):
#   tools/peers/bunny.sh [SPP]      (default 16)
# Sets up target/peers-venv (PyPI: mitsuba 3.9.1, numpy, OpenEXR) the first time. Runs fuji and
# Mitsuba in turn three times (this machine's speed drifts within minutes), each Mitsuba run the
# best of three renders of its loaded scene; prints each fuji render line (the whole
# `fuji render` and its render phase), each Mitsuba time, and `fuji compare` of the two images
# (PSNR: the gap is sampling noise).
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/peers/setup.sh
peers_setup mitsuba,OpenEXR "mitsuba==3.9.1" "numpy<3" "OpenEXR>=3.3,<4"
spp=${1:-16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for k in 1 2 3; do
  rm -f "$work/fuji.exr"
  $pin "$fuji" render tools/peers/mitsuba_bunny.toml --spp "$spp" --threads 1 -o "$work/fuji.exr" \
    | tee -a "$work/fuji.txt" | sed -E 's/^rendered .* in/fuji run '"$k"':/'
  rm -f "$work/mitsuba.exr"
  $pin "$venv/bin/python" tools/peers/mitsuba_bunny.py assets/models/stanford-bunny.obj "$spp" \
    "$work/mitsuba.exr" | sed -E 's/^/mitsuba run '"$k"': /'
done
"$fuji" compare "$work/fuji.exr" "$work/mitsuba.exr"
