# OpenSim 4.6 from PyPI: the read-back tests and the side-by-side baselines
# (the same venv as ../shared/bench/opensim_baseline.sh)
venv=${OPENSIM_VENV:-$HOME/.cache/opensim-4.6-venv}
if ! "$venv/bin/python" -c 'import opensim' 2>/dev/null; then
  { python3 -m venv "$venv" && "$venv/bin/pip" install -q opensim==4.6; } >&2 || echo "warning: could not install opensim==4.6" >&2
fi
