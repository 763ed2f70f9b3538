"""The Fayyad-Irani cutpoint and its MDL acceptance test (Fayyad & Irani 1993), batched.

Given real values of several variables on the same labelled samples (here: a rule's
stored activations and whether it succeeded), `best_cutpoints` finds, for each variable,
the boundary that minimises the class entropy of the two sides, and `mdl_accepts` says
whether that cut pays for itself under the minimum-description-length criterion:

  Gain(A, T; S) > log2(N - 1) / N + Delta(A, T; S) / N,
  Delta = log2(3^k - 2) - [k Ent(S) - k1 Ent(S1) - k2 Ent(S2)],

k, k1, k2 the number of classes present in S, S1, S2.
"""

from __future__ import annotations

import math

import numpy as np
import torch


def _entropies(*pairs) -> list[np.ndarray]:
    """Class entropy (bits) of each (positives, totals) pair of arrays, in two xlogy calls."""
    ps = [positives / np.maximum(totals, 1) for positives, totals in pairs]
    p = np.concatenate([x.ravel() for x in ps])
    q = 1 - p
    # torch's xlogy: elementwise and independent of the array's layout (numpy's log differs
    # from it in the last bit on a few values, which would move near-tied cuts)
    plogp = torch.xlogy(torch.from_numpy(p), torch.from_numpy(p)).numpy()
    qlogq = torch.xlogy(torch.from_numpy(q), torch.from_numpy(q)).numpy()
    entropy = -(plogp + qlogq) / math.log(2)
    out, start = [], 0
    for x in ps:
        out.append(entropy[start : start + x.size].reshape(x.shape))
        start += x.size
    return out


def _classes(positives, totals):
    return (positives > 0).astype(np.float64) + (positives < totals).astype(np.float64)


def best_cutpoints(values: torch.Tensor, labels: torch.Tensor):
    """values [..., N, V] float, labels [..., N] bool -> per variable (cut, gain, accepted),
    each [..., V] tensor. Leading dimensions are independent problems (e.g. rules).

    Cuts lie midway between consecutive distinct sorted values; a variable with no
    boundary gets gain 0 and is not accepted. Computed with numpy: a call is a few dozen
    small array operations, and it runs for every rule at every learning pass.
    """
    values = values.detach().numpy() if isinstance(values, torch.Tensor) else np.asarray(values)
    labels = labels.detach().numpy() if isinstance(labels, torch.Tensor) else np.asarray(labels)
    values = values.astype(np.float64, copy=False)
    n = values.shape[-2]
    if n < 2:  # no boundary to cut at
        shape = values.shape[:-2] + values.shape[-1:]
        return (
            torch.zeros(shape, dtype=torch.float64),
            torch.zeros(shape, dtype=torch.float64),
            torch.zeros(shape, dtype=torch.bool),
        )
    order = values.argsort(axis=-2)
    sorted_values = np.take_along_axis(values, order, axis=-2)
    sorted_labels = np.take_along_axis(labels.astype(np.float64)[..., None], order, axis=-2)
    left_positive = sorted_labels.cumsum(axis=-2)[..., :-1, :]  # cut after row i: rows 0..i on the left
    left_total = np.arange(1, n, dtype=np.float64)[:, None]  # broadcasts over [..., N - 1, V]
    total_positive = sorted_labels.sum(axis=-2)  # [..., V]
    right_positive = total_positive[..., None, :] - left_positive
    right_total = n - left_total
    entropy_all, entropy_left, entropy_right = _entropies(
        (total_positive, float(n)), (left_positive, left_total), (right_positive, right_total)
    )
    split_entropy = (left_total * entropy_left + right_total * entropy_right) / n
    distinct = sorted_values[..., 1:, :] > sorted_values[..., :-1, :]  # boundaries between different values
    split_entropy = np.where(distinct, split_entropy, np.inf)
    best = split_entropy.argmin(axis=-2)  # [..., V]: the cut lies after sorted row `best`
    # every statistic at the best cut, in one gather
    stacked = np.stack(
        [
            split_entropy,
            left_positive,
            entropy_left,
            entropy_right,
            sorted_values[..., :-1, :],
            sorted_values[..., 1:, :],
        ]
    )
    at = np.take_along_axis(stacked, best[None, ..., None, :], axis=-2)[..., 0, :]
    best_split, best_left_positive, best_entropy_left, best_entropy_right, below, above = at
    best_left_total = best + 1.0
    valid = distinct.any(axis=-2)
    gain = np.where(valid, entropy_all - best_split, 0.0)
    cut = (below + above) / 2
    k = _classes(total_positive, float(n))
    k1 = _classes(best_left_positive, best_left_total)
    k2 = _classes(total_positive - best_left_positive, n - best_left_total)
    accepted = valid & mdl_accepts(gain, n, k, k1, k2, entropy_all, best_entropy_left, best_entropy_right)
    return torch.from_numpy(cut), torch.from_numpy(gain), torch.from_numpy(accepted)


def mdl_accepts(gain, n, k, k1, k2, entropy_all, entropy_left, entropy_right):
    """numpy arrays of the cut's statistics -> bool: the cut pays for itself."""
    delta = np.log2(3.0**k - 2) - (k * entropy_all - k1 * entropy_left - k2 * entropy_right)
    return gain > (math.log2(n - 1) + delta) / n
