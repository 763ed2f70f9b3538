"""Quantity spaces: sorted landmarks per variable, and the qualitative values they induce.

With landmarks l_0 < ... < l_{L-1}, a variable has 2L + 1 qualitative values, coded
  2i     the open interval (l_{i-1}, l_i)   (l_{-1} = -inf, l_L = +inf)
  2i + 1 the landmark l_i                   (the value lies within `tolerance` of it)
(paper 2: Q(v) = {(-inf, v1*), v1*, (v1*, v2*), v2*, (v2*, +inf)}). Inserting a landmark into
the interval coded 2j splits it into 2j, 2j + 1, 2j + 2 and shifts every code above by 2;
`insert` returns that map so every table over the variable can be remapped.

All variables are coded at once: landmarks live in one [V, max_landmarks] tensor padded
with +inf, so coding N observations is two comparisons and a sum.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Insertion:
    """What a new landmark did to its variable's codes."""

    variable: int
    value: float
    split_code: int  # the old interval code that was split
    # old code c -> new codes: c if c < split_code; split_code -> split_code..split_code + 2; c + 2 above

    def new_range(self, low: int, high: int) -> tuple[int, int]:
        """Remap an inclusive range of old codes to the new codes covering the same values."""
        new_low = low if low < self.split_code else (low if low == self.split_code else low + 2)
        new_high = high if high < self.split_code else high + 2
        return new_low, new_high


