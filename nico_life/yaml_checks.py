"""Reading YAML node trees with line numbers: what the scenario, sweep and event parsers share.

Every problem is collected as ``file:line: field: message``, so a file's problems are reported
all at once.
"""

from __future__ import annotations

import difflib
from typing import Any

import yaml

__all__ = ["Checker", "describe", "foreign_tags", "is_null", "kind_of", "required_fields", "scalar"]


class Checker:
    """Collects ``file:line: field: message`` problems while reading a YAML node tree."""

    def __init__(self, source: str):
        self.source = source
        self.problems: list[str] = []

    def error(self, node, where: str, message: str) -> None:
        line = node.start_mark.line + 1 if node is not None else 1
        self.problems.append(f"{self.source}:{line}: {where}: {message}")

    def mapping(self, node, where: str, allowed: tuple[str, ...]) -> dict[str, tuple[Any, Any]]:
        """{key: (key node, value node)} of a YAML mapping, reporting unknown keys."""
        if not isinstance(node, yaml.MappingNode):
            self.error(node, where, f"expected a mapping, got {kind_of(node)}")
            return {}
        out = {}
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else None
            name = f"{where}.{key}" if where else str(key)
            if key not in allowed:
                hint = difflib.get_close_matches(str(key), allowed, n=1)
                self.error(k, name, "unknown key" + (f"; did you mean {hint[0]!r}?" if hint else
                                                      f"; known keys: {', '.join(allowed)}"))
            elif key in out:
                self.error(k, name, "given twice")
            else:
                out[key] = (k, v)
        return out

    def integer(self, node, where: str, *, minimum: int, allow_null: bool = False):
        if allow_null and is_null(node):
            return None
        value = scalar(node)
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(node, where, f"expected an integer{' or null' if allow_null else ''}, got "
                       f"{describe(node)}")
            return None
        if value < minimum:
            self.error(node, where, f"must be {'positive' if minimum == 1 else f'>= {minimum}'}, "
                       f"got {value}")
            return None
        return value

    def number(self, node, where: str, *, minimum: float | None = None, positive: bool = False):
        value = scalar(node)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value \
                or value in (float("inf"), float("-inf")):
            self.error(node, where, f"expected a finite number, got {describe(node)}")
            return None
        if positive and value <= 0:
            self.error(node, where, f"must be positive, got {value}")
            return None
        if minimum is not None and value < minimum:
            self.error(node, where, f"must be >= {minimum}, got {value}")
            return None
        return float(value)

    def choice(self, node, where: str, choices: tuple[str, ...]):
        value = scalar(node)
        if not isinstance(value, str) or value not in choices:
            hint = difflib.get_close_matches(str(value), choices, n=1)
            self.error(node, where, f"{describe(node)} is not one of {', '.join(choices)}"
                       + (f"; did you mean {hint[0]!r}?" if hint else ""))
            return None
        return value

    def boolean(self, node, where: str):
        value = scalar(node)
        if not isinstance(value, bool):
            self.error(node, where, f"expected true or false, got {describe(node)}")
            return None
        return value

    def text(self, node, where: str):
        value = scalar(node)
        if not isinstance(value, str) or not value.strip():
            self.error(node, where, f"expected a non-empty string, got {describe(node)}")
            return None
        return value


PLAIN_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "map", "seq")}


def foreign_tags(node):
    if node.tag not in PLAIN_TAGS:
        yield node
    children = node.value if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)) else []
    for child in children:
        for sub in (child if isinstance(child, tuple) else (child,)):
            yield from foreign_tags(sub)


def scalar(node):
    if not isinstance(node, yaml.ScalarNode):
        return node  # a mapping or sequence: the type checks report it
    return yaml.SafeLoader(" ").construct_object(node) if node is not None else None


def is_null(node) -> bool:
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def kind_of(node) -> str:
    return {yaml.MappingNode: "a mapping", yaml.SequenceNode: "a list"}.get(type(node), "a value")


def describe(node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return repr(scalar(node)) if not is_null(node) else "null"
    return kind_of(node)




def required_fields(ck: Checker, body, where: str, keys: tuple[str, ...]) -> dict[str, Any]:
    """{key: value node} of an event's mapping, each missing key reported as required."""
    found = ck.mapping(body, where, keys)
    for key in keys:
        if key not in found and isinstance(body, yaml.MappingNode):
            ck.error(body, f"{where}.{key}", "required")
    return {k: v for k, (_, v) in found.items()}
