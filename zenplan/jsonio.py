"""JSON text of answers and requests, encoded and decoded in C (orjson).

A Panda answer is about 120 kB of JSON, nearly all of it the trajectory's floats: Python's
json module takes 6 ms to write one and 2.5 ms to read it (each float through repr), orjson
a tenth of that, numpy arrays included as they are (no lists first). The text means the
same either way; what differs is only spacing and how a float is spelt (1e-05 or 1e-5).

Non-finite floats are the exception: Python's json writes NaN and Infinity (not JSON, but
what zenplan has always sent and Python's json reads), orjson writes null. `dumps` keeps
the former: an object holding a non-finite float, or anything orjson cannot write, goes
through Python's json. `loads` reads either (orjson first; Python's json for the text it
refuses, such as NaN).
"""

from __future__ import annotations

import json
import math

import numpy as np
import orjson

_OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS


def dumps(obj) -> bytes:
    """UTF-8 JSON text of obj: dicts, lists, tuples, str, numbers, bools, None, numpy
    arrays and scalars."""
    if _finite(obj):
        try:
            return orjson.dumps(obj, option=_OPTIONS)
        except (orjson.JSONEncodeError, TypeError):
            pass
    return json.dumps(obj, default=_plain).encode()


def loads(text: bytes | str):
    """The object of JSON text (bytes or str); raises ValueError when it is not JSON."""
    try:
        return orjson.loads(text)
    except orjson.JSONDecodeError:
        return json.loads(text)     # NaN and Infinity, which orjson refuses; else its ValueError


def _finite(obj) -> bool:
    """Whether no float inside obj is NaN or infinite."""
    if isinstance(obj, (float, np.floating)):
        return math.isfinite(obj)
    if isinstance(obj, int):
        return True
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        try:
            return all(map(math.isfinite, obj))      # numbers only: one loop in C
        except (TypeError, OverflowError):          # lists, dicts, str, None, huge ints
            return all(_finite(v) for v in obj)
    if isinstance(obj, np.ndarray) and obj.dtype.kind in "fc":
        return bool(np.isfinite(obj).all())
    return True


def _plain(obj):
    """What Python's json writes for the numpy values orjson would have."""
    if isinstance(obj, (np.ndarray, np.generic)):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")
