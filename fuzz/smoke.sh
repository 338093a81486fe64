#!/usr/bin/env bash
# A short libFuzzer run of every fuzz target (default 30 s each; `fuzz/smoke.sh SECONDS`), from a
# fresh corpus seeded with fuzz/seeds, at the limits the long runs use: a crash, a hang past 60 s
# or an allocation past 2 GB fails the script. Installs nightly Rust and cargo-fuzz if missing.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-30}
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --version 0.13.2 --locked
cargo +nightly fuzz build -O
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
for target in $(cargo +nightly fuzz list); do
  mkdir -p "$corpus/$target"
  seeds=()
  [ -d "seeds/$target" ] && seeds=("seeds/$target")
  echo "fuzz $target for ${seconds} s"
  log="$corpus/$target.log"
  if ! cargo +nightly fuzz run -O "$target" "$corpus/$target" "${seeds[@]}" -- \
    -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -timeout=60 \
    -print_final_stats=1 >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "fuzz target $target failed (its input is in fuzz/artifacts/$target)" >&2
    exit 1
  fi
  grep -E '^stat::(number_of_executed_units|peak_rss_mb)' "$log"
done
