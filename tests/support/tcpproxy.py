"""A TCP proxy on loopback for network faults in tests: it forwards both ways, and can add
a delay to every chunk, or only to the answers (late replies, then :meth:`TcpProxy.drain`
until the held ones are through), stall (hold everything, connections open), or cut (close
every connection and refuse new ones until it is healed)."""

from __future__ import annotations

import asyncio
import contextlib
import threading
import time


class TcpProxy:
    """Forwards ``127.0.0.1:port`` to ``127.0.0.1:target_port`` on its own loop thread.

    Attributes
    ----------
    port : int
        Where clients connect.
    delay_s : float
        Added to every chunk in either direction (s).
    reply_delay_s : float
        Added to every chunk from the target back to a client (s): answers come late.
    connections : int
        Connections accepted so far.
    held : int
        Chunks being held by a delay now.
    """

    def __init__(self, target_port: int) -> None:
        self.target_port = target_port
        self.delay_s = 0.0
        self.reply_delay_s = 0.0
        self.connections = 0
        self.held = 0
        self._flowing = asyncio.Event()
        self._cut = False
        self._writers: set[asyncio.StreamWriter] = set()
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True)
        self._thread.start()
        self._server = self._call(self._start())
        self.port = self._server.sockets[0].getsockname()[1]

    def _call(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(10.0)

    async def _start(self) -> asyncio.Server:
        self._flowing.set()
        return await asyncio.start_server(self._serve, "127.0.0.1", 0)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        if self._cut:
            writer.close()
            return
        self.connections += 1
        try:
            up_r, up_w = await asyncio.open_connection("127.0.0.1", self.target_port)
        except OSError:
            writer.close()
            return
        self._writers |= {writer, up_w}
        await asyncio.gather(self._pipe(reader, up_w), self._pipe(up_r, writer, reply=True))

    async def _pipe(
        self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, reply: bool = False
    ) -> None:
        try:
            while data := await reader.read(65536):
                await self._flowing.wait()
                delay_s = self.delay_s + (self.reply_delay_s if reply else 0.0)
                if delay_s:
                    self.held += 1
                    try:
                        await asyncio.sleep(delay_s)
                    finally:
                        self.held -= 1
                writer.write(data)
                await writer.drain()
        except (OSError, asyncio.CancelledError):
            pass
        finally:
            self._writers.discard(writer)
            writer.close()

    def drain(self, timeout_s: float = 30.0) -> None:
        """Return once no chunk is held by a delay (the late answers are through).

        Raises
        ------
        TimeoutError
            If some still are after ``timeout_s``.
        """
        end = time.monotonic() + timeout_s
        while self.held:
            if time.monotonic() > end:
                raise TimeoutError(f"{self.held} chunks still held after {timeout_s} s")
            time.sleep(0.01)

    def stall(self) -> None:
        """Hold all traffic, connections open (a switch that stops forwarding)."""
        self._loop.call_soon_threadsafe(self._flowing.clear)

    def cut(self) -> None:
        """Close every connection and refuse new ones (a cable pulled)."""

        async def cut() -> None:
            self._cut = True
            for w in list(self._writers):
                w.close()

        self._call(cut())

    def heal(self) -> None:
        """Forward again, and take new connections."""

        async def heal() -> None:
            self._cut = False
            self._flowing.set()

        self._call(heal())

    def close(self) -> None:
        """Stop the proxy and its thread."""

        async def close() -> None:
            self._server.close()
            for w in list(self._writers):
                w.close()

        with contextlib.suppress(Exception):
            self._call(close())
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5.0)
