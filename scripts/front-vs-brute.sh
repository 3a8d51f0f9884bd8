#!/usr/bin/env bash
# The Pareto search against a brute force: designs/study-planar-front.yaml (256 samples and
# 768 NSGA-II children: 1024 designs) and the same design space at 4096 Sobol samples
# without the search, compared by `redarm compare` (coverage both ways, hypervolumes
# against one reference). About 12 minutes on 2 cores in release. Usage:
#   scripts/front-vs-brute.sh [OUT_DIR]      (default: studies/front-vs-brute)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-studies/front-vs-brute}"
mkdir -p "$out"
cargo build --release --quiet
bin=target/release/redarm
brute="$out/brute.yaml"
sed -e 's/^name: planar-front$/name: planar-front-brute/' \
    -e 's/^sampler: .*/sampler: { type: sobol, count: 4096, seed: 7 }/' \
    -e '/^pareto_search:/d' -e 's/^sensitivity: .*/sensitivity: { enabled: false }/' \
    -e 's#^base: planar-3r.yaml#base: '"$PWD"'/designs/planar-3r.yaml#' \
    -e 's#^scenes: \[../obstacles/wall.yaml\]#scenes: ['"$PWD"'/obstacles/wall.yaml]#' \
    designs/study-planar-front.yaml > "$brute"
"$bin" study designs/study-planar-front.yaml --out "$out/search" --force
"$bin" study "$brute" --out "$out/brute" --force
"$bin" compare "$out/search" "$out/brute" --out "$out/compare.md"
sed -n '/^# Fronts compared/,$p' "$out/compare.md"
