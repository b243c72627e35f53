"""Per-call cancellation: which token the Rust calls of a context inherit.

Every long call into the core (``sfr._core``) runs under a token of its own, a child of
the token current in the calling context (this module's ``_current`` context variable,
read by the bindings at each call). Cancelling a token stops every call under it and
under its children at their next check (``KeyboardInterrupt``), and nothing else:
Ctrl-C in the main thread cancels the main thread's call only, and through it the work
that call's context handed to other threads with :func:`run` (``sfr.sweep``'s
thread-pool workers).

>>> tok = CancelToken()
>>> with scope(tok):          # calls made here are children of tok
...     pass
>>> tok.cancel()              # from any thread: those calls raise KeyboardInterrupt
"""

from __future__ import annotations

import contextlib
import contextvars
from typing import Any, Callable, Iterator, TypeVar

from ._core import CancelToken

__all__ = ["CancelToken", "current", "scope", "run"]

R = TypeVar("R")

_current: contextvars.ContextVar[CancelToken | None] = contextvars.ContextVar("sfr_cancel_token", default=None)


def current() -> CancelToken | None:
    """The token the calls of this context inherit (``None``: none, each call stands alone)."""
    return _current.get()


@contextlib.contextmanager
def scope(token: CancelToken) -> Iterator[CancelToken]:
    """Makes ``token`` the parent of every core call made in the ``with`` block."""
    if not isinstance(token, CancelToken):
        raise TypeError(f"token must be a CancelToken, got {type(token).__name__}")
    reset = _current.set(token)
    try:
        yield token
    finally:
        _current.reset(reset)


def run(token: CancelToken, fn: Callable[..., R], *args: Any, **kwargs: Any) -> R:
    """``fn(*args, **kwargs)`` with ``token`` inherited by its core calls (for a worker thread)."""
    with scope(token):
        return fn(*args, **kwargs)
