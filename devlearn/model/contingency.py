"""Events and contingency statistics as count tensors.

Atomic events are (variable, qualitative value) pairs: "v changes to a" (paper 2). Event
ids are laid out variable by variable: id = offset[v] + code. For every ordered pair
(E1, E2) the table counts how often an occurrence of E1 at t was followed by E2 within
the window [t, t + window] (the motor command is seen at the step it is issued, its
effect from the next step on); with the base rate Pr(E2 within a window from a random
timestep) this gives the contingency test of paper 2 (E2 "more likely to occur within a
short time period after E1 than it would have otherwise").

Counts are updated a chunk of timesteps at a time with one matrix product. A new
landmark splits one interval event into three; `remap` moves every count onto the new
ids with one matrix M [E, E']: counts of the split interval are shared equally between
the two new intervals (so every row and column total is kept), the new landmark event
starts empty.
"""

from __future__ import annotations

import torch

from devlearn.qualitative.quantity_space import Insertion


class EventIndex:
    def __init__(self, n_values: torch.Tensor):
        self.n_values = n_values.clone()  # [V] qualitative values per variable
        self.offsets = torch.cat([torch.zeros(1, dtype=torch.long), self.n_values.cumsum(0)[:-1]])
        self.n_events = int(self.n_values.sum())
        self.variable_of = torch.repeat_interleave(torch.arange(len(n_values)), self.n_values)
        self.code_of = torch.arange(self.n_events) - self.offsets[self.variable_of]

    def occurrences(self, codes: torch.Tensor) -> torch.Tensor:
        """codes [T + 1, V] (row 0 = the step before) -> [T, E] bool: which events fired."""
        changed = codes[1:] != codes[:-1]  # [T, V]
        ids = self.offsets[None, :] + codes[1:]
        fired = torch.zeros(len(changed), self.n_events, dtype=torch.bool)
        rows = torch.arange(len(changed))[:, None].expand_as(ids)
        fired[rows[changed], ids[changed]] = True
        return fired

    def split_matrix(self, insertion: Insertion) -> tuple["EventIndex", torch.Tensor]:
        """The index after `insertion`, and M [E, E'] carrying counts from old ids to new."""
        v, s = insertion.variable, insertion.split_code
        n_values = self.n_values.clone()
        n_values[v] += 2
        new = EventIndex(n_values)
        # old code c on v -> c below the split, c + 2 above it; the split interval is shared
        # equally by its two halves (s and s + 2) and the new landmark (s + 1) starts empty
        on_v = self.variable_of == v
        shift = torch.where(on_v & (self.code_of > s), 2, 0)
        target = new.offsets[self.variable_of] + self.code_of + shift
        split = on_v & (self.code_of == s)
        rows = torch.arange(self.n_events)
        matrix = torch.zeros(self.n_events, new.n_events, dtype=torch.float64)
        matrix[rows, target] = torch.where(split, 0.5, 1.0).to(torch.float64)
        matrix[rows[split], target[split] + 2] = 0.5
        return new, matrix


class ContingencyTable:
    def __init__(self, index: EventIndex, window: int):
        self.index, self.window = index, window
        e = index.n_events
        self.pair_counts = torch.zeros(e, e, dtype=torch.float64)  # E1 at t, E2 in [t, t + window]
        self.event_counts = torch.zeros(e, dtype=torch.float64)  # occurrences of each event
        self.soon_counts = torch.zeros(e, dtype=torch.float64)  # timesteps with E_j in [t, t + window]
        self.same_counts = torch.zeros(e, e, dtype=torch.float64)  # E1 and E2 in the same timestep
        self.timesteps = 0.0

    def add(self, occurrences: torch.Tensor, resolvable: int) -> None:
        """occurrences [T', E] (the first `resolvable` rows have complete windows)."""
        if resolvable <= 0:
            return
        cumulative = torch.cat(
            [torch.zeros(1, occurrences.shape[1], dtype=torch.float64), occurrences.to(torch.float64).cumsum(0)]
        )
        rows = torch.arange(resolvable)
        soon = (cumulative[rows + self.window + 1] - cumulative[rows]) > 0  # [R, E]
        starts = occurrences[:resolvable].to(torch.float64)
        self.pair_counts += starts.T @ soon.to(torch.float64)
        self.same_counts += starts.T @ starts
        self.event_counts += starts.sum(0)
        self.soon_counts += soon.sum(0)
        self.timesteps += resolvable

    def conditional(self) -> torch.Tensor:
        """Pr(E2 within the window | E1) as [E, E]."""
        return self.pair_counts / self.event_counts[:, None].clamp(min=1)

    def identities(self, threshold: float) -> torch.Tensor:
        """[E, E] bool: pairs that (nearly) always happen in the same timestep, both ways --
        two readings of one change (hx' and cx' while the block rests), not a contingency."""
        same = self.same_counts / self.event_counts[:, None].clamp(min=1)
        return (same >= threshold) & (same.T >= threshold)

    def base_rate(self) -> torch.Tensor:
        """Pr(E2 within a window from a random timestep) as [E]."""
        return self.soon_counts / max(self.timesteps, 1.0)

    def remap(self, new_index: EventIndex, matrix: torch.Tensor) -> None:
        self.pair_counts = matrix.T @ self.pair_counts @ matrix
        self.same_counts = matrix.T @ self.same_counts @ matrix
        self.event_counts = matrix.T @ self.event_counts
        self.soon_counts = matrix.T @ self.soon_counts
        self.index = new_index

    def state_dict(self) -> dict:
        return {
            "pair_counts": self.pair_counts.clone(),
            "same_counts": self.same_counts.clone(),
            "event_counts": self.event_counts.clone(),
            "soon_counts": self.soon_counts.clone(),
            "timesteps": self.timesteps,
            "n_values": self.index.n_values.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        from devlearn.checkpoints import expect_shape

        e = EventIndex(state["n_values"]).n_events
        for name, shape in (
            ("pair_counts", (e, e)),
            ("same_counts", (e, e)),
            ("event_counts", (e,)),
            ("soon_counts", (e,)),
        ):
            expect_shape(f"contingency table's {name}", state[name], shape)
        self.index = EventIndex(state["n_values"])
        self.pair_counts = state["pair_counts"].clone()
        self.same_counts = state["same_counts"].clone()
        self.event_counts = state["event_counts"].clone()
        self.soon_counts = state["soon_counts"].clone()
        self.timesteps = state["timesteps"]
