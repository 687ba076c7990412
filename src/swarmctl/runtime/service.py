"""Run a background service for the length of a block: ``async with run_service(serve, ...)``.

This is the shape of trio's ``nursery.start()`` / ``task_status.started()``. A service is a
coroutine function that takes a :class:`ServiceStatus`, does its setup (open a socket, create a
log block, connect), calls ``status.started()`` once, then serves until it is stopped.
``run_service`` runs it as the child of a private TaskGroup and enters the block only once the
service said it is ready:

* a failure before ``started()`` is raised by the ``async with`` line (the block never runs);
  a service that returns without calling ``started()`` is a bug, raised as ``RuntimeError``;
* a failure after ``started()`` cancels the block and is raised by the ``async with``
  statement as the service raised it, not wrapped in an ``ExceptionGroup``;
* an exception from the block stops the service and then propagates unchanged;
* on leaving the block the service is asked to stop — ``stop()`` when one is given (the service
  then returns by itself, e.g. after finishing a USB transaction), otherwise it is cancelled —
  and the block's exit waits until it has ended, so no task outlives the ``async with``.
"""

from __future__ import annotations

import asyncio
from contextlib import asynccontextmanager
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Coroutine

__all__ = ["STATUS_IGNORED", "ServiceStatus", "run_service"]


class ServiceStatus(Protocol):
    """What a service is handed to say it is ready."""

    def started(self) -> None:
        """Say the service is ready: the block of ``run_service`` may run (call it once)."""


class _Status:
    __slots__ = ("_name", "_ready")

    def __init__(self, name: str) -> None:
        self._name = name
        self._ready = asyncio.Event()

    def started(self) -> None:
        if self._ready.is_set():
            raise RuntimeError(f"{self._name}: started() called twice")
        self._ready.set()


class _Ignored:
    __slots__ = ()

    def started(self) -> None:
        """Nobody waits for this service: ready is not news."""


STATUS_IGNORED: ServiceStatus = _Ignored()
"""The status a service gets when it is awaited directly rather than through ``run_service``."""


@asynccontextmanager
async def run_service(
    service: Callable[[ServiceStatus], Coroutine[Any, Any, None]],
    *,
    name: str,
    stop: Callable[[], None] | None = None,
) -> AsyncIterator[None]:
    """Run ``service`` in the background; enter the block once it called ``status.started()``.

    Args:
        service: called once with the status to signal; its coroutine is the service.
        name: the task's name (also used in the ``RuntimeError`` of a misbehaving service).
        stop: asks the service to return; without it the service is cancelled on exit.

    Raises:
        BaseException: what the service raised (before or after it was ready), else what the
            block raised.
        RuntimeError: the service returned before it called ``started()``, or called it twice.
    """
    status = _Status(name)

    async def supervise() -> None:
        await service(status)
        if not status._ready.is_set():
            raise RuntimeError(f"{name} returned before it was ready")

    block_failure: BaseException | None = None
    service_failure: BaseExceptionGroup[BaseException] | None = None
    try:
        async with asyncio.TaskGroup() as group:
            task = group.create_task(supervise(), name=name)
            try:
                # A failed service cancels this wait (the TaskGroup cancels its parent); the
                # cancellation is caught below and the service's own error raised instead.
                await status._ready.wait()
                yield
            except BaseException as exc:  # noqa: BLE001 - re-raised below, outside the TaskGroup
                block_failure = exc
            finally:
                if stop is None:
                    task.cancel()
                else:
                    stop()
    except BaseExceptionGroup as group_failure:  # only the one service task is in the group
        service_failure = group_failure
    if service_failure is not None:
        raise service_failure.exceptions[0]
    if block_failure is not None:
        raise block_failure
