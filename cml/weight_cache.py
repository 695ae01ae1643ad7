"""Arrays derived from a CML's weights, rebuilt only when the weights change.

Planning at swarm scale reads the same few products of W_q and W_v every control period (the
utility table W_vᵀ W_q, W_q's rows): building them once and gathering from them is what makes a
1000-agent call cheap. They must never outlive the weights they were built from, and the weights
change in several ways: ``update`` (eqs. 3, 4) edits columns in place, ``load_state_dict`` and
:class:`cml.population.PopulationCML` replace the tensors, a test may assign new ones. So the key
is each weight tensor itself (held, so its identity cannot be reused) together with torch's
in-place version counter (``Tensor._version``, bumped by every in-place op, indexed assignment
included). Writes that bypass torch (through a ``.numpy()`` view or ``.data``) are not seen: call
:meth:`WeightCache.clear` after those.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

import torch

T = TypeVar("T")


class WeightCache(Generic[T]):
    """``build(W_q, W_v)`` of a model, cached until either weight tensor is replaced or edited in place.

    Args:
        model: anything with ``W_q`` and ``W_v`` tensors (a :class:`cml.model.CognitiveMapLearner`).
        build: computes the derived value from (W_q, W_v).
    """

    def __init__(self, model: object, build: Callable[[torch.Tensor, torch.Tensor], T]) -> None:
        self.model = model
        self.build = build
        self._source: tuple[torch.Tensor, int, torch.Tensor, int] | None = None
        self._value: T | None = None
        self.builds = 0
        """How many times the value was (re)built."""

    def get(self) -> T:
        """The derived value for the model's current weights."""
        w_q, w_v = self.model.W_q, self.model.W_v  # type: ignore[attr-defined]
        src = self._source
        if src is None or src[0] is not w_q or src[1] != w_q._version or src[2] is not w_v or src[3] != w_v._version:
            self._value = self.build(w_q, w_v)
            self._source = (w_q, w_q._version, w_v, w_v._version)
            self.builds += 1
        return self._value  # type: ignore[return-value]

    def clear(self) -> None:
        """Forget the value (after writing the weights other than through torch)."""
        self._source, self._value = None, None
