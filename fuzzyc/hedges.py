"""Hedges: words that modify a term's degree in a condition (`d is very far`).

fuzzylite's hedges, with its formulas (pyfuzzylite 8, ``fuzzylite/hedge.py``);
`not` is the rule language's own negation.  Several apply right to left:
`very somewhat far` is very(somewhat(far)).
"""

from __future__ import annotations

import numpy as np

HEDGES = {
    "very": lambda x: x ** 2,
    "somewhat": np.sqrt,
    "extremely": lambda x: np.where(x <= 0.5, 2 * x ** 2, 1 - 2 * (1 - x) ** 2),
    "seldom": lambda x: np.where(x <= 0.5, np.sqrt(0.5 * x), 1 - np.sqrt(0.5 * (1 - x))),
    "any": lambda x: np.ones_like(x),
}


def apply(hedges: tuple[str, ...], degree: np.ndarray) -> np.ndarray:
    """The degree under the hedges, the innermost (last written) first."""
    for hedge in reversed(hedges):
        degree = HEDGES[hedge](degree)
    return degree
