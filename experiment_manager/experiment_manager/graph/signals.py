"""Ctrl-C and SIGTERM during a trial: the first one interrupts it, none interrupts its clean-up.

A second signal shortly after the first (an impatient Ctrl-C, a supervisor's SIGTERM after its
SIGINT) used to raise inside the clean-up and leave processes running and a bag unfinished.
While the guard is on, the first signal is handled as before (KeyboardInterrupt, or whatever
handler was in place); any later one is only noted. Once the clean-up has begun, a first signal
waits for its end and is then delivered.
"""

import os
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class SignalGuard:
    """A context manager; inert outside the main thread, where Python runs no handler."""

    def __init__(self) -> None:
        self._previous: dict = {}
        self._interrupted = False     # a signal was delivered as an interruption
        self._first: int | None = None    # that signal
        self._deferred: list[int] = []
        self._cleaning_up = False

    def __enter__(self) -> 'SignalGuard':
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                self._previous[sig] = signal.getsignal(sig)
                signal.signal(sig, self._on_signal)
        return self

    def clean_up(self) -> None:
        """From now on no signal interrupts: a first one is delivered when the guard ends."""
        self._cleaning_up = True

    def _on_signal(self, signum: int, frame) -> None:
        if self._interrupted or self._cleaning_up:
            self._deferred.append(signum)
            _say(f'experiment: {signal.Signals(signum).name} while stopping the trial; its '
                 'processes are still being stopped and its bag closed')
            return
        self._interrupted = True
        self._first = signum
        self._deliver(signum, frame)

    def interruption_lost(self) -> None:
        """Deliver the first signal again if its interruption got lost, else return.

        Python runs a handler wherever the main thread is, also inside a C extension's callback;
        rclpy's executor then turns the handler's KeyboardInterrupt into a RuntimeError of its
        own ("Unable to convert call argument"). Called where such an error is caught, this
        gives back the interruption it was, so the trial is cleaned up as interrupted.
        """
        if self._interrupted and self._first is not None:
            self._deliver(self._first, None)

    def _deliver(self, signum: int, frame) -> None:
        previous = self._previous.get(signum)
        if callable(previous):
            previous(signum, frame)        # KeyboardInterrupt, or the program's own handler
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt        # SIG_DFL: interrupted as on Ctrl-C, cleaned up

    def __exit__(self, exc_type, exc, tb) -> None:
        for sig, handler in self._previous.items():
            if handler is not None:      # None: set outside Python, nothing to put back
                signal.signal(sig, handler)
        if self._deferred and not self._interrupted and exc_type is None:
            self._interrupted = True
            self._deliver(self._deferred[0], None)


def _say(text: str) -> None:
    """Straight to stderr: a handler may run in the middle of a print to the same stream."""
    try:
        os.write(2, (text + '\n').encode())
    except OSError:
        pass
