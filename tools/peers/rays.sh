#!/usr/bin/env bash
# fuji's ray queries against Embree 4 on the same rays, one core each (taskset -c 1):
#   tools/peers/rays.sh [MESH.obj ...]      (default: every mesh in assets/models)
# Sets up a Python environment for the peers in target/peers-venv (PyPI: embreex, numpy) the
# first time. Prints one table row per mesh and ray set: Mrays/s for closest and any hits (best
# of three, tracing only, build excluded) for fuji and Embree, their ratios, and how many rays
# hit the same triangle.
set -euo pipefail
cd "$(dirname "$0")/../.."
. tools/peers/setup.sh
peers_setup embreex,numpy "embreex==4.4.0.post1" "numpy<3"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
meshes=("$@")
[ ${#meshes[@]} -gt 0 ] || meshes=(assets/models/*.obj)

best() { # best Mrays/s of three `fuji rays` runs: best ARGS...
  local b=0 m
  for _ in 1 2 3; do
    m=$($pin "$fuji" rays "$@" --threads 1 | sed -nE 's/.* ([0-9.]+) Mrays\/s.*/\1/p')
    b=$(python3 -c "print(max($b, $m))")
  done
  echo "$b"
}

echo "| mesh | triangles | rays | fuji closest | Embree closest | ratio | fuji any | Embree occluded | ratio | same hit |"
echo "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for mesh in "${meshes[@]}"; do
  name=$(basename "$mesh" .obj)
  $pin "$venv/bin/python" tools/peers/embree_rays.py "$mesh" "$work/$name" > "$work/$name.embree.txt"
  tris=$(sed -nE 's/.*triangles=([0-9]+).*/\1/p' "$work/$name.embree.txt")
  for set in coherent incoherent; do
    rays="$work/$name.$set.npy"
    line=$(grep "embree $set " "$work/$name.embree.txt")
    ec=$(echo "$line" | sed -nE 's/.*closest_mrays=([0-9.]+).*/\1/p')
    ea=$(echo "$line" | sed -nE 's/.*any_mrays=([0-9.]+).*/\1/p')
    fc=$(best "$mesh" --rays "$rays")
    fa=$(best "$mesh" --rays "$rays" --any)
    "$fuji" rays "$mesh" --rays "$rays" --out "$work/$name.$set.fuji.npz" --threads 1 > /dev/null
    same=$("$venv/bin/python" -c "
import numpy as np
f = np.load('$work/$name.$set.fuji.npz')['index']
e = np.load('$work/$name.$set.embree.npy')
print(f'{np.mean(f == e) * 100:.3f} %')")
    n=$(echo "$line" | sed -nE 's/.* rays=([0-9]+) .*/\1/p')
    python3 -c "print(f'| $name | $tris | $set ($n) | {$fc:.2f} | {$ec:.2f} | {$fc/$ec:.2f}x | {$fa:.2f} | {$ea:.2f} | {$fa/$ea:.2f}x | $same |')"
  done
done
