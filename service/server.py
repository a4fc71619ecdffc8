"""The Zenoh planning service: a queryable on `zenplan/plan` answering with the pipeline.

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
from service.response import PlanResponse
from service.transport import PLAN_KEY, session_config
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
        self._queryable = self._session.declare_queryable(PLAN_KEY, self._queries.put)

    def _serve(self) -> None:
        while True:
            query = self._queries.get()
            if query is None:
                return
            with query:
                try:
                    payload = query.payload.to_bytes() if query.payload is not None else b""
                    response = pipeline.run(payload)
                except Exception as e:  # noqa: BLE001 - a query must always get an answer
                    log.exception("failed to run a query")
                    response = PlanResponse(status=Status.INTERNAL_ERROR, message=f"internal error: {e}")
                body = json.dumps(response.as_json()).encode()
                try:
                    query.reply(query.key_expr, body)
                except zenoh.ZError:
                    log.warning("could not reply to a query (client gone?)")
                log.info(json.dumps({"id": response.id, "status": response.status.value,
                                     "timings_ms": response.as_json()["timings_ms"]}))

    def close(self) -> None:
        """Stop accepting queries, finish the one in flight, close the session."""
        self._queryable.undeclare()
        self._queries.put(None)
        self._worker.join(timeout=60)
        self._session.close()

    def __enter__(self) -> PlanningServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
