# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""SIGINT and SIGTERM as a request to stop, taken over as early as a command can.

A node's or ``sil``'s loop checks the request between two spins, so a signal never cuts a
callback (a bag write) in half, and rclpy's own handler, which shuts the context down under a
running executor, is not used. A command installs the request before its heavy imports
(``stop_early``), so that a signal during its first second is a stop too, not a traceback.
"""
from __future__ import annotations

import signal
import threading
from typing import Dict, Optional


class StopRequest:
    """SIGINT and SIGTERM ask the run to stop between two spins, not inside a callback.

    In a callback an exception could cut a bag write in half. A second signal interrupts at once.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.requested = False
        self.previous: Dict[int, object] = {}

    def install(self) -> None:
        """Take over the signals, if this is the main thread (only it may)."""
        if threading.current_thread() is threading.main_thread() and not self.previous:
            self.previous = {signum: signal.signal(signum, self._on_signal)
                             for signum in self.SIGNALS}

    def uninstall(self) -> None:
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        self.previous = {}

    def _on_signal(self, signum: int, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True


_early: Optional[StopRequest] = None


def stop_early() -> None:
    """Install the process's stop request now, before a command's imports."""
    global _early
    if _early is None:
        _early = StopRequest()
        _early.install()


def claim_stop_request() -> StopRequest:
    """The request ``stop_early`` installed (once), else a new one, installed."""
    global _early
    request, _early = _early or StopRequest(), None
    request.install()
    return request


def ignore_further_signals() -> None:
    """Let the clean-up finish (a recorder closing its bag) whatever signal comes now.

    A second signal during the spin raises KeyboardInterrupt, which may still be pending here;
    ``signal.signal`` raises it before it sets the new handler, hence the second try.
    """
    for signum in StopRequest.SIGNALS:
        try:
            signal.signal(signum, signal.SIG_IGN)
        except KeyboardInterrupt:
            signal.signal(signum, signal.SIG_IGN)
