"""Model -> .fuzzy source text, so every checked model round-trips.

`fuzzyc show` prints this canonical form (partitions expanded into their
terms, every inference setting explicit); parsing it gives the same model
back, which the round-trip tests check.  Rules that are plain conjunctions
with weight 1 are written as a table, as a person would; others one by one.
"""

from __future__ import annotations

from . import model


def number(x: float) -> str:
    """Shortest text that parses back to the same float."""
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def _quote(text: str | None) -> str:
    return f' "{text}"' if text else ""


def variable(var: model.Variable, indent: str = "    ") -> list[str]:
    unit = f" {var.unit}" if var.unit else ""
    lines = [f"{indent}{var.kind} {var.name} {number(var.lo)} .. {number(var.hi)}{unit}{_quote(var.description)} {{"]
    group: list[model.Term] = []
    for t in var.terms + (None,):
        if t is not None and t.shape == "bspline" and (not group or group[0].params[2:] == t.params[2:]):
            group.append(t)
            continue
        if group:  # consecutive basis functions of one B-spline: its statement
            knots = ", ".join(number(k) for k in group[0].params[2:])
            names = " ".join(g.name for g in group)
            lines.append(f"{indent}    bspline order {number(group[0].params[0])} knots({knots}) {names}")
            group = [t] if t is not None and t.shape == "bspline" else []
            if group:
                continue
        if t is None:
            break
        params = ", ".join([f"{name} = {number(c)}" for name, c in t.coefficients] + [number(p) for p in t.params]
                           + [f'"{t.formula}"'] * (t.formula is not None))
        lines.append(f"{indent}    term {t.name}{_quote(t.description)} = {t.shape}({params})")
    for key, value in var.overrides:
        lines.append(f"{indent}    {key} = {value}")
    if var.default is not None:
        lines.append(f"{indent}    default {number(var.default)}")
    if var.step is not None:
        lines.append(f"{indent}    step {number(var.step)}")
    lines.append(f"{indent}}}")
    return lines


def _tabular(rules: tuple[model.Rule, ...]) -> bool:
    return bool(rules) and all(r.conditions is not None and r.weight == 1.0 and not r.then_hedges for r in rules)


def _table(rb: model.RuleBase, indent: str) -> list[str]:
    inputs = [v.name for v in rb.inputs if any(v.name in r.conditions for r in rb.rules)]
    outputs = [v.name for v in rb.outputs if any(v.name in r.consequents for r in rb.rules)]
    rows = [[r.conditions.get(n, "-") for n in inputs] + ["->"] + [r.consequents.get(n, "-") for n in outputs]
            for r in rb.rules]
    header = inputs + ["->"] + outputs
    width = [max(len(c) for c in column) for column in zip(header, *rows)]

    def line(cells):
        return (indent + "    " + " ".join(c.ljust(w) for c, w in zip(cells, width))).rstrip()

    lines = [f"{indent}table {{", line(header)]
    label = None
    for rule, row in zip(rb.rules, rows):
        if rule.description != label and rule.description is not None:
            lines.append(f'{indent}    "{rule.description}"')
        label = rule.description
        lines.append(line(row))
    lines.append(f"{indent}}}")
    return lines


def rulebase(rb: model.RuleBase) -> str:
    lines = [f"rulebase {rb.name}{_quote(rb.description)} {{", "    inference {"]
    lines += [f"        {k} = {v}" for k, v in rb.inference.as_dict().items()]
    lines.append("    }")
    for var in rb.variables:
        lines += variable(var)
    if _tabular(rb.rules):
        lines += _table(rb, "    ")
    else:
        for r in rb.rules:
            lines.append(f"    {_quote(r.description).strip() + ' ' if r.description else ''}{r.text}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def composition(value: model.Composition) -> str:
    if isinstance(value, model.Pass):
        return value.source.text
    if isinstance(value, model.Wheels):
        return (f"wheels({value.speed.text}, {value.steer.text}, base = {number(value.base)}, "
                f"lever = {number(value.lever)})")
    name = "blend" if isinstance(value, model.Blend) else "select"
    first = value.weight if isinstance(value, model.Blend) else value.condition
    return f"{name}({first.text}, {value.first.text}, {value.second.text})"


def controller(c: model.Controller) -> str:
    lines = [f"controller {c.name}{_quote(c.description)} {{"]
    lines += [f"    use {rb.name}" for rb in c.rulebases]
    used = {v.name for rb in c.rulebases for v in rb.inputs}
    for var in c.inputs:
        if var.name not in used:
            lines += variable(var)
    for b in c.bindings:
        lines.append(f"    output {', '.join(b.outputs)} = {composition(b.value)}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def program(prog: model.Program) -> str:
    """The file's rule bases and controllers (a controller's rule bases from
    imported files are named, not repeated: the imports stay as written)."""
    imports = "".join(f'import "{path}"\n' for path in prog.imports)
    blocks = [rulebase(rb) for rb in prog.rulebases] + [controller(c) for c in prog.controllers]
    return (imports + "\n" if imports else "") + "\n".join(blocks)
