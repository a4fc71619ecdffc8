"""The Zenoh planning service: queryables on `zenplan/plan` (the pipeline) and `zenplan/check`
(start/goal validity).

The Zenoh callback only enqueues the query; a worker thread runs the pipeline
and replies, so the callback never blocks on planning.
"""

from __future__ import annotations

import json
import logging
import queue
import threading

import zenoh

from service import pipeline
from service.check import check
from service.response import PlanResponse
from service.transport import CHECK_KEY, PLAN_KEY, session_config
from worlds.errors import Status

log = logging.getLogger("zenplan.server")


class PlanningServer:
    """Serve planning requests on a Zenoh session until `close()`.

    listen/connect: Zenoh endpoints, e.g. ["tcp/127.0.0.1:7447"].
    """

    def __init__(self, *, listen: list[str] | None = None, connect: list[str] | None = None):
        self._session = zenoh.open(session_config(listen=listen, connect=connect))
        self._queries: queue.Queue = queue.Queue()
        self._worker = threading.Thread(target=self._serve, name="zenplan-worker", daemon=True)
        self._worker.start()
        self._queryables = [
            self._session.declare_queryable(PLAN_KEY, lambda q: self._queries.put(("plan", q))),
            self._session.declare_queryable(CHECK_KEY, lambda q: self._queries.put(("check", q))),
        ]

    def _serve(self) -> None:
        while True:
            item = self._queries.get()
            if item is None:
                return
            kind, query = item
            with query:
                try:
                    payload = query.payload.to_bytes() if query.payload is not None else b""
                    answer = pipeline.run(payload).as_json() if kind == "plan" else check(payload)
                except Exception as e:  # noqa: BLE001 - a query must always get an answer
                    log.exception("failed to run a query")
                    answer = PlanResponse(status=Status.INTERNAL_ERROR,
                                          message=f"internal error: {e}").as_json()
                try:
                    query.reply(query.key_expr, json.dumps(answer).encode())
                except zenoh.ZError:
                    log.warning("could not reply to a query (client gone?)")
                log.info(json.dumps({"key": kind, "id": answer.get("id"), "status": answer["status"],
                                     "timings_ms": answer.get("timings_ms")}))

    def close(self) -> None:
        """Stop accepting queries, finish the one in flight, close the session."""
        for queryable in self._queryables:
            queryable.undeclare()
        self._queries.put(None)
        self._worker.join(timeout=60)
        self._session.close()

    def __enter__(self) -> PlanningServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
