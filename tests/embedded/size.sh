#!/usr/bin/env bash
# The firmware's code size (.text) on thumbv7em-none-eabihf for each set of the kernel's features,
# and how much of it is the kernel's own symbols. Prints a Markdown table (docs/performance.md).
set -euo pipefail
cd "$(dirname "$0")"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-../../target/embedded}"
sysroot=$(rustc --print sysroot)
tools="$sysroot/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
size="$tools/llvm-size"; nm="$tools/llvm-nm"
if [ ! -x "$size" ]; then
  rustup component add llvm-tools >/dev/null 2>&1 || true
fi
[ -x "$size" ] || size=$(command -v llvm-size)
[ -x "$nm" ] || nm=$(command -v llvm-nm)
elf="$CARGO_TARGET_DIR/thumbv7em-none-eabihf/release/fuji-firmware"
echo "| kernel features | firmware .text (bytes) | of which kernel symbols (bytes) |"
echo "| --- | ---: | ---: |"
for set in "" "motion" "dof" "path" "photons" "motion,dof,path,photons"; do
  cargo build --release --quiet --no-default-features ${set:+--features "$set"}
  text=$("$size" -A "$elf" | awk '$1 == ".text" {print $2}')
  kernel=$("$nm" --print-size --radix=d -C "$elf" | awk '$3 ~ /^[tT]$/ && $4 ~ /^(<)?fuji_kernel::/ {s += $2} END {print s + 0}')
  echo "| ${set:-none} | $text | $kernel |"
done
