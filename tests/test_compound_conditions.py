"""Compound conditions take the rules strategy under every AND and OR: `not` of a compound
condition, and an `or` inside an `and`.

Where the OR is the AND's dual (norms.DUALS), `not` is pushed onto the literals (De Morgan,
exact with NOT = 1 - x), and the condition flattens into rows as before (ir: strength).  A
condition that still does not flatten (an `or` inside an `and` under an OR other than max, a
`not` of a compound under a pair that is not dual) is evaluated as its expression tree at run
time (ir: strength, condition), in the integers of the AND fold and the OR of alternatives.
Each base: the rules strategy, C = Python bit for bit, within 0.5% of the reference engine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyc import norms
from fuzzyc.interop import import_fcl_with_warnings

from conftest import compiled_and_verified

DEMORGAN = Path(__file__).parent / "data" / "jfuzzylogic" / "demorgan.fcl"


@pytest.mark.parametrize("and_, or_", sorted(norms.DUALS.items()))
def test_each_dual_pair_satisfies_de_morgan(and_, or_):
    """S(a, b) = 1 - T(1 - a, 1 - b) on a grid with 0 and 1 and the nilpotent and
    drastic norms' thresholds (a + b = 1, a degree of 1)."""
    values = np.array([0.0, 0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 0.9, 1.0])
    a, b = (grid.ravel() for grid in np.meshgrid(values, values))
    complement = 1.0 - norms.T_NORMS[and_](1.0 - a, 1.0 - b)
    assert np.allclose(norms.S_NORMS[or_](a, b), complement, atol=1e-12)


def test_normalized_sum_is_nobodys_dual():
    assert "normalized_sum" not in norms.DUALS.values()
    assert set(norms.DUALS) <= set(norms.T_NORMS) and set(norms.DUALS.values()) <= set(norms.S_NORMS)


def demorgan(and_line: str) -> str:
    """demorgan.fcl (jFuzzyLogic's testDeMorgan rules) with the given AND, as .fuzzy text."""
    text = DEMORGAN.read_text(encoding="utf-8").replace("AND : PROD", f"AND : {and_line}")
    fuzzy, _ = import_fcl_with_warnings(text, str(DEMORGAN), None)
    return fuzzy


# jFuzzyLogic's AND keywords and the OR it implies with each (HAMACHER: EINSTEIN, not its dual)
DEMORGAN_ANDS = {"MIN": "max", "PROD": "probabilistic_sum", "BDIF": "bounded_sum", "DMIN": "drastic_sum",
                 "NIPMIN": "nilpotent_maximum", "HAMACHER": "einstein_sum"}


@pytest.mark.parametrize("and_line", sorted(set(DEMORGAN_ANDS) - {"HAMACHER"}))
def test_jfuzzylogic_demorgan_rules_take_the_rules_strategy(and_line):
    controller, report = compiled_and_verified(demorgan(and_line), samples=300)
    assert controller.or_op == DEMORGAN_ANDS[and_line]
    assert controller.strategy == "rules", controller.why
    assert report.mismatch_count == 0, report.mismatches
    assert report.errors[0].max_percent < 0.5, report.errors
