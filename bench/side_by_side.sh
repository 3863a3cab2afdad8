#!/usr/bin/env bash
# Side-by-side speed of exoloop and OpenSim 4.6 on one forward run of any model: the same
# model, locks, constant controls, accuracy and duration, both integrated straight to the end,
# both timed without model loading (equilibration + integration). Prints the two medians and the
# ratio per accuracy. Needs a release build (cargo build --release).
# Usage: side_by_side.sh MODEL.osim [--case run_b] [--lock C]... [--control NAME=V]...
#        [--accuracy 1e-5,1e-8] [--duration 1] [--runs 7]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exe=${EXOLOOP:-$here/../target/release/exoloop}
model=$1; shift
accuracy=1e-5,1e-8; duration=1; runs=7; locks=(); pass=()
while [ $# -gt 0 ]; do
  case $1 in
    --accuracy) accuracy=$2; shift 2;;
    --duration) duration=$2; shift 2;;
    --runs) runs=$2; shift 2;;
    --lock) locks+=("$2"); pass+=("$1" "$2"); shift 2;;
    --case) [ "$2" = run_b ] && locks+=(r_shoulder_elev); pass+=("$1" "$2"); shift 2;;
    *) pass+=("$1" "$2"); shift 2;;
  esac
done
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
osim_json=$("$here/opensim_baseline_model.sh" "$model" "${pass[@]}" --accuracy "$accuracy" --duration "$duration" \
  --runs "$runs" --write-controls "$tmp/controls.csv")
lockargs=(); for c in "${locks[@]}"; do lockargs+=(--lock "$c"); done
IFS=, read -ra accs <<< "$accuracy"
for acc in "${accs[@]}"; do
  walls=()
  for _ in $(seq 0 "$runs"); do  # first run is a warm-up
    "$exe" forward --model "$model" "${lockargs[@]}" --excitations "$tmp/controls.csv" --duration "$duration" \
      --accuracy "$acc" --report-interval "$duration" --out "$tmp/out.csv" --stats "$tmp/stats.json" >/dev/null
    walls+=("$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["wall_s"])' "$tmp/stats.json")")
  done
  python3 - "$acc" "$osim_json" "${walls[@]:1}" <<'PY'
import json, statistics, sys
acc = float(sys.argv[1])
osim = [json.loads(l) for l in sys.argv[2].splitlines() if l.strip()]
o = next(x for x in osim if abs(x['accuracy'] - acc) < 1e-30)
ours = statistics.median(float(w) for w in sys.argv[3:])
print(json.dumps({'model': o['model'], 'case': o['case'], 'accuracy': acc, 'opensim_wall_s': o['opensim_wall_s'],
                  'exoloop_wall_s': ours, 'ratio': o['opensim_wall_s'] / ours}))
PY
done
