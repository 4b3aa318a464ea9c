#!/usr/bin/env bash
# Issue 28's goals, measured (see bench/RESULTS.md, "Sweeps and the stage
# cache"):
#
#   1. a sweep of random-courses.spacing-m over 3 values x N seeds against
#      the N seed runs alone (no cache), wall time;
#   2. a second identical `gaitfarm run` to a new --out against the first
#      (a fresh cache), wall time.
#
#   bench/sweep.sh [MANIFEST.toml] [SEEDS] [ONLY]   # default: thesis, 10, all
#
# GAITFARM names the binary (default target/release/gaitfarm); the runs use
# GF_WORKERS workers (default 2) and a fresh cache under $OUT (default
# bench/out/sweep), never the user's. GF_PARTS picks the measurements
# ("sweep rerun" by default: both). Prints `key value` lines.
set -euo pipefail
manifest=${1:-}
seeds=${2:-10}
only=${3:-}
bin=${GAITFARM:-target/release/gaitfarm}
out=${OUT:-bench/out/sweep}
workers=${GF_WORKERS:-2}
rm -rf "$out"
mkdir -p "$out"
chmod 700 "$out"
only_args=()
if [ -n "$only" ]; then only_args=(--only "$only"); fi
parts=${GF_PARTS:-sweep rerun}
now() { date +%s.%N; }
secs() { echo "$2 - $1" | bc -l; }

if [[ " $parts " == *" sweep "* ]]; then
# 1a. The N seed runs alone, one after another, computing everything.
t0=$(now)
for s in $(seq 1 "$seeds"); do
  "$bin" run $manifest --seed "$s" --out "$out/alone/seed-$s" --no-cache -w "$workers" \
    --quiet "${only_args[@]}" >/dev/null
done
t1=$(now)
alone=$(secs "$t0" "$t1")
echo "seeds_alone_s $alone"

# 1b. The sweep over 3 spacings x N seeds, with a fresh cache.
t0=$(now)
"$bin" sweep $manifest "random-courses.spacing-m=0.09,0.12,0.15" --seeds "1..$seeds" \
  --out "$out/sweep" --cache "$out/cache-sweep" -w "$workers" --quiet "${only_args[@]}" >/dev/null
t1=$(now)
sweep=$(secs "$t0" "$t1")
echo "sweep_3x${seeds}_s $sweep"
echo "sweep_over_alone $(echo "$sweep / $alone" | bc -l)"
fi
[[ " $parts " == *" rerun "* ]] || exit 0

# 2. A run, then the same run to a new --out, sharing a fresh cache.
t0=$(now)
"$bin" run $manifest --out "$out/first" --cache "$out/cache-run" -w "$workers" --quiet \
  "${only_args[@]}" >/dev/null
t1=$(now)
"$bin" run $manifest --out "$out/second" --cache "$out/cache-run" -w "$workers" --quiet \
  "${only_args[@]}" >/dev/null
t2=$(now)
first=$(secs "$t0" "$t1")
second=$(secs "$t1" "$t2")
echo "first_run_s $first"
echo "second_run_s $second"
echo "second_over_first $(echo "$second / $first" | bc -l)"
# The same bytes (every CSV, the report and the manifest).
for f in "$out/first"/*.csv "$out/first"/report.md "$out/first"/manifest.toml; do
  name=$(basename "$f")
  [ "$name" = workers.csv ] && continue
  cmp -s "$f" "$out/second/$name" || { echo "DIFFERS $name"; exit 1; }
done
echo "second_run_same_bytes yes"
