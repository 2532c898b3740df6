"""A bounded streaming percentile sketch for non-negative quantities (errors, times).

Values are counted in logarithmic bins: bin ``i`` holds ``(γ^(i-1), γ^i]`` with
``γ = (1 + α) / (1 - α)``, and stands for ``2γ^i / (γ + 1)``, which is within a relative
``α`` of every value in it. So the sketch's q-th percentile is within ``α·x`` of ``x``, the
exact order statistic of rank ``floor(q/100 · (n - 1))`` (NumPy's ``method="lower"``),
for every ``x`` in ``[min_value, max_value]``; a value below ``min_value`` (zero included)
counts as 0, one above ``max_value`` as ``max_value``. Its memory is fixed by the range
and ``α`` (about 3500 counts for the defaults), whatever the number of values.
"""

from __future__ import annotations

import math

import numpy as np

REL_ERROR = 0.005
"""Default relative error bound α of a percentile (0.5 %)."""


class QuantileSketch:
    """Counts of values in logarithmic bins, plus their exact count, sum, min and max.

    Parameters
    ----------
    rel_error : float
        The bound α of a percentile's relative error, in (0, 1).
    min_value, max_value : float
        The range within which the bound holds (in the values' unit).
    """

    def __init__(
        self, rel_error: float = REL_ERROR, min_value: float = 1e-6, max_value: float = 1e9
    ) -> None:
        if not 0.0 < rel_error < 1.0:
            raise ValueError("rel_error must be in (0, 1)")
        if not 0.0 < min_value < max_value:
            raise ValueError("need 0 < min_value < max_value")
        self.rel_error = rel_error
        self.min_value = min_value
        self.max_value = max_value
        self._gamma = (1.0 + rel_error) / (1.0 - rel_error)
        self._log_gamma = math.log(self._gamma)
        self._i0 = math.ceil(math.log(min_value) / self._log_gamma)
        n_bins = math.ceil(math.log(max_value) / self._log_gamma) - self._i0 + 1
        self.counts = np.zeros(n_bins, dtype=np.int64)
        self.zeros = 0
        self.n = 0
        self.total = 0.0
        self.low = math.inf
        self.high = -math.inf

    def add(self, x: np.ndarray) -> None:
        """Count the finite values of ``x`` (NaN and infinities are left out)."""
        x = np.asarray(x, dtype=float)
        x = x[np.isfinite(x)]
        if not len(x):
            return
        self.n += len(x)
        self.total += float(x.sum())
        self.low = min(self.low, float(x.min()))
        self.high = max(self.high, float(x.max()))
        small = x < self.min_value
        self.zeros += int(small.sum())
        big = np.minimum(x[~small], self.max_value)
        i = np.ceil(np.log(big) / self._log_gamma).astype(np.int64) - self._i0
        np.clip(i, 0, len(self.counts) - 1, out=i)
        self.counts += np.bincount(i, minlength=len(self.counts))

    def percentile(self, q: float) -> float:
        """The q-th percentile (q in [0, 100]) within the stated bound; NaN with no values."""
        if not self.n:
            return math.nan
        rank = math.floor(q / 100.0 * (self.n - 1))
        if rank < self.zeros:
            return min(max(0.0, self.low), self.high)
        k = int(np.searchsorted(np.cumsum(self.counts), rank - self.zeros, side="right"))
        estimate = 2.0 * self._gamma ** (k + self._i0) / (self._gamma + 1.0)
        return min(max(estimate, self.low), self.high)  # the exact extremes only help

    def mean(self) -> float:
        """The exact mean; NaN with no values."""
        return self.total / self.n if self.n else math.nan
