"""Ctrl-C and SIGTERM around a trial: the first interrupts it, none interrupts its clean-up."""

import os
import signal
import threading
import time

import pytest

from experiment_manager.graph.signals import SignalGuard


def _send(sig: int) -> None:
    """Signal this process; its handler runs in this (the main) thread before this returns."""
    os.kill(os.getpid(), sig)
    time.sleep(0.05)


def test_the_first_signal_interrupts_and_a_second_one_leaves_the_clean_up_alone():
    cleaned = []
    with pytest.raises(KeyboardInterrupt):
        with SignalGuard() as guard:
            try:
                _send(signal.SIGINT)
                raise AssertionError('not interrupted')
            finally:
                guard.clean_up()
                _send(signal.SIGINT)
                _send(signal.SIGTERM)
                cleaned.append(True)
    assert cleaned == [True]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _converts_exceptions() -> None:
    """What rclpy's executor does to a handler's KeyboardInterrupt raised inside its C++."""
    try:
        _send(signal.SIGTERM)
    except BaseException as exc:
        raise RuntimeError('Unable to convert call argument') from exc


@pytest.mark.parametrize('handler', ['default', 'program'])
def test_an_interruption_turned_into_another_error_is_given_back(handler):
    class Terminated(KeyboardInterrupt):
        pass

    def on_sigterm(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, on_sigterm if handler == 'program' else
                             signal.default_int_handler)
    try:
        with pytest.raises(Terminated if handler == 'program' else KeyboardInterrupt):
            with SignalGuard() as guard:
                try:
                    _converts_exceptions()
                except Exception:
                    guard.interruption_lost()
                    raise
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_an_error_without_a_signal_is_left_as_it_is():
    with pytest.raises(RuntimeError):
        with SignalGuard() as guard:
            try:
                raise RuntimeError('a real error')
            except Exception:
                guard.interruption_lost()
                raise


def test_a_signal_during_the_clean_up_of_a_finished_trial_waits_for_its_end():
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with SignalGuard() as guard:
            steps.append('trial')
            guard.clean_up()
            _send(signal.SIGINT)
            steps.append('clean-up')
    assert steps == ['trial', 'clean-up']


def test_the_handler_in_place_before_is_the_one_that_interrupts():
    class Terminated(Exception):
        pass

    def on_sigterm(signum, frame):
        raise Terminated(signum)

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        with pytest.raises(Terminated):
            with SignalGuard() as guard:
                try:
                    _send(signal.SIGTERM)
                finally:
                    guard.clean_up()
                    _send(signal.SIGTERM)
        assert signal.getsignal(signal.SIGTERM) is on_sigterm
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_an_ignored_signal_stays_ignored():
    previous = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        with SignalGuard():
            _send(signal.SIGTERM)
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_outside_the_main_thread_it_changes_nothing():
    errors = []

    def run() -> None:
        try:
            with SignalGuard() as guard:
                guard.clean_up()
        except Exception as exc:      # signal.signal off the main thread raises ValueError
            errors.append(exc)

    before = signal.getsignal(signal.SIGINT)
    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    assert not errors
    assert signal.getsignal(signal.SIGINT) is before
