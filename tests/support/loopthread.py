"""An asyncio loop in a thread of its own, for servers and raw async clients in tests."""

from __future__ import annotations

import asyncio
import threading


class LoopThread:
    """An asyncio loop in a thread of its own, as the soft-PLC process owns one: servers
    (and raw async clients) run there while the test drives the bench's sync links."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()

    def run(self, coro, timeout: float = 30.0):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    def close(self) -> None:
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(5.0)
        self.loop.close()
