"""Declarative schemas of the scene files and command-line options (standard library only).

A `Schema` lists, per table, every key with its type, allowed range or choices, unit and
default (`Key`), plus the rules that tie keys together (`Cross`).  `Schema.resolve` checks a
parsed scene — unknown tables and keys, missing required tables, types, ranges, cross rules —
and returns the tables with their defaults filled in; the first violation raises one
`ParameterError` line that names the file, the table and key (or the command-line flag that
set it), the value and what is allowed.  Nothing is written before a scene is resolved.

    Key("number", 4.0, gt(0), "mm")           a float or int (never a bool) > 0, in mm
    Key("integer", 170, ge(1))                an int >= 1
    Key("string", "smooth", choices=("smooth", "rough"))
    Key("numbers", [0.0, 70.0], length=2, unit="mm")
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ParameterError, did_you_mean

REQUIRED = object()          # default of a key that has none: the scene must give it
OPTIONAL = object()          # default of a key that may be left out (and is then not filled in)


@dataclass(frozen=True)
class Rule:
    """A predicate on one value and its description for the error message."""

    test: object
    text: str

    def __call__(self, value):
        try:
            return bool(self.test(value))
        except (TypeError, ValueError):
            return False


def gt(x):
    return Rule(lambda v: v > x, f"> {x:g}")


def ge(x):
    return Rule(lambda v: v >= x, f">= {x:g}")


def lt(x):
    return Rule(lambda v: v < x, f"< {x:g}")


def between(lo, hi, closed=(False, False)):
    """lo < v < hi (or <= at the ends marked closed)."""
    lo_ok = (lambda v: v >= lo) if closed[0] else (lambda v: v > lo)
    hi_ok = (lambda v: v <= hi) if closed[1] else (lambda v: v < hi)
    text = f"in {'[' if closed[0] else '('}{lo:g}, {hi:g}{']' if closed[1] else ')'}"
    return Rule(lambda v: lo_ok(v) and hi_ok(v), text)


def is_number(v):
    """A finite int or float, not a bool."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


