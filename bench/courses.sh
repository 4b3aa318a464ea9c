#!/usr/bin/env bash
# Chapter 10's speed: random courses per second with --workers 0, 1 and 2.
#
#   bench/courses.sh [RUN_DIR]
#
# RUN_DIR is a complete default run made by this very build (journals are
# keyed to the build's fingerprint; one is made when omitted). For each worker count the run is copied, the `random-courses`
# journal and gathered mark are removed, and `gaitfarm run --resume` walks
# the 175 courses again (each at 90 and 120 mm: two walks, where the
# thesis's 120 s is one walk) while every other stage only
# gathers from its journal. The same resume with nothing removed is the
# baseline that is subtracted. Every resumed run must write the original
# CSVs byte for byte; the script checks it. Prints `key value` lines.
set -euo pipefail
cd "$(dirname "$0")/.."
GF=$PWD/target/release/gaitfarm
cargo build --release --workspace --bins --quiet
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
RUN=${1:-}
if [[ -z $RUN ]]; then
  RUN=$TMP/base
  "$GF" run --out "$RUN" --workers 2 --quiet >/dev/null
fi
COURSES=$(awk -F, 'NR > 1 && $3 == 90 { n++ } END { print n }' "$RUN/random-courses.csv")

# resume NAME WORKERS REMOVE: seconds of wall time for the resumed run.
resume() {
  local dir=$TMP/$1
  rm -rf "$dir" && cp -a "$RUN" "$dir"
  rm -f "$dir/summary.csv" "$dir/run-complete"
  if [[ $3 == yes ]]; then
    rm -rf "$dir"/.gaitfarm/journal/random-courses__* "$dir"/.gaitfarm/gathered/random-courses__*
  fi
  local t0 t1
  t0=$(date +%s.%N)
  "$GF" run --resume "$dir" --workers "$2" --quiet >/dev/null
  t1=$(date +%s.%N)
  for f in "$RUN"/*.csv; do
    [[ $(basename "$f") == workers.csv ]] && continue
    cmp -s "$f" "$dir/$(basename "$f")" || { echo "differs: $(basename "$f") ($1)" >&2; exit 1; }
  done
  echo "$t1 - $t0" | bc -l
}

echo "date $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "load_before $(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)"
echo "courses $COURSES"
for w in 0 1 2; do
  base=$(resume "base-$w" "$w" no)
  full=$(resume "courses-$w" "$w" yes)
  awk -v w="$w" -v b="$base" -v f="$full" -v n="$COURSES" 'BEGIN {
    t = f - b
    printf "workers_%s_resume_baseline_s %.2f\nworkers_%s_courses_s %.2f\n", w, b, w, t
    printf "workers_%s_courses_per_s %.1f\nworkers_%s_walks_per_s %.1f\n", w, n / t, w, 2 * n / t
    printf "workers_%s_ms_per_walk %.2f\n", w, 1000 * t / (2 * n)
    printf "workers_%s_walk_speedup_over_thesis_120s %.0f\n", w, 120 * 2 * n / t
  }'
done
echo "load_after $(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)"
