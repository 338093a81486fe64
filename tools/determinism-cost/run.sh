#!/usr/bin/env bash
# Builds the benchmark against the kernel with glam's scalar-math (as shipped) and with glam's
# SIMD paths, and runs both, alternating, three times each.
set -euo pipefail
cd "$(dirname "$0")"
for v in scalar simd; do
  (cd "$v" && cargo build --release -q -p determinism-cost)
done
for i in 1 2 3; do
  for v in scalar simd; do
    printf '%-6s ' "$v"; "$v/target/release/determinism-cost"
  done
done
