"""ASGI guard in front of the app: the bearer token on ``/api``, the request body limit and the
time a body may take to arrive.

Pure ASGI (no request object), so a refused request costs no parsing: a body is counted as it
arrives and refused with 413 the moment it passes the limit, whatever Content-Length claimed; a
body that stops arriving (a client that promised 500 bytes and sent 54) gets 408 after
``body_timeout_s`` instead of holding its connection open for ever.
"""

from __future__ import annotations

import asyncio
import hmac
import json
from typing import Any

__all__ = ["Guard"]


async def _send_json(send: Any, status: int, body: dict[str, Any], headers: list[tuple[bytes, bytes]] = ()) -> None:
    data = json.dumps(body).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(data)).encode()), *headers],
        }
    )
    await send({"type": "http.response.body", "body": data})


class Guard:
    """Refuse ``/api`` requests without ``Authorization: Bearer TOKEN`` (401) and large bodies (413)."""

    def __init__(self, app: Any, *, token: str | None, max_body_bytes: int, body_timeout_s: float = 60.0) -> None:
        self.app = app
        self.body_timeout_s = body_timeout_s
        self.expected = token.encode() if token else None
        self.max_body_bytes = max_body_bytes

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = dict(scope.get("headers") or [])
        if self.expected is not None and scope["path"].startswith("/api"):
            scheme, _, given = headers.get(b"authorization", b"").partition(b" ")
            # the scheme is case-insensitive (RFC 7235), the token is not
            if scheme.lower() != b"bearer" or not hmac.compare_digest(given.strip(b" "), self.expected):
                return await _send_json(
                    send, 401, {"detail": "missing or wrong bearer token"}, [(b"www-authenticate", b"Bearer")]
                )
        limit = self.max_body_bytes
        try:
            declared = int(headers.get(b"content-length", b"0") or 0)
        except ValueError:
            declared = 0
        if declared > limit:
            return await _send_json(send, 413, {"detail": f"request body over the limit of {limit} bytes"})
        received = 0
        started = refused = body_done = False
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.body_timeout_s  # for the whole body: a trickle is no way round it

        async def counted_receive() -> dict[str, Any]:
            nonlocal received, refused, body_done
            if refused:
                return {"type": "http.disconnect"}
            if body_done:  # after the body, receive() waits for the client to leave: no timeout
                return await receive()
            try:
                message = await asyncio.wait_for(receive(), max(0.0, deadline - loop.time()))
            except TimeoutError:
                refused = True
                if not started:
                    why = f"request body not received within {self.body_timeout_s:g} s"
                    await _send_json(send, 408, {"detail": why})
                return {"type": "http.disconnect"}
            if message["type"] == "http.request":
                body_done = not message.get("more_body", False)
                received += len(message.get("body", b""))
                if received > limit:
                    # answer 413 now; the app then sees a client that went away, and its reply is dropped
                    refused = True
                    if not started:
                        await _send_json(send, 413, {"detail": f"request body over the limit of {limit} bytes"})
                    return {"type": "http.disconnect"}
            return message

        async def watched_send(message: dict[str, Any]) -> None:
            nonlocal started
            if refused:
                return
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, counted_receive, watched_send)
        except Exception:
            if not refused:
                raise
