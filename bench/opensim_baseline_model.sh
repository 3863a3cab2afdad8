#!/usr/bin/env bash
# Times OpenSim 4.6's forward run on any model (see opensim_baseline_model.py), like
# ../shared/bench/opensim_baseline.sh does for arm26. Installs OpenSim from PyPI into a private
# venv on first use ($OPENSIM_VENV, default ~/.cache/opensim-4.6-venv).
# Usage: opensim_baseline_model.sh MODEL.osim [--case run_b] [--lock C]... [--control NAME=V]...
#        [--default-control V] [--accuracy 1e-5,1e-8] [--duration 1] [--runs 5]
set -euo pipefail
venv=${OPENSIM_VENV:-$HOME/.cache/opensim-4.6-venv}
if ! "$venv/bin/python" -c 'import opensim' 2>/dev/null; then
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install -q opensim==4.6 >&2
fi
exec "$venv/bin/python" "$(dirname "$0")/opensim_baseline_model.py" "$@"
