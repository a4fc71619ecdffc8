"""The answers' JSON text (zenplan.jsonio, service.answer) against Python's json module."""

import json
import math

import numpy as np

from zenplan import jsonio
from zenplan.pipeline import run
from zenplan.service.answer import Answer


def test_an_answer_reads_back_as_pythons_json_writes_it():
    response = run({"world": "planar2r_wall", "start": "start", "goal": "goal", "planner": {"seed": 3}})
    assert response.ok
    text = response.to_json()
    expected = json.loads(json.dumps(response.to_dict()))
    assert json.loads(text) == expected          # every float the same double
    assert jsonio.loads(text) == expected
    assert len(expected["trajectory"]["t"]) > 100


def test_non_finite_floats_are_written_as_pythons_json_writes_them():
    value = {"a": float("nan"), "b": np.array([1.0, np.inf]), "c": [0.5, -math.inf]}
    text = jsonio.dumps(value)
    assert text == b'{"a": NaN, "b": [1.0, Infinity], "c": [0.5, -Infinity]}'
    back = jsonio.loads(text)
    assert math.isnan(back["a"]) and back["b"] == [1.0, math.inf] and back["c"] == [0.5, -math.inf]


def test_numpy_values_are_written_as_numbers():
    value = {"i": np.int64(3), "f": np.float64(0.25), "rows": np.arange(6.0).reshape(2, 3)[:, ::2]}
    assert jsonio.loads(jsonio.dumps(value)) == {"i": 3, "f": 0.25, "rows": [[0.0, 2.0], [3.0, 5.0]]}


def test_a_field_added_to_an_answer_replaces_its_own():
    answer = Answer.of({"id": "r", "status": "SUCCESS", "served_by": "elsewhere", "t": [0.0, 1.0]})
    assert answer["status"] == "SUCCESS" and answer["t"] == [0.0, 1.0] and len(answer) == 4
    assert json.loads(answer.with_field("served_by", "here")) == {
        "id": "r", "status": "SUCCESS", "served_by": "here", "t": [0.0, 1.0]}
    assert json.loads(Answer(b" {} ", {}).with_field("served_by", "here")) == {"served_by": "here"}


def test_integers_beyond_64_bits_are_written_as_pythons_json_writes_them():
    value = {"n": 10**30, "l": [10**400, 1.5]}
    assert jsonio.dumps(value) == json.dumps(value).encode()
    assert jsonio.loads(jsonio.dumps(value)) == value
