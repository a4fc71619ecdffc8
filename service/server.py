"""The Zenoh planning service.

Keys (prefix `zenplan` unless configured):
  {prefix}/plan, {prefix}/check          the pipeline / start-goal validity (any server)
  {prefix}/worker/{id}/plan, .../check   the same on one server (clients spreading a batch)
  {prefix}/health                        status, version, queue depth, workers (every server)
  {prefix}/worlds                        built-in and world-directory worlds: joints, limits
  liveliness {prefix}/workers/{id}       present while the server runs

The Zenoh callbacks never block on planning: they hand the payload bytes to a bounded pool of
worker processes (or, with workers = 0, one thread) and the answer is sent when it is done;
past the queue bound the reply is OVERLOADED at once.
"""

from __future__ import annotations

import json
import logging
import os
import queue
import secrets
import socket
import threading
import time
from pathlib import Path

import zenoh

from zenplan import jsonio
from zenplan.errors import STATUS_CODES, Status
from zenplan.policy import WORLD_DIRS_ENV
from zenplan.provenance import versions
from zenplan.service.answer import Answer
from zenplan.service.transport import DEFAULT_PREFIX, session_config
from zenplan.service.worker import settle, warm_worlds
from zenplan.worlds.builtin import builtin_worlds

log = logging.getLogger("zenplan.server")

OVERLOADED = Status.OVERLOADED.value


class InlinePool:
    """One worker thread in this process: the interface of service.pool.WorkerPool without
    processes (embedding, debugging, workers = 0)."""

    def __init__(self, max_queue: int = 64):
        self.max_queue = max_queue
        self.workers = 0
        self._queue: queue.Queue = queue.Queue()
        self._pending = 0
        self._running = 0
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._serve, name="zenplan-worker", daemon=True)
        self._thread.start()

    def submit(self, kind: str, payload: bytes, on_done) -> bool:
        with self._lock:
            if self._pending >= self.max_queue:
                return False
            self._pending += 1
        self._queue.put((kind, payload, on_done))
        return True

    def depth(self) -> int:
        return self._pending

    def running(self) -> int:
        return self._running

    def _serve(self) -> None:
        from zenplan.service.worker import answer

        while (item := self._queue.get()) is not None:
            kind, payload, on_done = item
            self._running = 1
            try:
                on_done(answer(kind, payload))
            finally:
                self._running = 0
                with self._lock:
                    self._pending -= 1

    def close(self, timeout: float = 60.0) -> None:
        self._queue.put(None)
        self._thread.join(timeout=timeout)


class PlanningServer:
    """Serve planning requests on a Zenoh session until `close()`.

    listen/connect: Zenoh endpoints, e.g. ["tcp/127.0.0.1:7447"]; workers: planning worker
    processes (None: one per core; 0: one thread in this process); max_queue: requests
    waiting or running beyond which new ones are OVERLOADED; world_dirs: directories whose
    files requests may name (besides the built-in worlds); zenoh_config: a Zenoh JSON5
    config file (TLS, access control) whose settings the endpoints are added to.
    """

    def __init__(self, *, listen: list[str] | None = None, connect: list[str] | None = None,
                 prefix: str = DEFAULT_PREFIX, workers: int | None = 0, max_queue: int = 64,
                 world_dirs: list[str] = (), zenoh_config: str | None = None):
        self.id = f"{socket.gethostname()}-{os.getpid()}-{secrets.token_hex(2)}"
        self.prefix = prefix
        self.started = time.time()
        self.served = 0
        self.world_dirs = [str(Path(d).resolve()) for d in world_dirs]
        os.environ[WORLD_DIRS_ENV] = os.pathsep.join(self.world_dirs)   # workers inherit it
        if workers == 0:
            self.pool = InlinePool(max_queue)
            warm_worlds(builtin_worlds())
            settle()
        else:
            from zenplan.service.pool import WorkerPool

            self.pool = WorkerPool(workers, max_queue=max_queue, warm=tuple(builtin_worlds()))
            self.pool.wait_ready()
        self._session = zenoh.open(session_config(listen=listen, connect=connect,
                                                  config_file=zenoh_config))
        own = f"{prefix}/worker/{self.id}"
        self._declared = [
            self._session.declare_queryable(f"{prefix}/plan", self._on("plan")),
            self._session.declare_queryable(f"{prefix}/check", self._on("check")),
            self._session.declare_queryable(f"{own}/plan", self._on("plan")),
            self._session.declare_queryable(f"{own}/check", self._on("check")),
            self._session.declare_queryable(f"{prefix}/health", self._health),
            self._session.declare_queryable(f"{prefix}/worlds", self._worlds),
            self._session.liveliness().declare_token(f"{prefix}/workers/{self.id}"),
        ]

    def _on(self, kind: str):
        def callback(query: zenoh.Query) -> None:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            t0 = time.perf_counter()

            def done(answer: Answer) -> None:
                self.served += 1
                self._send(query, answer.with_field("served_by", self.id) if kind == "plan"
                           else answer.text)
                summary = answer.summary
                log.info(json.dumps({"server": self.id, "key": kind, "id": summary.get("id"),
                                     "status": summary.get("status"), "stage": summary.get("stage"),
                                     "wall_ms": round((time.perf_counter() - t0) * 1e3, 1),
                                     "timings_ms": summary.get("timings_ms")}))

            if not self.pool.submit(kind, payload, done):
                self._reply(query, {"id": None, "status": OVERLOADED, "stage": "service",
                                    "error_code": int(STATUS_CODES[Status.OVERLOADED]),
                                    "served_by": self.id,
                                    "message": f"server {self.id} has {self.pool.depth()} requests "
                                               f"waiting or running (limit reached); retry later "
                                               f"or elsewhere"})
        return callback

    def _reply(self, query: zenoh.Query, answer: dict) -> None:
        self._send(query, jsonio.dumps(answer))

    def _send(self, query: zenoh.Query, text: bytes) -> None:
        with query:
            try:
                query.reply(query.key_expr, text)
            except zenoh.ZError:
                log.warning("could not reply to a query (client gone?)")

    def health(self) -> dict:
        return {"status": "ok", "server": self.id, "version": versions()["zenplan"],
                "versions": versions(), "queue_depth": self.pool.depth(),
                "running": self.pool.running(),
                "workers": self.pool.workers, "served": self.served,
                "worker_pids": self.pool.pids() if hasattr(self.pool, "pids") else [],
                "uptime_s": round(time.time() - self.started, 3), "world_dirs": self.world_dirs}

    def _health(self, query: zenoh.Query) -> None:
        self._reply(query, self.health())

    def _worlds(self, query: zenoh.Query) -> None:
        from zenplan.service.worlds_index import worlds_index

        self._reply(query, {"server": self.id, "worlds": worlds_index(self.world_dirs)})

    def close(self) -> None:
        """Stop accepting queries, answer what is in flight, close the session."""
        for item in self._declared:
            item.undeclare()
        self.pool.close()
        self._session.close()

    def __enter__(self) -> PlanningServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
