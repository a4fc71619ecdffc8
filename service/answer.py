"""An answer on its way to a client: its JSON text, written once where it was made.

A worker encodes its answer (zenplan.jsonio) and the server sends those very bytes, with
`served_by` spliced in: neither the worker pool nor the server decodes and encodes a
trajectory again (with Python's json module that was 8-9 ms of a Panda answer's round
trip). What the server reads of an answer (id, status, stage, timings_ms, for its log)
travels beside the text as `summary`.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from zenplan import jsonio

# the fields of an answer the server reads without decoding its text
SUMMARY_FIELDS = ("id", "status", "stage", "timings_ms")


class Answer(Mapping):
    """An answer's JSON text (bytes, a JSON object) and its `summary`. Read as a mapping it
    is the whole answer, decoded on first use (tests and embedding callers)."""

    def __init__(self, text: bytes, summary: dict):
        self.text, self.summary = text, summary
        self._decoded: dict | None = None

    @classmethod
    def of(cls, answer: dict) -> Answer:
        """The Answer of a JSON-ready dict."""
        return cls(jsonio.dumps(answer), summary_of(answer))

    def with_field(self, key: str, value) -> bytes:
        """The text with `key: value` added at its end (JSON readers keep the last of a
        repeated key, so this value replaces one the answer may have)."""
        body = self.text.rstrip()[:-1].rstrip()            # without the closing brace
        field = jsonio.dumps({key: value})[1:]              # b'"key":value}'
        return body + (b"" if body.endswith(b"{") else b",") + field

    def _answer(self) -> dict:
        if self._decoded is None:
            self._decoded = jsonio.loads(self.text)
        return self._decoded

    def __getitem__(self, key: str):
        if key in self.summary:
            return self.summary[key]
        return self._answer()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._answer())

    def __len__(self) -> int:
        return len(self._answer())


def summary_of(answer: dict) -> dict:
    """The SUMMARY_FIELDS an answer has."""
    return {k: answer[k] for k in SUMMARY_FIELDS if k in answer}
