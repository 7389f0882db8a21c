"""State-dependent friction coefficient of the pad-disc pair, [PTMC07] Sec. 4.2 (reconstructed).

The paper fits mu = a (1 + v / v0)^b (Eq. 14/15 with Y = mu, X = 1 + v / v0) and adapts a and b
to the pad surface pressure p (Eq. 16), valid for 2 to 5 bar. As printed, a = -0.428 p / p0 is
negative; the reading that reproduces the paper's mu_min = 0.3 is that the printed term is the
intercept of the log-log line (Eq. 15): log10 a = -0.428 p / p0 ([NOTES] 2). Below the valid
pressure range the paper extrapolates "with a 3rd-order polynomial with a continuous transition
into mu = 0.3": here the cubic Hermite with value ``mu_zero`` and zero slope at p = 0 and the
model's value and slope at the lower limit, fully fixed by those four conditions ([NOTES] 2),
floored at ``mu_zero`` (a labelled departure, see :meth:`FrictionModel.mu`).
Towards v = 0 the power law overshoots (0.6 to 0.8), so v is clamped at ``v_clamp``. Above the
valid range the paper says nothing; extrapolated, the power law falls to mu = 0.13 at 18 bar, so mu
is held at its value at ``pressure_max`` there (a labelled departure; :func:`in_validity` flags it).
All functions accept numpy arrays (a leading batch axis) as well as floats.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from sehb_cli.physics.xp import array

LN10 = math.log(10.0)


@dataclass(frozen=True)
class FrictionModel:
    """Coefficients of the reconstructed [PTMC07] Eq. 16 model (defaults: the paper's fit).

    Attributes
    ----------
    intercept_coefficient : c_a in log10 a = c_a p / p0, [-] (paper: -0.428)
    exponent_coefficient : c_b in b = c_b (p / p0)^e_b, [-] (paper: -0.1106)
    exponent_power : e_b, [-] (paper: -0.703)
    reference_pressure : p0, [Pa] (paper: 10 bar)
    reference_speed : v0, [m/s] (paper: 1 m/s)
    pressure_min, pressure_max : validity range of the fit, [Pa] (paper: 2 to 5 bar)
    mu_zero : value of the extrapolating cubic at p = 0, [-] (paper: 0.3)
    speed_clamp : lowest sliding speed used in the power law, [m/s] ([NOTES] 2: 1 to 2 m/s)
    """

    intercept_coefficient: float = -0.428
    exponent_coefficient: float = -0.1106
    exponent_power: float = -0.703
    reference_pressure: float = 10.0e5
    reference_speed: float = 1.0
    pressure_min: float = 2.0e5
    pressure_max: float = 5.0e5
    mu_zero: float = 0.3
    speed_clamp: float = 1.0

    def power_law(self, pressure, speed, xp=array):
        """mu and d mu / d p of the power law, [-] and [1/Pa], [PTMC07] Eqs. 14 to 16."""
        pr = pressure / self.reference_pressure
        x = 1.0 + xp.maximum(speed, self.speed_clamp) / self.reference_speed
        ln_x = xp.log(x)
        b = self.exponent_coefficient * pr**self.exponent_power  # [PTMC07] Eq. 16, b
        ln_mu = self.intercept_coefficient * pr * LN10 + b * ln_x  # Eq. 15 with log10 a = c_a p/p0
        mu = xp.exp(ln_mu)
        dln_mu_dpr = self.intercept_coefficient * LN10 + self.exponent_power * b / pr * ln_x
        return mu, mu * dln_mu_dpr / self.reference_pressure

    def mu(self, pressure, speed, xp=array):
        """Friction coefficient at pad surface pressure [Pa] and sliding speed [m/s], [-].

        Arrays broadcast; with ``xp=sehb_cli.physics.xp.scalar`` floats in, a float out."""
        scalar_input = xp is not array
        p = xp.maximum(pressure if scalar_input else np.asarray(pressure, dtype=float), 0.0)
        p1 = self.pressure_min
        # differs from extrapolating Eq. 16 above pressure_max, which sends mu to 0.13 at 18 bar (below
        # the self-energisation limit of the prototype): held at its value at the edge of the fit
        law, _ = self.power_law(xp.minimum(xp.maximum(p, p1), self.pressure_max), speed, xp)
        f1, m1 = self._at_lower_limit(speed) if isinstance(speed, float) else self.power_law(p1, speed, xp)
        t = xp.minimum(p / p1, 1.0)
        # cubic Hermite on [0, p1]: value mu_zero and slope 0 at p = 0, f1 and m1 at p1 ([NOTES] 2)
        cubic = (
            (2 * t**3 - 3 * t**2 + 1) * self.mu_zero + (-2 * t**3 + 3 * t**2) * f1 + (t**3 - t**2) * p1 * m1
        )
        # differs from [NOTES] 2: at high sliding speed the Hermite cubic dips below mu_zero
        # (0.281 at 1 bar, 17.75 m/s); floored so that the paper's "minimum friction value" holds
        out = xp.where(p < p1, xp.maximum(cubic, self.mu_zero), law)
        if scalar_input:
            return out
        return float(out) if np.ndim(out) == 0 else out

    @functools.lru_cache(maxsize=64)  # noqa: B019 - frozen and hashable: the cache is per model and speed
    def _at_lower_limit(self, speed: float) -> tuple[float, float]:
        """Value and slope of the power law at pressure_min for one sliding speed (cached)."""
        from sehb_cli.physics.xp import scalar

        return self.power_law(self.pressure_min, speed, scalar)

    def in_validity(self, pressure) -> bool:
        """True where the pressure lies inside the range the fit was made on."""
        return bool(
            np.all((np.asarray(pressure) >= self.pressure_min) & (np.asarray(pressure) <= self.pressure_max))
        )
