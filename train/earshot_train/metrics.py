"""Quick per-epoch validation numbers in the paper's terms (the report itself comes from
`earshot eval` on the C++ output: docs/ACCURACY.md)."""

import numpy as np

NEIGHBOURHOOD = 8  # sigma_n in bins (1 degree each)
ERROR_ADMISSIBLE = 5.0


def peaks(likelihood, threshold):
    """Per frame, bins above threshold that are the maximum within +-8 bins, best first."""
    n, bins = likelihood.shape
    padded = np.concatenate([likelihood[:, -NEIGHBOURHOOD:], likelihood,
                             likelihood[:, :NEIGHBOURHOOD]], axis=1)
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * NEIGHBOURHOOD + 1, axis=1)
    is_peak = (likelihood >= windows.max(axis=2)) & (likelihood > threshold)
    result = []
    for f in range(n):
        bins_f = np.flatnonzero(is_peak[f])
        result.append(bins_f[np.argsort(-likelihood[f, bins_f], kind="stable")])
    return result


def _distance(a, b):
    return np.abs((a - b + 180.0) % 360.0 - 180.0)


def summary(prediction, azimuths):
    """Known N: MAE and ACC over frames with sources (best assignment of the top-N peaks);
    unknown N at xi = 0.5: precision and recall."""
    errors, correct, count = [], 0, 0
    found = peaks(prediction, -1.0)
    detected = peaks(prediction, 0.5)
    tp = fp = fn = 0
    for f in range(len(prediction)):
        truth = azimuths[f][~np.isnan(azimuths[f])].astype(float)
        if len(truth) > 0:
            top = found[f][: len(truth)].astype(float)
            top = np.concatenate([top, np.full(len(truth) - len(top), np.nan)])
            if len(truth) == 2:
                a = _distance(top, truth)
                b = _distance(top[::-1], truth)
                e = a if np.nansum(a) <= np.nansum(b) else b
            else:
                e = _distance(top, truth)
            e = np.where(np.isnan(e), 180.0, e)
            errors.extend(e)
            correct += int(np.sum(e <= ERROR_ADMISSIBLE))
            count += len(truth)
        used = set()
        for p in detected[f]:
            match = [i for i, t in enumerate(truth) if i not in used
                     and _distance(float(p), t) <= ERROR_ADMISSIBLE]
            if match:
                used.add(match[0])
                tp += 1
            else:
                fp += 1
        fn += len(truth) - len(used)
    return {"mae": float(np.mean(errors)) if errors else float("nan"),
            "acc": correct / count if count else float("nan"),
            "precision": tp / (tp + fp) if tp + fp else float("nan"),
            "recall": tp / (tp + fn) if tp + fn else float("nan")}
