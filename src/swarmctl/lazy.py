"""Lazy re-exports for package ``__init__`` modules (PEP 562).

A package that gathers names from heavy submodules (numba kernels, pyusb) re-exports them
lazily, so importing one light submodule through the package does not load the heavy ones.
"""

from __future__ import annotations

import importlib
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

__all__ = ["lazy_exports"]


def lazy_exports(package: str, homes: Mapping[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that imports each name in ``homes`` from its submodule on first use.

    ``homes`` maps an exported name to the dotted name of the module that defines it.
    """
    table = MappingProxyType(dict(homes))

    def module_getattr(name: str) -> Any:
        home = table.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(home), name)

    return module_getattr
