"""YAML documents read as PyYAML's safe loader reads them, built straight from libyaml's
parse events.

`yaml.load(text, Loader=yaml.CSafeLoader)` parses in C but composes a node tree and
constructs every value from it in Python: about two thirds of the time a MoveIt scene or
request file takes (a MotionBenchMaker request and scene pair: 1.9 of a Panda request's
5-9 ms load stage). `safe_load` takes the same events and builds the values as they come
(one pass, no nodes), resolving plain scalars by PyYAML's own rules: its implicit resolvers
and constructors, with the decimal int and float forms (most scalars of these files) matched
first by the same patterns. What it does not build itself (explicit tags, merge keys, more
than one document, keys that cannot be hashed) it hands to PyYAML, so the result, or the
error, is PyYAML's in every case.
"""

from __future__ import annotations

import re

import yaml
from yaml import events
from yaml.nodes import ScalarNode

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_RESOLVER = yaml.resolver.Resolver()
_CONSTRUCTOR = yaml.constructor.SafeConstructor()
# first characters of plain scalars some implicit resolver may claim (any other is a str)
_RESOLVED_FIRST = frozenset(k for k in yaml.resolver.Resolver.yaml_implicit_resolvers if k)
# PyYAML's decimal int and its float forms with a digit (the float resolver comes first
# and claims none of these ints; `construct_yaml_int` and `_float` give what int() and
# float() of the digits give)
_INT = re.compile(r"[-+]?(?:0|[1-9][0-9_]*)")
_FLOAT = re.compile(r"(?:[-+]?[0-9][0-9_]*\.[0-9_]*|\.[0-9_]*[0-9][0-9_]*)(?:[eE][-+][0-9]+)?")
_SCALAR_TAGS = {f"tag:yaml.org,2002:{name}" for name in
                ("bool", "null", "int", "float", "timestamp", "str")}


class _Unsupported(Exception):
    """A feature safe_load leaves to PyYAML."""


_NO_KEY = object()          # a mapping's pending key before its key event


def safe_load(text: str):
    """yaml.load(text, Loader=yaml.CSafeLoader): the same value, or the same YAMLError."""
    try:
        return _build(text)
    except (_Unsupported, KeyError, TypeError):   # an undefined alias, an unhashable key
        return yaml.load(text, Loader=_LOADER)


def _build(text: str):
    resolved: dict[str, object] = {}
    anchors: dict[str, object] = {}
    stack: list[list] = []       # [container, its pending key (mappings) or _NO_KEY]
    root, documents = _NO_KEY, 0
    for event in yaml.parse(text, Loader=_LOADER):
        kind = event.__class__
        if kind is events.ScalarEvent:
            if event.tag is not None and event.tag != "!":      # "!": PyYAML resolves
                raise _Unsupported("tag")
            value = _plain(event.value, resolved) if event.implicit[0] else event.value
            _anchor(anchors, event.anchor, value)
        elif kind is events.MappingStartEvent or kind is events.SequenceStartEvent:
            if event.tag is not None and event.tag != "!":
                raise _Unsupported("tag")
            value = {} if kind is events.MappingStartEvent else []
            _anchor(anchors, event.anchor, value)
            stack.append([value, _NO_KEY])
            continue
        elif kind is events.MappingEndEvent or kind is events.SequenceEndEvent:
            value = stack.pop()[0]
        elif kind is events.AliasEvent:
            value = anchors[event.anchor]
        else:
            if kind is events.DocumentStartEvent:
                documents += 1
                if documents > 1:
                    raise _Unsupported("documents")
            continue
        if not stack:
            root = value
            continue
        top = stack[-1]
        container = top[0]
        if container.__class__ is list:
            container.append(value)
        elif top[1] is _NO_KEY:
            if value == "<<" and kind is events.ScalarEvent and event.implicit[0]:
                raise _Unsupported("merge key")
            top[1] = value
        else:
            container[top[1]] = value
            top[1] = _NO_KEY
    return None if root is _NO_KEY else root


def _anchor(anchors: dict, name: str | None, value) -> None:
    if name is not None:
        if name in anchors:
            raise _Unsupported("a duplicate anchor")
        anchors[name] = value


def _plain(value: str, resolved: dict):
    """A plain scalar's value by PyYAML's implicit resolvers (cached per document)."""
    if not value:
        return None
    if value[0] not in _RESOLVED_FIRST:
        return value
    if value in resolved:
        return resolved[value]
    if _INT.fullmatch(value):
        out = int(value.replace("_", ""))
    elif _FLOAT.fullmatch(value):
        out = float(value.replace("_", ""))
    else:
        tag = _RESOLVER.resolve(ScalarNode, value, (True, False))
        if tag not in _SCALAR_TAGS:
            raise _Unsupported(tag)
        out = _CONSTRUCTOR.yaml_constructors[tag](_CONSTRUCTOR, ScalarNode(tag, value))
    resolved[value] = out
    return out
