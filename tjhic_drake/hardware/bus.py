"""The LCM bus the two loops speak on (docs/hardware.md, "The transport").

A control loop must see the *newest* status, and a driver the newest command. On a UDP
multicast URL, a DrakeLcm subscription keeps one message and drops the ones that come
after it until it is handled ("first one wins", lcm-proj/lcm#345): a loop that ran
late by two periods would then act on a status two periods old, and lose the newer
one. So on such a URL the loops subscribe with the ``lcm`` package itself (Drake's
transport, its Python binding) with a queue of QUEUE messages, handle everything that
has come, and keep the newest; Drake's publisher systems publish through a DrakeLcm on
the same URL. On ``memq://`` (one process: tests, dry runs) one DrakeLcm does both: it
delivers every message, in order.
"""

import select
import time
import typing

from pydrake.lcm import DrakeLcm

#: messages a subscription holds between two handlings (about 0.1 s at 1 kHz)
QUEUE = 100


class LcmBus:
    """One LCM URL: ``subscribe``, ``publish``, ``handle``; ``drake`` is a DrakeLcm on
    it for Drake's LcmPublisherSystem."""

    def __init__(self, url: str = ""):
        self.drake = DrakeLcm(url) if url else DrakeLcm()
        self.url = self.drake.get_lcm_url()
        self._memq = self.url.startswith("memq://")
        if not self._memq:
            import lcm

            self._lcm = lcm.LCM(self.url)

    def subscribe(self, channel: str, handler: typing.Callable[[bytes], None]) -> None:
        """``handler(data)`` for every message on ``channel``, in order."""
        if self._memq:
            self.drake.Subscribe(channel, handler)
        else:
            subscription = self._lcm.subscribe(channel, lambda _, data: handler(data))
            subscription.set_queue_capacity(QUEUE)

    def publish(self, channel: str, data: bytes) -> None:
        if self._memq:
            self.drake.Publish(channel, data)
        else:
            self._lcm.publish(channel, data)

    def handle(self, timeout: float = 0.0) -> int:
        """Handles every message that has come; if none has, waits up to ``timeout`` s
        for one (and whatever came with it). The number handled."""
        if self._memq:
            count = 0
            while self.drake.HandleSubscriptions(0):
                count += 1
            return count
        count = 0
        while self._lcm.handle_timeout(0):
            count += 1
        if count or timeout <= 0:
            return count
        end = time.perf_counter() + timeout
        fd = self._lcm.fileno()
        while not count:
            left = end - time.perf_counter()
            if left <= 0:
                return 0
            if select.select([fd], [], [], left)[0]:
                while self._lcm.handle_timeout(0):
                    count += 1
        return count
