"""run_service: ready once, failures before and after ready, the block's errors, cancellation."""

from __future__ import annotations

import asyncio

import pytest

from swarmctl.runtime.service import STATUS_IGNORED, ServiceStatus, run_service

BOUND_S = 10.0  # generous: the machine may be busy


def _only_this_task_left() -> bool:
    return asyncio.all_tasks() == {asyncio.current_task()}


async def test_the_block_runs_once_the_service_is_ready_and_the_service_is_cancelled() -> None:
    log: list[str] = []
    setup_done = asyncio.Event()

    async def service(status: ServiceStatus) -> None:
        await asyncio.sleep(0)  # setup that takes a turn of the loop
        log.append("setup")
        setup_done.set()
        status.started()
        try:
            await asyncio.Event().wait()
        except asyncio.CancelledError:
            log.append("cancelled")
            raise

    async with run_service(service, name="svc"):
        assert setup_done.is_set()
        log.append("block")
    assert log == ["setup", "block", "cancelled"]
    assert _only_this_task_left()


async def test_stop_lets_the_service_return_by_itself() -> None:
    stopping = asyncio.Event()
    log: list[str] = []

    async def service(status: ServiceStatus) -> None:
        status.started()
        await stopping.wait()
        await asyncio.sleep(0)  # finishing the current piece of work
        log.append("returned")

    async with run_service(service, name="svc", stop=stopping.set):
        log.append("block")
    assert log == ["block", "returned"]
    assert _only_this_task_left()


async def test_a_failure_before_ready_is_raised_by_the_async_with_line() -> None:
    async def service(status: ServiceStatus) -> None:
        await asyncio.sleep(0)
        raise KeyError("cannot bind")

    entered = False
    with pytest.raises(KeyError, match="cannot bind") as caught:
        async with run_service(service, name="svc"):
            entered = True
    assert type(caught.value) is KeyError  # not an ExceptionGroup
    assert not entered
    assert _only_this_task_left()


async def test_a_service_that_returns_before_ready_is_a_runtime_error() -> None:
    async def service(status: ServiceStatus) -> None:
        await asyncio.sleep(0)

    with pytest.raises(RuntimeError, match="svc returned before it was ready"):
        async with run_service(service, name="svc"):
            pytest.fail("the block ran")


async def test_started_twice_is_a_runtime_error() -> None:
    async def service(status: ServiceStatus) -> None:
        status.started()
        status.started()

    with pytest.raises(RuntimeError, match=r"svc: started\(\) called twice"):
        async with run_service(service, name="svc"):
            await asyncio.sleep(BOUND_S)


async def test_a_failure_after_ready_cancels_the_block_and_is_raised_unwrapped() -> None:
    fail = asyncio.Event()
    block_cancelled = False

    async def service(status: ServiceStatus) -> None:
        status.started()
        await fail.wait()
        raise KeyError("link died")

    async def block() -> None:
        nonlocal block_cancelled
        async with run_service(service, name="svc"):
            fail.set()
            try:
                await asyncio.sleep(BOUND_S)
            except asyncio.CancelledError:
                block_cancelled = True
                raise

    with pytest.raises(KeyError, match="link died") as caught:
        await block()
    assert type(caught.value) is KeyError
    assert block_cancelled
    assert _only_this_task_left()


async def test_the_blocks_error_propagates_unchanged_and_the_service_is_stopped() -> None:
    stopped = asyncio.Event()

    async def service(status: ServiceStatus) -> None:
        status.started()
        try:
            await asyncio.Event().wait()
        finally:
            stopped.set()

    with pytest.raises(ValueError, match="bad input") as caught:
        async with run_service(service, name="svc"):
            raise ValueError("bad input")
    assert type(caught.value) is ValueError
    assert stopped.is_set()
    assert _only_this_task_left()


@pytest.mark.parametrize("when", ["before ready", "in the block"])
async def test_cancelling_the_owner_cancels_the_service(when: str) -> None:
    may_start = asyncio.Event()
    in_block = asyncio.Event()
    service_cancelled = asyncio.Event()

    async def service(status: ServiceStatus) -> None:
        try:
            await may_start.wait()
            status.started()
            await asyncio.Event().wait()
        except asyncio.CancelledError:
            service_cancelled.set()
            raise

    async def owner() -> None:
        async with run_service(service, name="svc"):
            in_block.set()
            await asyncio.Event().wait()

    task = asyncio.create_task(owner())
    if when == "in the block":
        may_start.set()
        await asyncio.wait_for(in_block.wait(), BOUND_S)
    else:
        await asyncio.sleep(0)
        await asyncio.sleep(0)
    task.cancel()
    with pytest.raises(asyncio.CancelledError):
        await asyncio.wait_for(task, BOUND_S)
    assert service_cancelled.is_set()
    assert in_block.is_set() == (when == "in the block")
    assert _only_this_task_left()


async def test_the_ignored_status_accepts_started() -> None:
    STATUS_IGNORED.started()
    STATUS_IGNORED.started()  # any number of times: nobody is waiting
