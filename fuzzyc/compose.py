"""Controller declarations -> model.Controller: which rule bases, which inputs, which outputs.

A controller's inputs are the inputs of the rule bases it uses (inputs of the
same name are one input, so they must agree on universe and step) and any it
declares itself; its outputs are defined one binding at a time from rule-base
outputs, its inputs and earlier outputs.  Like `check`, this collects every
problem as a diagnostic with a span.
"""

from __future__ import annotations

import numpy as np

from . import ast, model
from .check import plain_input
from .diagnostics import Diagnostics, did_you_mean

FUNCTIONS = {"blend": 3, "select": 3, "wheels": 2}


def check_controller(decl: ast.ControllerDecl, available: dict[str, model.RuleBase],
                     diagnostics: Diagnostics) -> model.Controller | None:
    return _ControllerChecker(decl, available, diagnostics).check()


class _ControllerChecker:
    def __init__(self, decl, available, diagnostics):
        self.decl = decl
        self.available = available
        self.diag = diagnostics
        self.errors_before = len(diagnostics.errors)
        self.aliases: dict[str, model.RuleBase] = {}
        self.variables: dict[str, model.Variable] = {}  # controller inputs and outputs so far

    def check(self) -> model.Controller | None:
        for use in self.decl.uses:
            self._use(use)
        inputs = self._inputs()
        outputs, bindings = [], []
        for binding in self.decl.bindings:
            made = self._binding(binding)
            if made is not None:
                bindings.append(made[0])
                outputs.extend(made[1])
        if not self.decl.uses:
            self.diag.error(f"controller '{self.decl.name.text}' uses no rule base", self.decl.name.span,
                            "add 'use RULEBASE' (rule bases of this file or of an imported one)")
        if not bindings and not len(self.diag.errors) > self.errors_before:
            self.diag.error(f"controller '{self.decl.name.text}' defines no output", self.decl.name.span)
        if len(self.diag.errors) > self.errors_before:
            return None
        return model.Controller(
            name=self.decl.name.text, rulebases=tuple(dict.fromkeys(self.aliases.values())),
            inputs=tuple(inputs), outputs=tuple(outputs), bindings=tuple(bindings),
            description=self.decl.description, line=self.decl.span.line,
        )

    def _use(self, use: ast.Use) -> None:
        rb = self.available.get(use.rulebase.text)
        if rb is None:
            self.diag.error(f"unknown rule base '{use.rulebase.text}'", use.rulebase.span,
                            did_you_mean(use.rulebase.text, self.available) or
                            "a controller uses rule bases of its file or of an imported file")
            return
        if rb in self.aliases.values():
            self.diag.error(f"rule base '{rb.name}' is used twice", use.rulebase.span)
            return
        alias = use.alias or use.rulebase
        if alias.text in self.aliases:
            self.diag.error(f"'{alias.text}' names two rule bases", alias.span)
            return
        self.aliases[alias.text] = rb

    def _inputs(self) -> list[model.Variable]:
        inputs: list[model.Variable] = []
        for rb in dict.fromkeys(self.aliases.values()):
            for var in rb.inputs:
                known = self.variables.get(var.name)
                if known is None:
                    self.variables[var.name] = var
                    inputs.append(var)
                elif (known.lo, known.hi, known.resolution) != (var.lo, var.hi, var.resolution):
                    self.diag.error(
                        f"input '{var.name}' of rule base '{rb.name}' differs from the input of that name "
                        f"in another used rule base ({var.lo:g} .. {var.hi:g} step {var.resolution:g} against "
                        f"{known.lo:g} .. {known.hi:g} step {known.resolution:g})", self.decl.name.span)
        for decl in self.decl.variables:
            if decl.kind != "input":
                self.diag.error("a controller's outputs are written 'output NAME = VALUE'", decl.name.span)
                continue
            if decl.name.text in self.variables:
                self.diag.error(f"input '{decl.name.text}' is already an input of a used rule base",
                                decl.name.span)
                continue
            var = plain_input(decl, self.diag)
            if var is not None:
                self.variables[var.name] = var
                inputs.append(var)
        return inputs

    # ------------------------------------------------------------ bindings

    def _source(self, ref: ast.Value) -> tuple[model.Source, model.Variable] | None:
        if isinstance(ref, ast.Call):
            self.diag.error("a function's arguments are names, not calls", ref.function.span)
            return None
        if ref.scope is None:
            var = self.variables.get(ref.name.text)
            if var is None:
                self.diag.error(f"unknown name '{ref.name.text}'", ref.name.span,
                                did_you_mean(ref.name.text, self.variables) or
                                "write RULEBASE.OUTPUT for a rule base's output")
                return None
            return model.Source(None, var.name), var
        rb = self.aliases.get(ref.scope.text)
        if rb is None:
            self.diag.error(f"'{ref.scope.text}' is not a rule base this controller uses", ref.scope.span,
                            did_you_mean(ref.scope.text, self.aliases))
            return None
        if not any(v.name == ref.name.text for v in rb.outputs):
            self.diag.error(f"rule base '{rb.name}' has no output '{ref.name.text}'", ref.name.span,
                            did_you_mean(ref.name.text, [v.name for v in rb.outputs]))
            return None
        return model.Source(rb.name, ref.name.text), rb.output(ref.name.text)

    def _binding(self, decl: ast.Binding):
        if decl.kind != "output":
            self.diag.error("only outputs are defined with '=': write 'output NAME = VALUE'", decl.span)
            return None
        for name in decl.names:
            if name.text in self.variables:
                self.diag.error(f"'{name.text}' is already defined in this controller", name.span)
                return None
        value = decl.value
        if isinstance(value, ast.Ref):
            found = self._source(value)
            if found is None or not self._count(decl, 1):
                return None
            source, var = found
            return self._bound(decl, model.Pass(source), [var])
        function = value.function.text
        if function not in FUNCTIONS:
            self.diag.error(f"unknown function '{function}'", value.function.span,
                            did_you_mean(function, FUNCTIONS) or f"the functions are {', '.join(FUNCTIONS)}")
            return None
        if len(value.arguments) != FUNCTIONS[function]:
            self.diag.error(f"{function} takes {FUNCTIONS[function]} arguments, not {len(value.arguments)}",
                            value.function.span)
            return None
        found = [self._source(a) for a in value.arguments]
        if any(f is None for f in found):
            return None
        sources = [f[0] for f in found]
        variables = [f[1] for f in found]
        options = {name.text: number for name, number in value.options}
        if function == "wheels":
            return self._wheels(decl, value, sources, variables, options)
        if options:
            self.diag.error(f"{function} takes no options", value.options[0][0].span)
            return None
        if not self._count(decl, 1):
            return None
        first, second = variables[1], variables[2]
        if (first.lo, first.hi, first.resolution) != (second.lo, second.hi, second.resolution):
            self.diag.error(
                f"{function} needs two values of the same universe and step: {sources[1].text} is "
                f"{first.lo:g} .. {first.hi:g} step {first.resolution:g}, {sources[2].text} is "
                f"{second.lo:g} .. {second.hi:g} step {second.resolution:g}", value.function.span)
            return None
        kind = model.Blend if function == "blend" else model.Select
        return self._bound(decl, kind(*sources), [first])

    def _wheels(self, decl, value, sources, variables, options):
        if not self._count(decl, 2):
            return None
        for name, number in value.options:
            if name.text not in ("base", "lever"):
                self.diag.error(f"wheels has no option '{name.text}'", name.span,
                                did_you_mean(name.text, ["base", "lever"]) or "its options are base and lever")
                return None
            if number.value <= 0:
                self.diag.error(f"{name.text} must be positive (mm)", number.span)
                return None
        missing = [o for o in ("base", "lever") if o not in options]
        if missing:
            self.diag.error(f"wheels needs {' and '.join(o + ' = MM' for o in missing)}", value.function.span)
            return None
        wheels = model.Wheels(sources[0], sources[1], options["base"].value, options["lever"].value)
        speed, steer = variables
        grid_speed, grid_steer = np.meshgrid(np.linspace(speed.lo, speed.hi, 65), np.linspace(steer.lo, steer.hi, 721))
        left, right = wheels.left_right(grid_speed, grid_steer)
        step = speed.resolution
        lo = np.floor(min(left.min(), right.min()) / step) * step
        hi = np.ceil(max(left.max(), right.max()) / step) * step
        if lo == hi:
            hi = lo + step
        made = [model.Variable(name=n.text, kind="output", lo=float(lo), hi=float(hi), terms=(), unit=speed.unit,
                               description=f"{'left' if i == 0 else 'right'} wheel speed", step=step,
                               line=n.span.line)
                for i, n in enumerate(decl.names)]
        return self._bound(decl, wheels, made, rename=False)

    def _count(self, decl: ast.Binding, wanted: int) -> bool:
        if len(decl.names) != wanted:
            self.diag.error(f"this value defines {wanted} output{'s' * (wanted != 1)}, not {len(decl.names)}",
                            decl.names[0].span)
            return False
        return True

    def _bound(self, decl, value, variables, rename=True):
        from dataclasses import replace

        outputs = []
        for name, var in zip(decl.names, variables):
            out = replace(var, name=name.text, kind="output", line=name.span.line) if rename else var
            self.variables[out.name] = out
            outputs.append(out)
        return model.Binding(tuple(n.text for n in decl.names), value, decl.span.line), outputs
