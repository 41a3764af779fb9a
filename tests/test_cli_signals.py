"""The CLI's stop on SIGTERM/SIGHUP is never lost where Python cannot raise it."""

import signal
import time
import types

import pytest

from hshc import cli


@pytest.fixture
def usr1():
    """SIGUSR1 recorded instead of stopping; the CLI's stop state restored after."""
    got: list[int] = []
    old = signal.signal(signal.SIGUSR1, lambda s, _f: got.append(s))
    saved = dict(cli._STOP)
    yield got
    signal.signal(signal.SIGUSR1, old)
    cli._STOP.update(saved)


def _wait(got: list[int]) -> None:
    deadline = time.monotonic() + 5
    while not got and time.monotonic() < deadline:
        time.sleep(0.01)


def test_a_stop_swallowed_by_a_c_callback_is_sent_again(usr1):
    cli._STOP.update(signal=signal.SIGUSR1, retry=False, in_hook=False)
    info = types.SimpleNamespace(exc_value=SystemExit(128 + signal.SIGUSR1))
    cli._unraisable(lambda _i: pytest.fail("a stop must not reach the default hook"), info)
    assert cli._STOP["in_hook"] is False and cli._STOP["retry"] is True
    _wait(usr1)
    assert usr1 == [signal.SIGUSR1]


def test_a_signal_inside_the_hook_is_delivered_after_it(usr1):
    cli._STOP.update(signal=0, retry=False, in_hook=True)
    cli._exit_on_signal(signal.SIGUSR1, None)  # would be lost if it raised here
    cli._STOP["in_hook"] = False
    _wait(usr1)
    assert usr1 == [signal.SIGUSR1]


def test_other_unraisable_errors_reach_the_default_hook():
    seen = []
    cli._unraisable(seen.append, types.SimpleNamespace(exc_value=ValueError("x")))
    assert len(seen) == 1
