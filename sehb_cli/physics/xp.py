"""Array namespaces for the component laws: numpy for arrays, ``scalar`` for one state as floats.

The laws in :mod:`sehb_cli.physics.hydraulics` are written once against a namespace ``xp``. For
a batch the namespace is numpy; for a single state vector it is :data:`scalar`, the same operations
on Python floats through :mod:`math`, which costs about a tenth of numpy's per-call overhead on
0-d values (what makes a single integration fast). Both give the same numbers.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else (hi if x > hi else x)


def _logaddexp0(x: float) -> float:
    """log(1 + exp(x)) without overflow (numpy's logaddexp(0, x))."""
    return x + math.log1p(math.exp(-x)) if x > 0 else math.log1p(math.exp(x))


scalar = SimpleNamespace(
    tanh=math.tanh,
    exp=math.exp,
    sqrt=math.sqrt,
    log=math.log,
    log1p=math.log1p,
    maximum=lambda a, b: a if a > b else b,
    minimum=lambda a, b: a if a < b else b,
    clip=_clip,
    logaddexp0=_logaddexp0,
    abs=abs,
    where=lambda cond, a, b: a if cond else b,
)
"""Scalar namespace: float in, float out."""

array = SimpleNamespace(
    tanh=np.tanh,
    exp=np.exp,
    sqrt=np.sqrt,
    log=np.log,
    log1p=np.log1p,
    maximum=np.maximum,
    minimum=np.minimum,
    clip=lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi),  # np.clip costs ~7 us a call
    logaddexp0=lambda x: np.logaddexp(0.0, x),
    abs=np.abs,
    where=np.where,
)
"""Array namespace: numpy with the cheaper clip."""
