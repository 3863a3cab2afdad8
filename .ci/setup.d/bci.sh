# The BCI oracles (sourced by .ci/run): MNE-Python, scipy, scikit-learn and numpy in a venv under
# $HOME/.cache/exoloop-bci-venv (override with EXOLOOP_BCI_VENV). Idempotent: nothing is installed
# when the venv already imports all four. The tests in crates/bci find the venv the same way.
bci_venv=${EXOLOOP_BCI_VENV:-$HOME/.cache/exoloop-bci-venv}
if ! "$bci_venv/bin/python" -c 'import mne, scipy, sklearn, numpy' 2>/dev/null; then
  { python3 -m venv "$bci_venv" \
      && "$bci_venv/bin/pip" install -q mne==1.13.2 scipy==1.17.1 scikit-learn==1.9.1 numpy; } >&2 \
    || echo "warning: could not install the BCI oracles (mne, scipy, scikit-learn) into $bci_venv" >&2
fi
export EXOLOOP_BCI_VENV="$bci_venv"
