#!/usr/bin/env bash
# The main job until a model exists: import real motion capture into a HumanML3D-layout dataset,
# describe it, and write one clip's features and joints back as a BVH for Blender/Unity/Unreal.
set -euo pipefail
shared=${1:-../shared}
out=${2:-build/demo}
bin=build/phasefusion
mkdir -p "$out"
rm -rf "$out/cmu"
"$bin" import --bvh "$shared/data/cmu" --labels "$shared/data/cmu/labels.tsv" --out "$out/cmu"
"$bin" info "$out/cmu"
id=$(head -n 1 "$out/cmu/train.txt")
"$bin" export --in "$out/cmu/new_joint_vecs/$id.npy" --out "$out/$id.bvh"
"$bin" info "$out/$id.bvh"
echo "demo: dataset $out/cmu, features $out/cmu/new_joint_vecs/$id.npy, BVH $out/$id.bvh"
