"""Random rule bases as people write them, generated from a seed.

Not the paper's strong partitions: 2 to 5 inputs, 2 to 7 triangles or
trapezoids per variable that overlap, nest and touch freely, 3 to 30 rules,
and every inference setting the rules strategy takes: centroid, bisector and
the maxima with min or product implication and max, sum, bounded or
probabilistic sum aggregation, or singletons with a weighted average.
"""

from __future__ import annotations

import numpy as np

from fuzzyc import norms

AREA_DEFUZZIFIERS = ("centroid", "centroid", "bisector", "mean_of_maxima")
AGGREGATIONS = ("max", "max", "sum", "bounded_sum", "probabilistic_sum")


def _terms(rng: np.random.Generator, lo: float, hi: float, prefix: str, count: int) -> list[str]:
    width = hi - lo
    lines = []
    for k in range(count):
        centre = lo + width * (k + rng.uniform(-0.4, 0.4)) / max(1, count - 1)
        half = width * rng.uniform(0.08, 0.45)
        a, d = round(max(lo, centre - half), 2), round(min(hi, centre + half), 2)
        if d - a < 0.05 * width:
            a, d = round(max(lo, d - 0.1 * width), 2), round(min(hi, a + 0.1 * width), 2)
        if rng.random() < 0.4:
            top = rng.uniform(0.1, 0.8) * (d - a)
            b = round(a + rng.uniform(0, 1) * (d - a - top), 2)
            c = round(b + top, 2)
            lines.append(f"term {prefix}{k} = trapezoid({a}, {b}, {c}, {d})")
        else:
            b = round(rng.uniform(a + 0.1 * (d - a), d - 0.1 * (d - a)), 2)
            lines.append(f"term {prefix}{k} = triangle({a}, {b}, {d})")
    return lines


def random_base(seed: int, name: str | None = None, inputs: int | None = None, terms: int | None = None,
                rules: int | None = None, outputs: int | None = None, settings: str | None = None) -> str:
    """The text of one random rule base; the keywords fix what they name (terms:
    per variable; settings: the inference block's text)."""
    rng = np.random.default_rng(seed)
    n_in = inputs or int(rng.integers(2, 6))
    singletons = rng.random() < 0.2 and settings is None
    if settings is not None:
        settings = [settings]
    elif singletons:
        settings = [f"and = {rng.choice(['min', 'product'])}", f"aggregation = {rng.choice(['max', 'sum'])}",
                    "defuzzify = weighted_average"]
    else:
        settings = [f"and = {rng.choice(['min', 'product'])}", f"implication = {rng.choice(['min', 'product'])}",
                    f"aggregation = {rng.choice(AGGREGATIONS)}", f"defuzzify = {rng.choice(AREA_DEFUZZIFIERS)}"]
    lines = [f"rulebase {name or f'random{seed}'} {{", "    inference { " + "  ".join(settings) + " }"]
    input_terms = []
    for i in range(n_in):
        count = terms or int(rng.integers(2, 8))
        lines.append(f"    input x{i} -10 .. 10 {{")
        lines += [f"        {t}" for t in _terms(rng, -10, 10, f"A{i}_", count)]
        lines.append("    }")
        input_terms.append(count)
    n_out = outputs or int(rng.integers(1, 3))
    concluded = []
    for j in range(n_out):
        count = terms or int(rng.integers(2, 8))
        lines.append(f"    output y{j} 0 .. 100 {{")
        if singletons:
            lines += [f"        term B{j}_{k} = singleton({round(rng.uniform(0, 100), 1)})" for k in range(count)]
        else:
            lines += [f"        {t}" for t in _terms(rng, 0, 100, f"B{j}_", count)]
        lines.append("        default 50")
        lines.append("    }")
        concluded.append(count)
    seen = set()
    wanted = rules or int(rng.integers(3, 31))
    for _ in range(50 * wanted):  # (fewer where the inputs have fewer distinct conditions)
        if len(seen) == wanted:
            break
        tested = sorted(rng.choice(n_in, size=int(rng.integers(1, n_in + 1)), replace=False))
        condition = tuple((i, int(rng.integers(input_terms[i]))) for i in tested)
        if condition in seen:
            continue
        seen.add(condition)
        antecedent = " and ".join(f"x{i} is A{i}_{t}" for i, t in condition)
        consequent = ", ".join(f"y{j} is B{j}_{int(rng.integers(concluded[j]))}" for j in range(n_out))
        lines.append(f"    if {antecedent} then {consequent}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def random_full_base(seed: int, name: str | None = None) -> str:
    """A random Mamdani base over every inference setting the language has: any t-norm
    as AND and implication, any s-norm as OR, any aggregation, every area defuzzifier,
    and conditions written with 'or', 'not', hedges and rule weights.  The base itself is
    `random_base`'s (a seed of its own), so that its seeds stay what they were."""
    rng = np.random.default_rng(10_000 + seed)
    settings = (f"and = {rng.choice(sorted(norms.T_NORMS))}  or = {rng.choice(sorted(norms.S_NORMS))}  "
                f"implication = {rng.choice(sorted(norms.T_NORMS))}  "
                f"aggregation = {rng.choice(sorted(norms.AGGREGATIONS))}  "
                f"defuzzify = {rng.choice(FULL_DEFUZZIFIERS)}")
    lines = random_base(seed, name=name or f"full{seed}", settings=settings).splitlines()
    for k, line in enumerate(lines):
        if not line.lstrip().startswith("if "):
            continue
        condition, conclusion = line.split(" then ")
        if rng.random() < 0.4:
            condition = condition.replace(" and ", " or ")
        literals = condition.split(" is ")
        for j in range(1, len(literals)):  # each literal: maybe hedged, maybe negated
            draw = rng.random()
            if draw < 0.15:
                literals[j] = f"{rng.choice(CONDITION_HEDGES)} {literals[j]}"
            elif draw < 0.25:
                literals[j] = f"not {literals[j]}"
        if rng.random() < 0.2:
            conclusion += f" weight {round(float(rng.uniform(0.2, 1.0)), 2)}"
        lines[k] = " is ".join(literals) + " then " + conclusion
    return "\n".join(lines) + "\n"


FULL_DEFUZZIFIERS = ("centroid", "centroid", "bisector", "mean_of_maxima", "smallest_of_maxima",
                     "largest_of_maxima")
CONDITION_HEDGES = ("very", "somewhat", "extremely", "seldom")
