"""The scripts of ``tools/`` as modules, for the tests that keep them honest.

``tools/`` is not a package (each script runs as ``python tools/...``), so a test loads the
script from its file. The module is registered in ``sys.modules`` under the script's name
before it runs, because a dataclass looks its module up there by name.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

__all__ = ["TOOLS", "load_tool"]

#: The repository's ``tools/`` directory.
TOOLS = Path(__file__).resolve().parents[1] / "tools"


def load_tool(path: Path) -> Any:
    """Run the script at ``path`` as a fresh module named after its file and return it."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
