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
    """values [..., N, V] float, labels [..., N] bool -> per variable (cut, gain, accepted),
    each [..., V]. Leading dimensions are independent problems (e.g. rules).

    Cuts lie midway between consecutive distinct sorted values; a variable with no
    boundary gets gain 0 and is not accepted.
    """
    n = values.shape[-2]
    order = values.argsort(dim=-2)
    sorted_values = torch.gather(values, -2, order)
    sorted_labels = torch.gather(labels.to(torch.float64)[..., None].expand_as(values), -2, order)
    left_positive = sorted_labels.cumsum(dim=-2)[..., :-1, :]  # cut after row i: rows 0..i on the left
    left_total = torch.arange(1, n, dtype=torch.float64)[:, None].expand_as(left_positive)
    total_positive = sorted_labels.sum(dim=-2)  # [..., V]
    right_positive = total_positive[..., None, :] - left_positive
    right_total = n - left_total
    entropy_all = _entropy(total_positive, torch.tensor(float(n)))
    entropy_left = _entropy(left_positive, left_total)
    entropy_right = _entropy(right_positive, right_total)
    split_entropy = (left_total * entropy_left + right_total * entropy_right) / n
    distinct = sorted_values[..., 1:, :] > sorted_values[..., :-1, :]  # boundaries between different values
    split_entropy = torch.where(distinct, split_entropy, torch.full_like(split_entropy, float("inf")))
    best = split_entropy.argmin(dim=-2, keepdim=True)  # [..., 1, V]

    def at(tensor, offset=0):
        return torch.gather(tensor, -2, best + offset).squeeze(-2)

    gain = entropy_all - at(split_entropy)
    valid = distinct.any(dim=-2)
    gain = torch.where(valid, gain, torch.zeros_like(gain))
    cut = (at(sorted_values) + at(sorted_values, 1)) / 2
    k = _classes(total_positive, torch.tensor(float(n)))
    k1 = _classes(at(left_positive), at(left_total))
    k2 = _classes(at(right_positive), at(right_total))
    accepted = valid & mdl_accepts(gain, n, k, k1, k2, entropy_all, at(entropy_left), at(entropy_right))
    return cut, gain, accepted


def mdl_accepts(gain, n, k, k1, k2, entropy_all, entropy_left, entropy_right) -> torch.Tensor:
    delta = torch.log2(3.0 ** k - 2) - (k * entropy_all - k1 * entropy_left - k2 * entropy_right)
    return gain > (math.log2(n - 1) + delta) / n
