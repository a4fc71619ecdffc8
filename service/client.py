"""Clients of a zenplan server over Zenoh.

`Client` keeps one session and answers with the same types as the in-process API
(`Client.plan` returns a `Response`, like `zenplan.plan`); `request` sends raw bytes and
returns the raw reply, for tools that forward answers as they are.
"""

from __future__ import annotations

import json
import time

from zenplan import jsonio
from zenplan.errors import ServiceError, Status
from zenplan.service.retry import Backoff
from zenplan.service.transport import DEFAULT_ENDPOINT, DEFAULT_PREFIX, PLAN_KEY, session_config

DISCOVERY_ATTEMPTS = 10


def request(payload: bytes, *, connect: list[str], timeout: float = 60.0,
            session=None, key: str = PLAN_KEY) -> bytes:
    """Query `key` (default `zenplan/plan`) with `payload` as is; return the server's JSON
    reply bytes. Raises ServiceError when no server answers.

    timeout: s to wait for the answer (planning included); session: an open
    `zenoh.Session` to use (else one is opened and closed for this query).
    """
    import zenoh

    own = session is None
    if own:
        session = zenoh.open(session_config(connect=connect))
    try:
        # a fresh session may not have learnt the server's queryable yet: retry briefly
        for _ in range(DISCOVERY_ATTEMPTS):
            replies = list(session.get(key, payload=payload, timeout=timeout))
            if replies:
                break
            time.sleep(0.1)
    finally:
        if own:
            session.close()
    if not replies:
        raise ServiceError(f"no zenplan server answered on {key} via {', '.join(connect)}")
    reply = replies[0]
    if reply.ok is not None:
        return reply.ok.payload.to_bytes()
    text = reply.err.payload.to_string()
    if text.strip().lower() == "timeout":
        raise ServiceError(f"no answer within {timeout} s")
    raise ServiceError(f"zenoh error reply: {text}")


class Client:
    """A zenplan service over Zenoh, through one session (close it, or use `with`).

        with zenplan.Client(connect="tcp/127.0.0.1:7447") as client:
            response = client.plan({"world": "planar2r_wall", "start": "start", "goal": "goal"})

    connect: endpoint or endpoints of a server or router; prefix: the server's key prefix;
    timeout: s to wait for one answer (planning included); backoff: how often and how long
    to wait before asking again while the server answers OVERLOADED. Raises ServiceError when
    no server answers; a server's error answers are responses with their status.
    """

    def __init__(self, connect: str | list[str] = DEFAULT_ENDPOINT, *,
                 prefix: str = DEFAULT_PREFIX, timeout: float = 60.0,
                 backoff: Backoff | None = None):
        import zenoh

        self.connect = [connect] if isinstance(connect, str) else list(connect)
        self.prefix, self.timeout = prefix, timeout
        self.backoff = backoff or Backoff()
        self.session = zenoh.open(session_config(connect=self.connect))

    def plan(self, request):
        """The pipeline's `Response` to a request (dict, JSON text or bytes)."""
        from zenplan.response import Response

        return Response.from_dict(self.ask("plan", request))

    def check(self, request) -> dict:
        """Whether a request's start and goal are valid, and why not (as `zenplan check`)."""
        return self.ask("check", request)

    def health(self) -> dict:
        """The server's status, id, versions, queue depth and workers."""
        return self.ask("health")

    def worlds(self) -> dict:
        """The worlds the server offers, with joint names, limits and configurations."""
        return self.ask("worlds")

    def ask(self, what: str, query=None) -> dict:
        """The JSON answer on `{prefix}/{what}` to `query` (dict, JSON text, bytes or none),
        asked again (backing off) while the server answers OVERLOADED."""
        payload = None if query is None else query if isinstance(query, bytes) else (
            query.encode() if isinstance(query, str) else json.dumps(query).encode())
        key = f"{self.prefix}/{what}"
        for failures in range(1, self.backoff.attempts + 1):
            body = request(payload, connect=self.connect, timeout=self.timeout,
                           session=self.session, key=key)
            try:
                answer = jsonio.loads(body)
            except ValueError:
                raise ServiceError(f"the reply on {key} is not JSON: {body[:200]!r}") from None
            if not isinstance(answer, dict) or answer.get("status") != Status.OVERLOADED.value:
                return answer
            time.sleep(self.backoff.delay(failures))
        return answer

    def close(self) -> None:
        self.session.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

