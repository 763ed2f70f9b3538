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

import torch


def _entropy(positives: torch.Tensor, totals: torch.Tensor) -> torch.Tensor:
    p = positives / totals.clamp(min=1)
    q = 1 - p
    return -(torch.xlogy(p, p) + torch.xlogy(q, q)) / math.log(2)


def _classes(positives: torch.Tensor, totals: torch.Tensor) -> torch.Tensor:
    return (positives > 0).to(torch.float64) + (positives < totals).to(torch.float64)


def best_cutpoints(values: torch.Tensor, labels: torch.Tensor):
    """values [N, V] float, labels [N] bool -> per variable (cut [V], gain [V], accepted [V]).

    Cuts lie midway between consecutive distinct sorted values; a variable with no
    boundary gets gain 0 and is not accepted.
    """
    n, n_variables = values.shape
    order = values.argsort(dim=0)
    sorted_values = torch.gather(values, 0, order)
    sorted_labels = labels.to(torch.float64)[order]  # [N, V]
    left_positive = sorted_labels.cumsum(dim=0)[:-1]  # cut after row i: rows 0..i on the left
    left_total = torch.arange(1, n, dtype=torch.float64)[:, None].expand(-1, n_variables)
    total_positive = sorted_labels.sum(dim=0)
    right_positive = total_positive - left_positive
    right_total = n - left_total
    entropy_all = _entropy(total_positive, torch.tensor(float(n)))
    entropy_left = _entropy(left_positive, left_total)
    entropy_right = _entropy(right_positive, right_total)
    split_entropy = (left_total * entropy_left + right_total * entropy_right) / n
    distinct = sorted_values[1:] > sorted_values[:-1]  # only boundaries between different values
    split_entropy = torch.where(distinct, split_entropy, torch.full_like(split_entropy, float("inf")))
    best = split_entropy.argmin(dim=0)  # [V]
    columns = torch.arange(n_variables)
    gain = entropy_all - split_entropy[best, columns]
    valid = distinct.any(dim=0)
    gain = torch.where(valid, gain, torch.zeros_like(gain))
    cut = (sorted_values[best, columns] + sorted_values[best + 1, columns]) / 2
    k = _classes(total_positive, torch.tensor(float(n)))
    k1 = _classes(left_positive[best, columns], left_total[best, columns])
    k2 = _classes(right_positive[best, columns], right_total[best, columns])
    accepted = valid & mdl_accepts(gain, n, k, k1, k2, entropy_all,
                                   entropy_left[best, columns], entropy_right[best, columns])
    return cut, gain, accepted


def mdl_accepts(gain, n, k, k1, k2, entropy_all, entropy_left, entropy_right) -> torch.Tensor:
    delta = torch.log2(3.0 ** k - 2) - (k * entropy_all - k1 * entropy_left - k2 * entropy_right)
    return gain > (math.log2(n - 1) + delta) / n
