"""Child processes of the command-line tests are reaped after every test, even a failed one."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from tests.cli.fly_process import reap_children

if TYPE_CHECKING:
    from collections.abc import Iterator


@pytest.fixture(autouse=True)
def _reap_fly_children() -> Iterator[None]:
    try:
        yield
    finally:
        reap_children()
