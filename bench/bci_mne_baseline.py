"""The `exoloop bci evaluate` pipeline in MNE-Python + scipy + scikit-learn, timed side by side
with `cargo bench -p exo-bci` (benchmark `evaluate_mi128`).

The same work as `exoloop bci evaluate --eeg MI128.gdf --classes 774,780 --band 8,30 --order 4
--window 0.5,2.5 --csp 3 --folds 5` (spec bci.md §9): read_raw_gdf, scipy's butter +
sosfiltfilt on the three EEG channels, Epochs, then 5 folds of mne.decoding.CSP +
LinearDiscriminantAnalysis(solver='lsqr'). Imports are excluded; the minimum over the runs is
reported (as `reference.py --time` in the spec). Run it with OPENBLAS_CORETYPE and
OPENBLAS_L2_SIZE unset (`env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python ...`).

usage: python bench/bci_mne_baseline.py [MI128.gdf] [--runs N]
prints one JSON object: {"evaluate_s": min, "evaluate_runs_s": [...], "accuracy": ...}
"""
import argparse
import json
import os
import sys
import time
import warnings

warnings.filterwarnings("ignore")
import mne  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal as sig  # noqa: E402
from mne.decoding import CSP  # noqa: E402
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis  # noqa: E402

mne.set_log_level("ERROR")
here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("gdf", nargs="?", default=os.path.join(here, "..", "..", "shared", "data", "eeg", "MI128.gdf"))
ap.add_argument("--runs", type=int, default=7)
a = ap.parse_args()
gdf, runs = a.gdf, a.runs


def pipeline():
    raw = mne.io.read_raw_gdf(gdf, preload=True)
    fs = raw.info["sfreq"]
    raw.pick(["eeg:C3", "eeg:Cz", "eeg:C4"])
    sos = sig.butter(4, [8, 30], "bandpass", fs=fs, output="sos")
    raw._data = sig.sosfiltfilt(sos, raw._data, axis=-1)
    events, _ = mne.events_from_annotations(raw, event_id={"774": 774, "780": 780})
    ep = mne.Epochs(raw, events, event_id={"774": 774, "780": 780}, tmin=0.5, tmax=2.5 - 1 / fs,
                    baseline=None, preload=True, proj=False)
    X = ep.get_data(copy=False)
    y = ep.events[:, 2]
    n = len(y)
    pred = np.zeros(n, dtype=int)
    for f in range(5):
        test = np.arange(n) % 5 == f
        csp = CSP(n_components=3, reg=None, log=True, norm_trace=False).fit(X[~test], y[~test])
        lda = LinearDiscriminantAnalysis(solver="lsqr").fit(csp.transform(X[~test]), y[~test])
        pred[test] = lda.predict(csp.transform(X[test]))
    return float(np.mean(pred == y))


times = []
acc = None
for _ in range(runs):
    t0 = time.perf_counter()
    acc = pipeline()
    times.append(time.perf_counter() - t0)
print(json.dumps({"evaluate_s": min(times), "evaluate_runs_s": times, "accuracy": acc}))
