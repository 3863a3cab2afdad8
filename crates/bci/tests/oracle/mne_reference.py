"""Reference outputs of the established toolboxes for exo-bci's tests (spec bci.md §13).

MNE-Python reads MI128.gdf; scipy.signal designs and applies the Butterworth filters; MNE's
Epochs, mne.decoding.CSP and scikit-learn's LinearDiscriminantAnalysis run the cross-validated
pipeline with the spec's settings (trap list §12 followed: scipy's sosfiltfilt on the whole
recording, event_id by code, tmax = W1 - 1/fs, baseline=None). scipy.stats gives the chance bound.

usage: python mne_reference.py MI128.gdf OUTDIR
Writes OUTDIR/reference.json (small numbers) and little-endian float64 blobs OUTDIR/*.f64.
"""
import json
import os
import sys
import warnings

warnings.filterwarnings("ignore")
import mne  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal as sig  # noqa: E402
import scipy.stats  # noqa: E402
from mne.decoding import CSP  # noqa: E402
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis  # noqa: E402
from sklearn.metrics import cohen_kappa_score  # noqa: E402

mne.set_log_level("ERROR")
gdf, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)


def blob(name, a):
    np.ascontiguousarray(a, dtype="<f8").tofile(os.path.join(out, name + ".f64"))


ref = {}
# ---- reading
raw = mne.io.read_raw_gdf(gdf, preload=True)
data = raw.get_data()
blob("raw", data)
ex = raw._raw_extras[0]["events"]
fs = raw.info["sfreq"]
ref["read"] = {
    "ch_names": raw.ch_names,
    "sfreq": fs,
    "n_times": int(data.shape[1]),
    "n_events": int(ex[0]),
    "event_pos0": [int(p) for p in ex[1]],
    "event_code": [int(c) for c in ex[2]],
}

# ---- filter design: the spec's 160 designs (N = 1-8; fs 128, 250, 1000; 7 bands)
designs = []
for fs_d in (128.0, 250.0, 1000.0):
    for band in ((8, 30), (8, 13), (1, 60), (0.5, 40), (20, 21), (0.1, 63.9), (30, 60)):
        if band[1] >= fs_d / 2:
            continue
        for n in range(1, 9):
            sos = sig.butter(n, list(band), "bandpass", fs=fs_d, output="sos")
            designs.append({"order": n, "lo": band[0], "hi": band[1], "fs": fs_d, "sos": sos.tolist()})
ref["designs"] = designs
ref["zi"] = {}
eeg = data[:3]
for lo, hi in ((8, 30), (8, 13)):
    sos = sig.butter(4, [lo, hi], "bandpass", fs=fs, output="sos")
    ref["zi"][f"{lo}_{hi}"] = sig.sosfilt_zi(sos).tolist()
    blob(f"filtfilt_{lo}_{hi}", sig.sosfiltfilt(sos, eeg, axis=-1))
    blob(f"sosfilt_{lo}_{hi}", sig.sosfilt(sos, eeg, axis=-1))

# ---- the cross-validated pipeline
events, _ = mne.events_from_annotations(raw, event_id={"774": 774, "780": 780})
pipes = [
    # band, window, K, folds, shrinkage, classes order
    ((8, 30), (0.5, 2.5), 3, 5, None, (774, 780)),
    ((8, 13), (1.0, 4.0), 3, 5, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 3, 5, "auto", (774, 780)),
    ((8, 30), (0.5, 2.5), 1, 5, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 2, 5, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 3, 4, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 3, 8, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 3, 10, None, (774, 780)),
    ((8, 30), (0.5, 2.5), 3, 5, None, (780, 774)),
    ((8, 30), (0.5, 2.5), 1, 5, "auto", (774, 780)),
    ((8, 30), (0.5, 2.5), 2, 5, "auto", (774, 780)),
    ((10, 20), (0.0, 3.0), 3, 5, None, (774, 780)),
]
ref["pipelines"] = []
picks = [raw.ch_names.index(c) for c in ("eeg:C3", "eeg:Cz", "eeg:C4")]
for band, win, k, folds, shrink, classes in pipes:
    sos = sig.butter(4, list(band), "bandpass", fs=fs, output="sos")
    filt = raw.copy().pick(picks)
    filt._data = sig.sosfiltfilt(sos, filt._data, axis=-1)
    ep = mne.Epochs(filt, events, event_id={str(c): c for c in classes}, tmin=win[0], tmax=win[1] - 1 / fs,
                    baseline=None, preload=True, proj=False)
    X = ep.get_data(copy=True)
    y = ep.events[:, 2]
    n = len(y)
    feats = np.zeros((n, k))
    dec = np.zeros(n)
    pred = np.zeros(n, dtype=int)
    fold_filters, fold_evals = [], []
    for f in range(folds):
        test = np.arange(n) % folds == f
        csp = CSP(n_components=k, reg=None, log=True, norm_trace=False)
        csp.fit(X[~test], y[~test])
        lda = LinearDiscriminantAnalysis(solver="lsqr", shrinkage=shrink)
        lda.fit(csp.transform(X[~test]), y[~test])
        ft = csp.transform(X[test])
        feats[test] = ft
        dec[test] = lda.decision_function(ft)
        pred[test] = lda.predict(ft)
        fold_filters.append(csp.filters_[:k].tolist())
        fold_evals.append(csp.evals_[:k].tolist())
    fold_acc = [float(np.mean(pred[np.arange(n) % folds == f] == y[np.arange(n) % folds == f])) for f in range(folds)]
    ref["pipelines"].append({
        "band": list(band), "window": list(win), "k": k, "folds": folds, "shrinkage": shrink or "none",
        "classes": list(classes), "codes": y.tolist(), "cue_sample": ep.events[:, 0].tolist(),
        "features": feats.tolist(), "decision": dec.tolist(), "predicted": pred.tolist(),
        "filters": fold_filters, "evals": fold_evals, "accuracy": float(np.mean(pred == y)),
        "kappa": float(cohen_kappa_score(y, pred)), "fold_accuracy": fold_acc,
    })

# ---- ERD/ERS (spec 6.2) in numpy on scipy's zero-phase filter: mu band, baseline [-1.5, -0.5)
sos = sig.butter(4, [8, 13], "bandpass", fs=fs, output="sos")
y = sig.sosfiltfilt(sos, eeg, axis=-1)
h = int(np.floor(fs / 8 + 0.5))
erd = []
for code in (774, 780):
    cues = events[events[:, 2] == code, 0]
    n = np.arange(-192 - h, 576 + h)
    q = np.mean(y[:, cues[:, None] + n[None, :]] ** 2, axis=1)  # channels x len(n)
    p = np.stack([np.convolve(qc, np.ones(2 * h + 1) / (2 * h + 1), mode="valid") for qc in q])  # n = -192 .. 575
    r = p[:, 0:128].mean(axis=1)
    erd.append(100 * (p - r[:, None]) / r[:, None])
blob("erd_8_13", np.concatenate(erd))  # 6 columns (class-major) x 768 rows

# ---- the chance bound
ref["chance"] = [
    {"n": n, "classes": c, "q": int(scipy.stats.binom.ppf(0.95, n, 1.0 / c))}
    for n in (10, 20, 40, 41, 100, 144, 1000, 5000)
    for c in (2, 3, 4)
]
with open(os.path.join(out, "reference.json"), "w") as fh:
    json.dump(ref, fh)
