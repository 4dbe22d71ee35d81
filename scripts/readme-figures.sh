#!/usr/bin/env bash
# Copies the two figures the README shows (docs/figures/path-stasis+cyclic.png and
# docs/figures/times.png) from a finished `unstuck reproduce` run, default results/. Run it after
# the default command whenever the model or its calibration changes.
set -euo pipefail
cd "$(dirname "$0")/.."
results="${1:-results}"
figures=(path-stasis+cyclic times)
for f in "${figures[@]}"; do
  if [ ! -f "$results/figures/$f.png" ]; then
    echo "readme-figures: no $results/figures/$f.png (run 'unstuck reproduce --out $results' first)" >&2
    exit 2
  fi
done
mkdir -p docs/figures
for f in "${figures[@]}"; do
  cp "$results/figures/$f.png" "docs/figures/$f.png.tmp"
  mv "docs/figures/$f.png.tmp" "docs/figures/$f.png"
done
echo "updated: ${figures[*]/#/docs/figures/} (.png)"
