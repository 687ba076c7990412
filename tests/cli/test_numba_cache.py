"""The compiled flight kernels are cached in the user's cache, never in the package."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import numba
import pytest

from swarmctl.cli.kernels import (
    _FirstCompile,
    compiled_line,
    compiling_line,
    prepare_flight_kernels,
)
from swarmctl.cli.numba_cache import NUMBA_CACHE_VARIABLE, numba_cache_directory, use_numba_cache

SRC = Path(__file__).resolve().parents[2] / "src"
SITE_PACKAGES = Path(sysconfig.get_paths()["purelib"])
REPO = SRC.parent
COLLECTED_AT = time.time()
SIM_EXEC = (sys.executable, "-m", "swarmctl", "sim", "exec")


def test_the_cache_defaults_to_the_xdg_cache_home() -> None:
    assert numba_cache_directory({"XDG_CACHE_HOME": "/var/cache/me"}) == Path(
        "/var/cache/me/swarmctl/numba"
    )


def test_without_xdg_the_cache_is_under_the_home_directory() -> None:
    home = Path(os.path.expanduser("~"))
    assert numba_cache_directory({}) == home / ".cache" / "swarmctl" / "numba"
    # A relative XDG_CACHE_HOME is invalid by the XDG rules and ignored.
    assert numba_cache_directory({"XDG_CACHE_HOME": "rel"}) == home / ".cache/swarmctl/numba"


def test_a_numba_cache_dir_the_user_set_is_kept() -> None:
    environ = {NUMBA_CACHE_VARIABLE: "/tmp/mine", "XDG_CACHE_HOME": "/var/cache/me"}
    assert use_numba_cache(environ) == Path("/tmp/mine")
    assert environ[NUMBA_CACHE_VARIABLE] == "/tmp/mine"


def test_use_sets_the_variable_children_inherit() -> None:
    environ = {"XDG_CACHE_HOME": "/var/cache/me"}
    use_numba_cache(environ)
    assert environ[NUMBA_CACHE_VARIABLE] == "/var/cache/me/swarmctl/numba"


def _outside_the_package(path: Path) -> bool:
    resolved = path.resolve()
    return not resolved.is_relative_to(SRC) and not resolved.is_relative_to(SITE_PACKAGES)


def test_both_kernels_cache_outside_the_source_tree_and_site_packages() -> None:
    from swarmctl.control.kernel import cascade_step
    from swarmctl.sim.kernels import compiled_runner

    for kernel in (cascade_step, compiled_runner()):
        cache_path = Path(kernel.stats.cache_path)
        assert _outside_the_package(cache_path), cache_path
        assert cache_path.is_relative_to(Path(os.environ[NUMBA_CACHE_VARIABLE]))


def test_no_compiled_kernel_files_in_the_source_tree() -> None:
    prepare_flight_kernels(sim=True, cache=Path(os.environ[NUMBA_CACHE_VARIABLE]), say=print)
    # Files from before the cache moved may still sit in a checkout; only new ones count
    # (delete old ones with: find src -name '*.nb[ic]' -delete).
    fresh = [
        path
        for path in (*SRC.rglob("*.nbi"), *SRC.rglob("*.nbc"))
        if path.stat().st_mtime >= COLLECTED_AT - 1.0
    ]
    assert not fresh, f"numba wrote its cache into src/: {fresh[:3]}"


def test_prepared_kernels_are_not_prepared_again() -> None:
    cache = Path(os.environ[NUMBA_CACHE_VARIABLE])
    first: list[str] = []
    prepare_flight_kernels(sim=True, cache=cache, say=first.append)
    # Cold cache: the compile is announced, then timed; warm: nothing to say.
    assert first == [] or (len(first) == 2 and first[0] == compiling_line(cache))
    said: list[str] = []
    assert prepare_flight_kernels(sim=True, cache=cache, say=said.append) is None
    assert said == []


def test_the_listener_reports_the_first_real_compile_once() -> None:
    from numba.core import event

    event.Listener.register(_FirstCompile)
    calls: list[str] = []
    listener = _FirstCompile(lambda: calls.append("compiling"))

    def add(a: float, b: float) -> float:
        return a + b

    def twice(a: float) -> float:
        return add_compiled(a, a)  # a second compile inside the first

    add_compiled = numba.njit(add)
    with event.install_listener("numba:compile", listener):
        assert numba.njit(twice)(2.0) == 4.0
        assert add_compiled(1.0, 2.0) == 3.0
    assert calls == ["compiling"]
    assert listener.started is not None


def test_the_lines_say_what_happens_and_where() -> None:
    cache = Path("/home/u/.cache/swarmctl/numba")
    assert compiling_line(cache) == (
        "compiling the flight kernels (first run only, about 20-30 s; "
        "later runs load them from /home/u/.cache/swarmctl/numba)..."
    )
    assert compiled_line(19.54) == "compiled the flight kernels in 19.5 s"


@pytest.mark.timeout(120)
def test_sim_exec_children_use_the_same_cache(tmp_path: Path) -> None:
    env = dict(os.environ)
    env.pop(NUMBA_CACHE_VARIABLE)
    env["XDG_CACHE_HOME"] = str(tmp_path)
    show = "import os; print('CACHE', os.environ.get('NUMBA_CACHE_DIR'))"
    result = subprocess.run(
        [*SIM_EXEC, str(REPO / "configs/one.yaml"), "--no-vrpn", "--", sys.executable, "-c", show],
        capture_output=True,
        text=True,
        timeout=100,
        env=env,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert f"CACHE {tmp_path / 'swarmctl' / 'numba'}" in result.stdout
