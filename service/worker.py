"""What a planning worker answers for one query's bytes: JSON-ready, never raises."""

from __future__ import annotations

import logging

log = logging.getLogger("zenplan.worker")


def answer(kind: str, payload: bytes) -> dict:
    """The pipeline's answer (kind "plan") or the start/goal check (kind "check")."""
    from service import pipeline
    from service.check import check
    from service.request import request_id_of

    try:
        return pipeline.run(payload).as_json() if kind == "plan" else check(payload)
    except Exception as e:  # noqa: BLE001 - run() and check() answer errors themselves; belt and braces
        log.exception("failed to answer a query")
        return {"id": request_id_of(payload), "status": "INTERNAL_ERROR", "stage": "service",
                "message": f"internal error: {type(e).__name__}: {e}"}