class QuantitySpaces:
    def __init__(self, n_variables: int, tolerances: torch.Tensor, max_landmarks: int = 16):
        self.n_variables = n_variables
        self.max_landmarks = max_landmarks
        self.tolerances = tolerances.to(torch.float64).clone()  # [V]: "at a landmark" within this
        self.landmarks = torch.full((n_variables, max_landmarks), float("inf"), dtype=torch.float64)
        self.counts = torch.zeros(n_variables, dtype=torch.long)
        # what each landmark gained the rule that drew or last moved it (inf: given, never moved)
        self.strengths = torch.full((n_variables, max_landmarks), float("inf"), dtype=torch.float64)

    # -- reading
    def values(self, variable: int) -> list[float]:
        # numpy views: read at every backchained motor command, on a few numbers
        return self.landmarks.numpy()[variable, : self.counts.numpy()[variable]].tolist()

    def n_values(self, variable: int | None = None):
        """2L + 1 qualitative values (all variables as a [V] tensor when variable is None)."""
        counts = self.counts if variable is None else self.counts[variable]
        return 2 * counts + 1

    def code(self, observations: torch.Tensor) -> torch.Tensor:
        """[..., V] real values -> [..., V] long codes."""
        if observations.dim() == 1:  # one observation (every control step): numpy, no reshaping
            return self._count_codes(
                self.landmarks.numpy(), observations.to(torch.float64).numpy(), self.tolerances.numpy()
            )
        shape = observations.shape
        rows = observations.reshape(-1, self.n_variables).T  # [V, N]
        return self._code(rows, self.landmarks, self.tolerances[:, None]).T.reshape(shape)

    def code_rows(self, values: torch.Tensor, variables: torch.Tensor) -> torch.Tensor:
        """[B, M] real values, row b of variable variables[b] -> [B, M] codes."""
        return self._code(values, self.landmarks[variables], self.tolerances[variables][:, None])

    def code_value(self, variable: int, value: float) -> int:
        """The code of one real value of one variable: `_code`'s two counts as binary searches
        on the sorted landmarks, without building tensors for a single number."""
        tolerance = float(self.tolerances[variable])
        marks = self.values(variable)
        below = bisect.bisect_left(marks, value - tolerance)
        up_to = bisect.bisect_right(marks, value + tolerance)
        return 2 * below + int(up_to > below)

    @staticmethod
    def _code(values: torch.Tensor, landmarks: torch.Tensor, tolerance: torch.Tensor) -> torch.Tensor:
        # code = 2 x (landmarks clearly below) + (1 if within tolerance of a landmark); the
        # landmarks are sorted (padded with +inf), so both counts are binary searches
        values = values.to(torch.float64).contiguous()
        if values.shape[1] <= 8:
            return QuantitySpaces._count_codes(landmarks.numpy(), values.numpy(), tolerance.numpy())
        below = torch.searchsorted(landmarks, values - tolerance, side="left")
        up_to = torch.searchsorted(landmarks, values + tolerance, side="right")
        return 2 * below + (up_to > below).long()

    @staticmethod
    def _count_codes(marks, values, tolerance) -> torch.Tensor:
        """`_code` for one or a few observations, on numpy: [V, L] landmarks, [V] (or [V, N])
        values and tolerances -> [V] (or [V, N]) codes. Counting with numpy broadcasts is several
        times cheaper than two batched searchsorted calls, or than torch ops on a few numbers;
        the same counts."""
        low, high = values - tolerance, values + tolerance
        if values.ndim == 1:
            low, high = low[:, None], high[:, None]
        else:
            marks, low, high = marks[:, :, None], low[:, None, :], high[:, None, :]
        below = (marks < low).sum(axis=1)
        up_to = (marks <= high).sum(axis=1)
        return torch.from_numpy(2 * below + (up_to > below))

    def value_range(self, variable: int, code: int) -> tuple[float, float]:
        """The real values a code stands for: (l, l) for a landmark, its open bounds for an
        interval (infinite at the ends)."""
        marks = self.values(variable)
        if code % 2 == 1:
            return marks[code // 2], marks[code // 2]
        i = code // 2
        return (float("-inf") if i == 0 else marks[i - 1]), (float("inf") if i == len(marks) else marks[i])

    def codes_with_sign(self, variable: int, sign: int) -> tuple[int, int]:
        """The inclusive code range of values strictly below 0 (sign < 0) or above it (sign > 0);
        needs a landmark at 0, as every motor and direction-of-change variable has."""
        marks = self.values(variable)
        if 0.0 not in marks:
            raise ValueError(f"variable {variable} has no landmark at 0 to split its sign")
        zero = 2 * marks.index(0.0) + 1
        return (0, zero - 1) if sign < 0 else (zero + 1, 2 * len(marks))

    def describe(self, variable: int, code: int) -> str:
        """Human-readable qualitative value, e.g. '(300, inf)' or '2.0'."""
        marks = self.values(variable)
        if code % 2 == 1:
            return f"{marks[code // 2]:.4g}"
        i = code // 2
        low = "-inf" if i == 0 else f"{marks[i - 1]:.4g}"
        high = "inf" if i == len(marks) else f"{marks[i]:.4g}"
        return f"({low}, {high})"

    def describe_range(self, variable: int, low: int, high: int) -> str:
        if low == high:
            return self.describe(variable, low)
        marks = self.values(variable)
        lo = "-inf" if low == 0 else (f"{marks[low // 2 - 1]:.4g}" if low % 2 == 0 else f"[{marks[low // 2]:.4g}")
        hi = (
            "inf"
            if high == 2 * len(marks)
            else (f"{marks[high // 2]:.4g}" if high % 2 == 0 else f"{marks[high // 2]:.4g}]")
        )
        left = "(" if not lo.startswith("[") else ""
        right = ")" if not hi.endswith("]") else ""
        return f"{left}{lo}, {hi}{right}"

    # -- growing
    def can_insert(self, variable: int, value: float, min_separation: float) -> bool:
        if self.counts[variable] >= self.max_landmarks:
            return False
        marks = self.landmarks[variable, : self.counts[variable]]
        return bool(((marks - value).abs() > max(min_separation, 2 * float(self.tolerances[variable]))).all())

    def insert(self, variable: int, value: float, strength: float = float("inf")) -> Insertion:
        marks = self.values(variable)
        j = sum(1 for m in marks if m < value)
        marks.insert(j, float(value))
        strengths = self.strengths[variable, : len(marks) - 1].tolist()
        strengths.insert(j, float(strength))
        self.landmarks[variable, : len(marks)] = torch.tensor(marks, dtype=torch.float64)
        self.strengths[variable, : len(marks)] = torch.tensor(strengths, dtype=torch.float64)
        self.counts[variable] = len(marks)
        return Insertion(variable, float(value), 2 * j)

    def movable(self, variable: int, value: float) -> int | None:
        """The index of the landmark nearest `value` if it can move there: it stays between its
        neighbours, further than the tolerance band from each (a move keeps every code)."""
        marks = self.values(variable)
        if not marks:
            return None
        index = min(range(len(marks)), key=lambda i: abs(marks[i] - value))
        gap = 2 * float(self.tolerances[variable])
        below = marks[index - 1] if index > 0 else -float("inf")
        above = marks[index + 1] if index + 1 < len(marks) else float("inf")
        if not (below + gap < value < above - gap) or abs(marks[index] - value) <= gap:
            return None
        return index

    def codes_if_moved(self, variable: int, values: torch.Tensor, index: int, value: float) -> torch.Tensor:
        """[N] values of `variable` -> their codes were its landmark `index` at `value`."""
        marks = self.landmarks[variable].clone()
        marks[index] = float(value)
        return self._code(values[None, :], marks[None, :], self.tolerances[variable].reshape(1, 1))[0]

    def move(self, variable: int, index: int, value: float, strength: float) -> None:
        """Move one landmark within its interval: every code keeps its meaning's place, so no
        table is remapped (counts of the two intervals beside it were made at the old value)."""
        if self.movable(variable, value) != index:
            raise ValueError(f"landmark {index} of variable {variable} cannot move to {value}")
        self.landmarks[variable, index] = float(value)
        self.strengths[variable, index] = float(strength)

    def state_dict(self) -> dict:
        return {
            "landmarks": self.landmarks.clone(),
            "counts": self.counts.clone(),
            "tolerances": self.tolerances.clone(),
            "strengths": self.strengths.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        if state["landmarks"].shape != self.landmarks.shape:
            raise ValueError("quantity spaces in the checkpoint have another shape (max_landmarks or variables)")
        self.landmarks.copy_(state["landmarks"])
        self.counts.copy_(state["counts"])
        self.tolerances.copy_(state["tolerances"])
        # a checkpoint from before landmarks could move: every landmark as given
        self.strengths.copy_(state.get("strengths", torch.full_like(self.strengths, float("inf"))))
