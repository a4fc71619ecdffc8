"""The parts of an SRDF zenplan uses: disabled collision pairs, planning groups, group states."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from zenplan.errors import WorldFileError


@dataclass(frozen=True)
class Group:
    """A planning group as the SRDF writes it: chains, joints, links and subgroups."""

    name: str
    chains: tuple[tuple[str, str], ...] = ()
    joints: tuple[str, ...] = ()
    links: tuple[str, ...] = ()
    subgroups: tuple[str, ...] = ()


@dataclass(frozen=True)
class Srdf:
    disabled_pairs: frozenset[frozenset[str]] = frozenset()
    groups: dict[str, Group] = field(default_factory=dict)
    group_states: dict[tuple[str, str], dict[str, float]] = field(default_factory=dict)


def load_srdf(path: Path) -> Srdf:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise WorldFileError(f"{path}: cannot read SRDF: {e}") from None
    pairs = set()
    for d in root.iter("disable_collisions"):
        a, b = d.get("link1"), d.get("link2")
        if not a or not b:
            raise WorldFileError(f"{path}: disable_collisions needs link1 and link2")
        pairs.add(frozenset((a, b)))
    groups = {}
    for g in root.findall("group"):
        groups[g.get("name")] = Group(
            name=g.get("name"),
            chains=tuple((c.get("base_link"), c.get("tip_link")) for c in g.findall("chain")),
            joints=tuple(j.get("name") for j in g.findall("joint")),
            links=tuple(l.get("name") for l in g.findall("link")),
            subgroups=tuple(s.get("name") for s in g.findall("group")))
    states = {}
    for s in root.findall("group_state"):
        try:
            states[(s.get("group"), s.get("name"))] = {
                j.get("name"): float(j.get("value")) for j in s.findall("joint")}
        except (TypeError, ValueError):
            raise WorldFileError(f"{path}: group_state {s.get('name')} has a non-numeric value") from None
    return Srdf(disabled_pairs=frozenset(pairs), groups=groups, group_states=states)


def named_states(srdf: Srdf, group: str | None, joint_names) -> dict[str, np.ndarray]:
    """The SRDF's group states that can name a configuration of a robot planning
    `joint_names`: every state that sets each of those joints, of `group` when one is given
    (the planning group), of any group otherwise (a robot planning every actuated joint: the
    Panda's `default` of its group arm_and_hand). {name: (dof,) rad or m, in joint_names
    order, read-only}; a name two groups give is the first's."""
    named = {}
    for (of_group, name), joints in srdf.group_states.items():
        if (group is None or of_group == group) and set(joint_names) <= set(joints):
            if name not in named:
                q = np.array([joints[j] for j in joint_names], dtype=np.float64)
                q.setflags(write=False)
                named[name] = q
    return named
