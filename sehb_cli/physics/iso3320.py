"""Preferred cylinder bores and piston-rod diameters of [ISO3320] (metric series), [m].

Only the preferred bores are listed (the bracketed secondary sizes 90, 110, 140, ... are left out).
"""

from __future__ import annotations

from collections.abc import Callable

BORES = tuple(
    d * 1e-3 for d in (8, 10, 12, 16, 20, 25, 32, 40, 50, 63, 80, 100, 125, 160, 200, 250, 320, 400, 500)
)
RODS = tuple(
    d * 1e-3
    for d in (
        4,
        5,
        6,
        8,
        10,
        12,
        14,
        16,
        18,
        20,
        22,
        25,
        28,
        32,
        36,
        40,
        45,
        50,
        56,
        63,
        70,
        80,
        90,
        100,
        110,
        125,
        140,
        160,
        180,
        200,
        220,
        250,
        280,
        320,
        360,
    )
)
ROD_TO_BORE = 0.625
"""Rod-to-bore diameter ratio aimed at when a rod is chosen: that of both prototype cylinders
(40/25 and 80/50), an area ratio of 1.64, close to the [ISO3320] ratio phi = 1.6."""


def rod_for_bore(bore: float) -> float:
    """The [ISO3320] rod nearest to ``ROD_TO_BORE`` times the bore (smaller one on a tie), [m]."""
    target = ROD_TO_BORE * bore
    return min((r for r in RODS if r < bore), key=lambda r: (abs(r - target), r))


def smallest_bore(accept: Callable[[float], bool]) -> float | None:
    """The smallest [ISO3320] bore for which ``accept(bore)`` holds, or None."""
    for bore in BORES:
        if accept(bore):
            return bore
    return None
