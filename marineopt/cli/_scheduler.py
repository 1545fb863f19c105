"""The ``--scheduler`` and ``--frames`` options of the long commands (render, sweep, validate).

Parsing only; where work runs is :mod:`marineopt.distributed`, the frames are
:mod:`marineopt.render.sequence`.
"""

from __future__ import annotations

import contextlib
from typing import Iterator

import click

from marineopt.cli._common import OneLineError


class SchedulerAddress(click.ParamType):
    """``local`` or ``tcp://HOST:PORT`` (:func:`marineopt.distributed.check_scheduler`)."""

    name = "scheduler"

    def convert(self, value, param, ctx):
        from marineopt.distributed import check_scheduler

        try:
            return check_scheduler(value)
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


class FrameSpec(click.ParamType):
    """``START:STOP:STEP`` in seconds of scene time, both ends included -> the frame times.

    Each part is a number or a fraction (``0:10:1/24`` is 241 frames, 24 per second).
    """

    name = "start:stop:step"

    def convert(self, value, param, ctx):
        import numpy as np

        from marineopt.render.sequence import frame_times

        if isinstance(value, np.ndarray):
            return value
        text = str(value).strip()
        parts = text.split(":")
        try:
            start, stop, step = (_seconds(p) for p in parts)
        except (ValueError, ZeroDivisionError):
            self.fail(f"{text!r}: not START:STOP:STEP in seconds, such as 0:10:0.5", param, ctx)
        if not 0.0 <= start <= _TIME_MAX_S or not 0.0 <= stop <= _TIME_MAX_S:
            self.fail(f"{text!r}: START and STOP must be in [0, {_TIME_MAX_S:g}] s (the scene's "
                      "surface.time_s range), such as 0:10:0.5", param, ctx)
        try:
            return frame_times(start, stop, step)
        except ValueError as exc:
            why = str(exc).split(": ", 1)[-1]
            self.fail(f"{text!r}: {why}" + ("" if "e.g." in why else "; such as 0:10:0.5"),
                      param, ctx)


def _seconds(text: str) -> float:
    """A number, or a fraction ``a/b`` (a step of ``1/24`` s: 24 frames per second)."""
    num, _, den = text.partition("/")
    return float(num) / float(den) if den else float(num)


#: Latest frame time [s] (the scene's surface.time_s range).
_TIME_MAX_S = 1e6


def scheduler_option(func):
    """``--scheduler local|tcp://HOST:PORT`` (default local)."""
    return click.option(
        "--scheduler", type=SchedulerAddress(), default="local", show_default=True,
        help="Where the work runs: local (this machine's cores, no Dask), or a Dask "
             "scheduler's address tcp://HOST:PORT (needs the 'distributed' extra).")(func)


@contextlib.contextmanager
def scheduler_client(address: str) -> Iterator[object | None]:
    """None for ``local``; else a connected Dask client. An unreachable scheduler (or no
    Dask) is one ``Error:`` line, exit 2."""
    from marineopt.distributed import LOCAL

    if address == LOCAL:
        yield None
        return
    from marineopt.distributed import SchedulerError, cluster_client

    with contextlib.ExitStack() as stack:
        try:
            client = stack.enter_context(cluster_client(address))
        except SchedulerError as exc:
            raise OneLineError(f"--scheduler {exc}") from None
        yield client
