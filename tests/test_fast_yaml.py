"""worlds.fast_yaml.safe_load against PyYAML's own safe loader (CSafeLoader): the same value
(types included, aliases the same object) or the same error, on every kind of scalar, on
the features it leaves to PyYAML, and on the shared MotionBenchMaker files."""

import math
from pathlib import Path

import pytest
import yaml

from zenplan.worlds.fast_yaml import safe_load

LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MBM = Path(__file__).resolve().parents[2] / "shared" / "mbm"

SCALARS = [
    "0", "-0", "+0", "7", "-12", "+12", "1_000", "012", "0o17", "0x1F", "0b101", "1:30",
    "1.5", "-2.25", "+3.", "1.", ".5", "-.5", "+.5", "._", "1e5", "1.0e5", "1.0e+5", "2.5E-3",
    "1_0.5_0", ".inf", "-.Inf", "+.INF", ".nan", ".NaN", "yes", "No", "on", "OFF", "true",
    "False", "y", "n", "~", "null", "Null", "NULL", "", "2001-12-14", "2001-12-14t21:59:43.10-05:00",
    "panda_joint1", "-", "+", ".", "1.2.3", "0.1x", "= ", "'quoted 1'", '"2"', "!!str 3",
    "! 4", "|\n  5\n", ">\n  6\n", "1e", "-1_", "nan", "inf", "0.", "00", "-0.0",
]


def _same(a, b) -> bool:
    """Equal values of equal types, NaN equal to NaN, recursively."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def _outcome(load, text):
    try:
        return "value", load(text)
    except Exception as e:       # the error's type is part of the outcome
        return "error", type(e)


def _check(text: str) -> None:
    ours, theirs = _outcome(safe_load, text), _outcome(lambda t: yaml.load(t, Loader=LOADER), text)
    assert ours[0] == theirs[0], (text, ours, theirs)
    if ours[0] == "value":
        assert _same(ours[1], theirs[1]), (text, ours[1], theirs[1])
    else:
        assert ours[1] is theirs[1], (text, ours[1], theirs[1])


@pytest.mark.parametrize("scalar", SCALARS)
def test_every_kind_of_scalar_reads_as_pyyaml_reads_it(scalar):
    for text in (scalar, f"key: {scalar}", f"- {scalar}\n- [{scalar.strip()}]"):
        _check(text)


@pytest.mark.parametrize("text", [
    "",                                   # no document
    "a: 1\nb: [1, 2, {c: d}]\ne: {f: [], g: {}}\n",
    "a: &x [1, 2]\nb: *x\n",              # an alias: the same object
    "a: &x 1\nb: *x\n",
    "base: &b {x: 1}\nderived:\n  <<: *b\n  y: 2\n",   # a merge key
    "a: !!float 1\nb: !!str 2\n",         # explicit tags
    "--- 1\n--- 2\n",                     # two documents
    "a: *nowhere\n",                      # an undefined alias
    "a: &x 1\nb: &x 2\n",                 # a duplicate anchor
    "? [1, 2]\n: 3\n",                    # an unhashable key
    "a: [1, 2\n",                         # malformed
    "a: b: c\n",
    "a: 1\na: 2\n",                       # a duplicate key: the last wins
    "- - - 1\n  - 2\n- x\n",
    "x: =\n",
])
def test_documents_read_as_pyyaml_reads_them(text):
    _check(text)


def test_an_alias_is_the_anchored_object_itself():
    data = safe_load("a: &x [1, 2]\nb: *x\n")
    assert data["a"] is data["b"]


@pytest.mark.skipif(not MBM.is_dir(), reason=f"shared MotionBenchMaker data not found at {MBM}")
def test_the_shared_motionbenchmaker_files_read_as_pyyaml_reads_them():
    files = sorted((MBM / "problems").glob("*/*.yaml"))
    assert files
    for path in files:
        text = path.read_text()
        assert _same(safe_load(text), yaml.load(text, Loader=LOADER)), path
