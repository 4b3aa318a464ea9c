#!/usr/bin/env bash
# gaitfarm's benchmarks in one run: the model, dispatch over iceoryx2 against
# a Unix socket, xargs, GNU parallel and HyperQueue, and the default manifest
# with 0, 1 and 2 workers. Prints every figure as `key value` and the ratios
# against issue 7's targets; everything also lands in bench/out/.
#
#   bench/run.sh            # full default manifest (about 10 minutes on 2 cores)
#   GF_BENCH_ONLY=survival-time bench/run.sh   # a `--only` subset instead
#
# Needs: cargo, python3, GNU parallel (apt-get install -y parallel) and
# HyperQueue (pip install hyperqueue); a missing tool is reported, not fatal.
# Sizes: GF_BENCH_ROUNDTRIPS (20000), GF_BENCH_UNITS (1000000),
# GF_BENCH_TASKS (xargs 2000, parallel and hq a quarter of it, at least 200).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=$ROOT/bench/out
rm -rf "$OUT" && mkdir -p "$OUT"
FIG=$OUT/figures.txt
: >"$FIG"
log() { printf '== %s\n' "$*" >&2; }
fig() { tee -a "$FIG"; }

TASKS=${GF_BENCH_TASKS:-2000}
FEW=$((TASKS / 4 > 200 ? TASKS / 4 : 200))

log machine
{
  echo "date $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "nproc $(nproc)"
  echo "cpu $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//; s/ /_/g')"
  echo "kernel $(uname -r)"
  echo "rustc $(rustc --version | cut -d' ' -f2)"
  echo "load_before $(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)"
} | fig

log build
cargo build --release --workspace --bins --quiet
bench_exe() {
  cargo bench -p "$1" --bench "$2" --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == sys.argv[1]:
        print(m["executable"])' "$2"
}
MODEL=$(bench_exe experiments model)
DISPATCH=$(bench_exe coordinator dispatch)
GF=$ROOT/target/release/gaitfarm

log "model (criterion)"
rm -rf target/criterion/model target/criterion/search
CRITERION_HOME=$ROOT/target/criterion "$MODEL" --bench --warm-up-time 1 --measurement-time 3 \
  >"$OUT/model.log" 2>&1
python3 - <<'EOF' | fig
import json, pathlib
for d in sorted(pathlib.Path("target/criterion").glob("*/*/new/estimates.json")):
    group, name = d.parts[-4], d.parts[-3]
    if group in ("model", "search"):
        e = json.loads(d.read_text())
        print(f"{group}_{name}_ns {e['median']['point_estimate']:.2f}")
EOF

log "dispatch: iceoryx2, unix socket, farm, in-process"
"$DISPATCH" --bench | fig

log "one process per unit: xargs -P 2, GNU parallel -j 2, HyperQueue"
export GF_BENCH_ROLE=echo-unit
per_task() { # name n command...
  local name=$1 n=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null
  t1=$(date +%s.%N)
  awk -v n="$n" -v w="$(echo "$t1 - $t0" | bc -l)" -v k="$name" 'BEGIN {
    printf "%s_tasks %d\n%s_wall_s %.3f\n%s_us_per_task %.1f\n", k, n, k, w, k, w / n * 1e6
  }' | fig
}
per_task xargs_true "$TASKS" sh -c "seq $TASKS | xargs -P 2 -n 1 true"
per_task xargs "$TASKS" sh -c "seq 0 $((TASKS - 1)) | xargs -P 2 -n 1 $DISPATCH"
if command -v parallel >/dev/null; then
  per_task parallel "$FEW" sh -c "seq 0 $((FEW - 1)) | parallel --will-cite -j 2 $DISPATCH {}"
else
  echo "parallel_missing 1" | fig
fi
if python3 -c 'import hyperqueue' 2>/dev/null; then
  python3 bench/hq_tasks.py "$FEW" "$DISPATCH" 2>"$OUT/hq.log" | grep "^hq_" | fig ||
    echo "hq_failed 1 (see bench/out/hq.log)" | fig
else
  echo "hq_missing 1" | fig
fi
unset GF_BENCH_ROLE

log "default manifest: --workers 0, 2, 1"
ONLY=()
if [[ -n ${GF_BENCH_ONLY:-} ]]; then
  ONLY=(--only "$GF_BENCH_ONLY")
  echo "manifest_only $GF_BENCH_ONLY" | fig
fi
for w in 0 2 1; do
  log "  --workers $w"
  python3 bench/measure.py "w$w" -- "$GF" run --workers "$w" --out "$OUT/run-w$w" \
    --force --quiet "${ONLY[@]}" | fig
done
units=$(awk -F, 'NR > 1 { s += $3 } END { print s }' "$OUT/run-w0/workers.csv")
echo "manifest_units $units" | fig
for w in 1 2; do # results must not depend on the executor (workers.csv does)
  for f in "$OUT"/run-w0/*.csv; do
    [[ $(basename "$f") == workers.csv ]] && continue
    cmp -s "$f" "$OUT/run-w$w/$(basename "$f")" || echo "w${w}_differs $(basename "$f")" | fig
  done
done
echo "load_after $(cut -d' ' -f1-3 /proc/loadavg | tr ' ' ,)" | fig

log ratios
python3 bench/ratios.py "$FIG" | tee "$OUT/ratios.md"
