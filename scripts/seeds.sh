#!/usr/bin/env bash
# A seed study in one command: the same manifest under seeds 1..N, one run
# directory per seed, then `gaitfarm compare` over them (its CSV beside).
#
#   scripts/seeds.sh [N] [MANIFEST.toml] [OUT]      # default: 10, thesis, results/seeds
#
# GAITFARM names the binary (default: target/release/gaitfarm, else
# `gaitfarm` on PATH). Finished seeds are kept: rerunning resumes, and a
# complete seed is not run again. Extra `gaitfarm run` options can be given
# in GAITFARM_RUN_OPTIONS (e.g. "--only step-search --workers 2").
set -euo pipefail
n=${1:-10}
manifest=${2:-}
out=${3:-results/seeds}
bin=${GAITFARM:-}
if [ -z "$bin" ]; then
  if [ -x target/release/gaitfarm ]; then bin=target/release/gaitfarm; else bin=gaitfarm; fi
fi
dirs=()
for seed in $(seq 1 "$n"); do
  dir="$out/seed-$seed"
  dirs+=("$dir")
  if [ -f "$dir/run-complete" ]; then
    echo "seed $seed: complete in $dir" >&2
    continue
  fi
  # shellcheck disable=SC2086
  "$bin" run $manifest --seed "$seed" --out "$dir" --quiet ${GAITFARM_RUN_OPTIONS:-} >/dev/null
  echo "seed $seed: done in $dir" >&2
done
"$bin" compare "${dirs[@]}" --out "$out/compare.csv"
