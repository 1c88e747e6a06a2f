"""A running observation normaliser whose statistics live in the checkpoint.

``(obs - mean) / sqrt(var + eps)``, clipped to ``+-clip``; the statistics are
updated from every observation the rollouts see (parallel Welford update) and
frozen at evaluation. Off by default: the paper's reference does not
normalise.

An entry that never varies in training (on Lift with the full observation, the
training object's three sizes) ends with a variance of about ``1e-4 / steps``,
so its scale is ``sqrt(eps)``, 1e-4: another object's size a few centimetres
away arrives hundreds of standard deviations off, clipped to ``clip``, in an
input the policy only ever saw at 0, and zero-shot transfer fails in the
approach. :meth:`RunningNormalizer.centre_constant`, which every trained policy's
loading calls (``safegrasp.evaluate.load_policy``), gives such entries a scale of 1:
the training object still sees about 0 there, another one its difference in metres.
(Centring them in training too transferred worse: docs/results.md.)
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

CONSTANT_STD = 1e-3
"""Below this standard deviation an entry counts as constant in training (a scale of
``sqrt(var + eps)``; the entries that do vary here are centimetres or more)."""


class RunningNormalizer:
    """Mean and variance of a stream of vectors of size ``dim``."""

    def __init__(
        self, dim: int, clip: float = 10.0, eps: float = 1e-8, passthrough: tuple[int, ...] = ()
    ) -> None:
        """``passthrough``: entries left as they are (e.g. the one that selects an expert)."""
        self.mean = np.zeros(dim)
        self.var = np.ones(dim)
        self.count = 1e-4
        self.clip, self.eps = clip, eps
        self.passthrough = list(passthrough)
        self.fixed: dict | None = None
        """Set by :meth:`fix_rows`: rows it names are scaled by statistics of their own."""

    def fix_rows(self, column: int, values: list[int], state: dict) -> None:
        """Scale every row whose entry ``column`` (rounded) is one of ``values`` with the
        statistics of ``state`` (another normaliser's ``state_dict``), never updated:
        frozen networks reused from another run (those rows) see their inputs as they
        were trained, while the others' statistics run on."""
        self.fixed = {
            "column": int(column),
            "values": [int(v) for v in values],
            "mean": state["mean"].numpy().astype(np.float64),
            "var": state["var"].numpy().astype(np.float64),
        }

    def constant_entries(self, min_std: float = CONSTANT_STD) -> list[int]:
        """The entries whose scale ``sqrt(var + eps)`` is below ``min_std``."""
        if not min_std > 0:
            raise ValueError(f"min_std={min_std!r} must be > 0")
        return [int(i) for i in np.flatnonzero(np.sqrt(self.var + self.eps) < min_std)]

    def centre_constant(self, min_std: float = CONSTANT_STD) -> list[int]:
        """Give each of the :meth:`constant_entries` a scale of 1 (its variance set to
        ``1 - eps``), here and in :meth:`fix_rows`' statistics: it is then centred only.
        Returns the entries changed (of the main statistics)."""
        entries = self.constant_entries(min_std)
        self.var[entries] = 1.0 - self.eps
        if self.fixed is not None:
            var = self.fixed["var"]
            var[np.sqrt(var + self.eps) < min_std] = 1.0 - self.eps
        return entries

    def update(self, batch: np.ndarray) -> None:
        """Fold a batch (n, dim) into the (running) statistics."""
        x = np.asarray(batch, dtype=np.float64).reshape(-1, self.mean.size)
        n = x.shape[0]
        # One row (a rollout step's): its mean is the row and its variance 0, exactly,
        # so the same statistics to the bit without numpy's reductions.
        delta = (x[0] if n == 1 else x.mean(0)) - self.mean
        total = self.count + n
        self.mean = self.mean + delta * n / total
        m2 = self.var * self.count
        if n > 1:
            m2 = m2 + x.var(0) * n
        m2 = m2 + delta**2 * self.count * n / total
        self.var = m2 / total
        self.count = total

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64)
        z = self._scale(x, self.mean, self.var)
        if self.fixed is not None:
            f = self.fixed
            rows = np.isin(np.round(x[..., f["column"]]), f["values"])
            if rows.any():
                z[rows] = self._scale(x[rows], f["mean"], f["var"])
        return z.astype(np.float32)

    def _scale(self, x: np.ndarray, mean: np.ndarray, var: np.ndarray) -> np.ndarray:
        z = np.clip((x - mean) / np.sqrt(var + self.eps), -self.clip, self.clip)
        z[..., self.passthrough] = x[..., self.passthrough]
        return z

    def state_dict(self) -> dict:
        state = {
            "mean": torch.as_tensor(self.mean),
            "var": torch.as_tensor(self.var),
            "count": float(self.count),
            "clip": self.clip,
        }
        if self.fixed is not None:
            state["fixed"] = {
                **self.fixed,
                "mean": torch.as_tensor(self.fixed["mean"]),
                "var": torch.as_tensor(self.fixed["var"]),
            }
        return state

    def load_state_dict(self, state: dict) -> None:
        self.mean = state["mean"].numpy().astype(np.float64)
        self.var = state["var"].numpy().astype(np.float64)
        self.count, self.clip = float(state["count"]), float(state["clip"])
        self.fixed = None
        if "fixed" in state:
            f = state["fixed"]
            self.fix_rows(f["column"], f["values"], f)


class NormalizedActor(nn.Module):
    """An actor that normalises its input with frozen statistics (for evaluation)."""

    def __init__(self, actor: nn.Module, normalizer: RunningNormalizer | None) -> None:
        super().__init__()
        self.actor, self.normalizer = actor, normalizer

    def distribution(self, obs: torch.Tensor):
        if self.normalizer is not None:
            obs = torch.as_tensor(self.normalizer(obs.numpy()))
        return self.actor.distribution(obs)
