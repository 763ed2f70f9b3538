"""Mixed-radix cells: a joint qualitative value of several variables as one integer.

A context C = (v1, ..., vn) with |Q(v_i)| values each has prod |Q(v_i)| cells; the first
variable is the most significant digit. CPT(r)'s cells and the states of r's RL problem
are the same cells, so both index them through this one helper.
"""

from __future__ import annotations

from typing import Sequence

import torch


def strides(sizes: torch.Tensor) -> torch.Tensor:
    """[..., C] sizes -> [..., C] the weight of each digit (the last is 1)."""
    result = torch.ones_like(sizes)
    for i in range(sizes.shape[-1] - 2, -1, -1):
        result[..., i] = result[..., i + 1] * sizes[..., i + 1]
    return result


def cell_index(codes: Sequence[int], sizes: Sequence[int]) -> int:
    """One qualitative value per variable -> the cell's index."""
    index = 0
    for code, size in zip(codes, sizes):
        index = index * int(size) + int(code)
    return index


def cell_codes(index: int, sizes: Sequence[int]) -> list[int]:
    """A cell's index -> one qualitative value per variable (the inverse of cell_index)."""
    codes = []
    for size in reversed(sizes):
        codes.append(index % int(size))
        index = index // int(size)  # not //=: on a tensor that would divide the caller's cells in place
    return list(reversed(codes))


def reorder(index: torch.Tensor, sizes: Sequence[int], order: Sequence[int]) -> torch.Tensor:
    """[N] cells over variables of `sizes` -> the same cells with the variables taken in
    `order` (new digit i is old digit order[i])."""
    digits = cell_codes(index, sizes)
    result = torch.zeros_like(index)
    for i in order:
        result = result * int(sizes[i]) + digits[i]
    return result