_TYPES = {
    "number": (is_number, "a finite number"),
    "integer": (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    "string": (lambda v: isinstance(v, str), "a string"),
    "bool": (lambda v: isinstance(v, bool), "true or false"),
    "table": (lambda v: isinstance(v, dict), "a table { key = value, ... }"),
    "numbers": (lambda v: isinstance(v, list) and all(is_number(x) for x in v),
                "a list of finite numbers"),
}


@dataclass(frozen=True)
class Key:
    """One key of a table: type (see `_TYPES`), default (or `REQUIRED`), range `rule` (applied to
    each element of a "numbers" list), `choices`, `unit`, list `length`."""

    type: str
    default: object = REQUIRED
    rule: Rule | None = None
    unit: str = ""
    choices: tuple = ()
    length: int | None = None

    def allowed(self):
        """What the key accepts, in words."""
        if self.choices:
            text = "one of " + ", ".join(map(repr, self.choices))
        else:
            text = _TYPES[self.type][1]
            if self.length is not None:
                text = f"a list of {self.length} finite numbers"
            if self.rule is not None:
                text += (", each " if self.type == "numbers" else " ") + self.rule.text
        return text + (f" ({self.unit})" if self.unit else "")

    def accepts(self, value):
        ok_type = _TYPES[self.type][0](value)
        if not ok_type or (self.choices and value not in self.choices):
            return False
        if self.length is not None and len(value) != self.length:
            return False
        if self.rule is None:
            return True
        return all(map(self.rule, value)) if self.type == "numbers" else self.rule(value)


@dataclass(frozen=True)
class Cross:
    """A rule over several keys of the resolved tables: `test(tables)` must hold, else the
    error names `table.key` (the value it refuses) and `allowed(tables)`."""

    table: str
    key: str
    test: object
    allowed: object


@dataclass(frozen=True)
class Schema:
    """The tables of one scene kind: {table: {key: Key}}, cross rules and required tables;
    `arrays`: arrays of tables ([[name]], {name: {key: Key}}), `top`: top-level keys."""

    kind: str
    tables: dict
    cross: tuple = ()
    required: tuple = ("material",)
    free_tables: tuple = ("material",)      # checked elsewhere (`config.material`)
    arrays: dict = field(default_factory=dict)
    top: dict = field(default_factory=dict)

    def resolve(self, scene, source, overrides=None):
        """Check `scene` (parsed TOML) and return {table: {key: value}} with defaults.
        `source`: the file's name for messages; `overrides`: {(table, key): (flag, value)}
        from the command line, applied before the checks and named by their flag."""
        overrides = overrides or {}
        known = set(self.tables) | set(self.free_tables) | set(self.arrays)
        for name, value in scene.items():
            if name in self.top:
                self._value(self.top[name], value, f"{source}: {name}")
            elif name not in known:
                what = f"table [{name}]" if isinstance(value, (dict, list)) else f"key {name}"
                raise ParameterError(f"{source}: {what} is not known; expected one of "
                                     f"{sorted(known | set(self.top))} (a {self.kind} scene)"
                                     f"{did_you_mean(name, known | set(self.top))}")
        for name in self.required:
            if not isinstance(scene.get(name), dict):
                what = "is missing" if name not in scene else f"= {scene[name]!r} is not a table"
                raise ParameterError(f"{source}: [{name}] {what}; expected a [{name}] table "
                                     f"(a {self.kind} scene needs one)")
        out = {name: self._table(scene.get(name, {}), name, self.tables[name], source, overrides)
               for name in self.tables}
        for name, keys in self.arrays.items():
            items = scene.get(name, [])
            if not (isinstance(items, list) and all(isinstance(x, dict) for x in items)):
                raise ParameterError(f"{source}: {name} = {items!r} is not allowed; expected "
                                     f"[[{name}]] tables")
            out[name] = [self._table(x, f"[[{name}]] #{i + 1}", keys, source, {})
                         for i, x in enumerate(items)]
        out.update({k: scene.get(k, spec.default) for k, spec in self.top.items()
                    if spec.default is not OPTIONAL})
        for rule in self.cross:
            if not rule.test(out):
                flag = overrides.get((rule.table, rule.key), (None,))[0]
                raise ParameterError(f"{where(source, rule.table, rule.key, flag)} = "
                                     f"{out[rule.table][rule.key]!r} is not allowed; expected "
                                     f"{rule.allowed(out)}")
        return out

    def defaults(self, name):
        """{key: default} of table `name` (keys without a default left out)."""
        return {k: spec.default for k, spec in self.tables[name].items()
                if spec.default is not REQUIRED}

    def _table(self, given, name, keys, source, overrides):
        """{key: value} of one table `given` against `keys`, defaults filled in."""
        label = name if name.startswith("[") else f"[{name}]"
        if not isinstance(given, dict):
            raise ParameterError(f"{source}: {label} = {given!r} is not a table; expected a "
                                 f"{label} table")
        unknown = sorted(set(given) - set(keys))
        if unknown:
            raise ParameterError(f"{source}: {label} keys {unknown} are not known; expected a "
                                 f"subset of {sorted(keys)}{did_you_mean(unknown, keys)}")
        table = {}
        for key, spec in keys.items():
            flag, value = overrides.get((name, key), (None, given.get(key, spec.default)))
            if value is OPTIONAL:
                continue
            if value is REQUIRED:
                raise ParameterError(f"{source}: {label} {key} is missing; expected "
                                     f"{spec.allowed()}")
            table[key] = self._value(spec, value, flag or f"{source}: {label} {key}")
        return table

    @staticmethod
    def _value(spec, value, name):
        if not spec.accepts(value):
            raise ParameterError(f"{name} = {value!r} is not allowed; expected {spec.allowed()}")
        return value


def where(source, table, key, flag=None):
    """How a message names a value: its command-line flag, else file, table and key."""
    return flag if flag else f"{source}: [{table}] {key}"


def check_option(flag, value, spec):
    """Refuse a command-line option's `value` (None: not given) outside `spec` (a `Key`)."""
    if value is not None and not spec.accepts(value):
        raise ParameterError(f"{flag} = {value!r} is not allowed; expected {spec.allowed()}")
    return value
