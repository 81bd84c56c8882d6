"""Whole-array calls into the compiled core release the GIL: while one runs in a thread, Python
code in the main thread keeps running.

The main thread spins and notes when it sees the worker inside the call. If the call held the
GIL, the main thread could run only in the switch interval before the native call starts and
after it ends (set to 1 ms here), so it would see the call for at most ~2 ms whatever the call's
length. With the GIL released it sees it for the whole call. The control case, a pure-Python
sort that holds the GIL, shows the check can fail."""

from __future__ import annotations

import random
import sys
import threading
import time
from collections.abc import Callable, Iterator

import numpy as np
import pytest

import strapdown
from strapdown import compensation, earth, sensors

N = 400_000


def _navigate() -> Callable[[], object]:
    t_s = np.arange(N) * 1e-3
    w = np.tile([0.0, 9.82, 0.0], (N, 1))  # about hovering: the run stays near the surface
    omega = np.zeros((N, 3))
    return lambda: strapdown.navigate(t_s, omega, w, strapdown.NavigationConfig(decimation=1000))


def _recover() -> Callable[[], object]:
    t_s = np.arange(N) * 1e-3
    beta = 0.01 * np.sin(np.outer(t_s, [0.8, 1.0, 0.2]))
    phi = 0.01 * np.sin(np.outer(t_s, [2.0, 1.1, 0.6]))
    block = sensors.SensorBlock.paper()
    return lambda: compensation.recover(t_s, beta, phi, block, level="paper")


def _gravity() -> Callable[[], object]:
    r_p_m = np.tile([7.0e6, 1.0e5, 2.0e5], (10 * N, 1))
    return lambda: earth.gravity(r_p_m)


@pytest.fixture(autouse=True)
def short_switch_interval() -> Iterator[None]:
    previous = sys.getswitchinterval()
    sys.setswitchinterval(1e-3)
    yield
    sys.setswitchinterval(previous)


def seen_running(call: Callable[[], object]) -> tuple[float, float]:
    """(how long the main thread saw ``call`` running, how long it ran), seconds."""
    inside = threading.Event()
    done = threading.Event()
    failures: list[BaseException] = []
    duration = [0.0]

    def work() -> None:
        try:
            start = time.perf_counter()
            inside.set()
            call()
            duration[0] = time.perf_counter() - start
        except BaseException as error:  # re-raised in the main thread below
            failures.append(error)
        finally:
            done.set()

    first_seen = last_seen = None
    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        if inside.is_set():
            now = time.perf_counter()
            first_seen = now if first_seen is None else first_seen
            last_seen = now
    worker.join()
    if failures:
        raise failures[0]
    span = 0.0 if first_seen is None or last_seen is None else last_seen - first_seen
    return span, duration[0]


@pytest.mark.parametrize("make_call", [_navigate, _recover, _gravity], ids=lambda c: c.__name__)
def test_python_runs_while_the_core_computes(make_call: Callable[[], Callable[[], object]]) -> None:
    span, duration = seen_running(make_call())
    assert duration > 0.02, "the call is too short to tell"
    # Conversion before the call and wrapping after it hold the GIL for a small part of it.
    assert span > 0.5 * duration


def test_the_check_fails_for_a_call_that_holds_the_gil() -> None:
    data = [random.random() for _ in range(1_000_000)]
    span, duration = seen_running(lambda: sorted(data))
    assert duration > 0.02
    assert span < 0.5 * duration
