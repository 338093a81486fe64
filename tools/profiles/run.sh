#!/usr/bin/env bash
# Debug and release builds render the same bits: every golden scene (and the built-in one),
# small, rendered by the dev-profile `fuji` (the kernel and the harness unoptimised) and by the
# release one, the two EXR files compared byte for byte.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build -q -p fuji-harness
cargo build -q -p fuji-harness --release
out=target/profiles
rm -rf "$out" && mkdir -p "$out"
scenes=("" golden/*.toml)
count=0
for scene in "${scenes[@]}"; do
  name=$(basename "${scene:-default}" .toml)
  for profile in debug release; do
    target/$profile/fuji render $scene --width 40 --height 28 --spp 2 -o "$out/$name.$profile.exr" >/dev/null
  done
  if ! cmp -s "$out/$name.debug.exr" "$out/$name.release.exr"; then
    echo "debug and release differ on $name" >&2
    exit 1
  fi
  count=$((count + 1))
done
echo "debug and release builds: the same bits on $count scenes"
