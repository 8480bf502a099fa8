"""A small blocking client for `bnet lsp` over a subprocess's pipes: JSON-RPC messages with
Content-Length framing, as an editor sends them.  The tests and benchmarks/lsp.py drive the
real server through it.
"""

from __future__ import annotations

import json
import queue
import subprocess
import threading
from collections.abc import Callable, Sequence
from typing import IO, Any

Message = dict[str, Any]


class ServerGone(Exception):
    """The server closed its output or did not answer in time."""


class PipeClient:
    def __init__(self, argv: Sequence[str], *, stderr: IO[bytes] | int | None = None) -> None:
        self.process = subprocess.Popen(
            list(argv), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr
        )
        self._next_id = 0
        self._incoming: queue.Queue[Message | None] = queue.Queue()
        self.notifications: list[Message] = []
        self._reader = threading.Thread(target=self._read_all, daemon=True)
        self._reader.start()

    # ------------------------------------------------------------------ sending

    def send(self, message: Message) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
        assert self.process.stdin is not None
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def notify(self, method: str, params: Any = None) -> None:
        self.send({"method": method, "params": params})

    def request(self, method: str, params: Any = None, *, timeout: float = 30.0) -> Message:
        """Send a request and return its whole response (with `result` or `error`)."""
        self._next_id += 1
        number = self._next_id
        self.send({"id": number, "method": method, "params": params})
        return self._wait(
            lambda message: message.get("id") == number and "method" not in message, timeout
        )

    def call(self, method: str, params: Any = None, *, timeout: float = 30.0) -> Any:
        """A request's result; a JSON-RPC error raises."""
        response = self.request(method, params, timeout=timeout)
        if "error" in response:
            raise RuntimeError(f"{method} failed: {response['error']}")
        return response.get("result")

    def wait_notification(
        self,
        method: str,
        wanted: Callable[[Any], bool] = lambda params: True,
        *,
        timeout: float = 30.0,
    ) -> Any:
        """The params of the next notification `method` that `wanted` accepts (earlier ones
        already received count too, and are consumed)."""
        for index, message in enumerate(self.notifications):
            if message.get("method") == method and wanted(message.get("params")):
                del self.notifications[index]
                return message.get("params")
        found = self._wait(
            lambda message: message.get("method") == method and wanted(message.get("params")),
            timeout,
        )
        return found.get("params")

    def _wait(self, matches: Callable[[Message], bool], timeout: float) -> Message:
        while True:
            try:
                message = self._incoming.get(timeout=timeout)
            except queue.Empty:
                raise ServerGone(f"no answer within {timeout} s") from None
            if message is None:
                raise ServerGone("the server closed its output")
            if matches(message):
                return message
            if "method" in message and "id" in message:
                # A request from the server (e.g. for configuration): answer it with nothing.
                self.send({"id": message["id"], "result": None})
            elif "method" in message:
                self.notifications.append(message)

    # ------------------------------------------------------------------ reading

    def _read_all(self) -> None:
        stream = self.process.stdout
        assert stream is not None
        try:
            while True:
                length = None
                while True:
                    header = stream.readline()
                    if not header:
                        return
                    header = header.strip()
                    if not header:
                        break
                    name, _, value = header.decode("ascii").partition(":")
                    if name.lower() == "content-length":
                        length = int(value)
                if length is None:
                    continue
                self._incoming.put(json.loads(stream.read(length)))
        finally:
            self._incoming.put(None)

    # ------------------------------------------------------------------ ending

    def close(self, *, timeout: float = 30.0) -> int:
        """shutdown, exit, and the server's exit code."""
        if self.process.poll() is None:
            try:
                self.request("shutdown", timeout=timeout)
                self.notify("exit")
            except (ServerGone, BrokenPipeError, OSError):
                pass
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.wait()
