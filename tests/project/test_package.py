"""The package itself: lazy exports, a light import, typing marker."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from importlib import resources
from pathlib import Path
from types import ModuleType

import pytest

import behaviours
import ld19
import ld19.testing


def test_import_is_light() -> None:
    code = (
        "import sys, ld19; heavy = {'numpy', 'numba', 'asyncio', 'ld19.decoder', 'ld19.scan', 'ld19.aio'} "
        "& set(sys.modules); print(heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "set()"


def test_submodules_load_on_first_access_and_stay_out_of_star_imports() -> None:
    code = (
        "import sys, ld19; assert 'aio' in dir(ld19) and 'aio' not in ld19.__all__; "
        "exec('from ld19 import *'); assert 'asyncio' not in sys.modules; "
        "aio = ld19.aio; import ld19.aio as again; print(aio is again, 'asyncio' in sys.modules, aio.open.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True", "open"]


def _type_checking_imports(package: ModuleType) -> dict[str, str]:
    """``{name: module}`` of the ``if TYPE_CHECKING:`` imports of ``package``'s ``__init__.py`` (what mypy sees);
    a subpackage (``from . import io as io``) maps to ``""``."""
    tree = ast.parse(Path(str(package.__file__)).read_text())
    block = next(n for n in tree.body if isinstance(n, ast.If) and ast.unparse(n.test) == "TYPE_CHECKING")
    out = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom) and node.level == 1, ast.unparse(node)
        for alias in node.names:
            assert alias.asname == alias.name, f"{alias.name} must be imported 'as' itself (an explicit re-export)"
            out[alias.name] = node.module or ""
    return out


def _subpackages(package: ModuleType) -> tuple[str, ...]:
    return tuple(getattr(package, "_SUBMODULES", ()))


@pytest.mark.parametrize("package", [ld19, ld19.testing], ids=lambda p: p.__name__)
def test_every_export_resolves(package: ModuleType) -> None:
    for name in package.__all__:
        value = getattr(package, name)
        assert value is not None, name
        module = importlib.import_module(f"{package.__name__}.{package._LAZY[name]}")
        assert value is getattr(module, name), name
        assert name in module.__all__, f"{module.__name__}.__all__ omits {name}, which {package.__name__} exports"
    assert set(package.__all__) <= set(dir(package))
    assert package.__all__ == sorted(package._LAZY)  # __all__ derives from the one table of exports
    # the type checkers' view is the same tables (the front door and the unlisted names), but for the errors, which
    # ld19 imports at once (errors.__all__)
    tables = {**getattr(package, "_UNLISTED", {}), **package._LAZY}
    expected = {n: m for n, m in tables.items() if m != "errors"} | dict.fromkeys(_subpackages(package), "")
    assert _type_checking_imports(package) == expected
    with pytest.raises(AttributeError, match=f"module '{package.__name__}' has no attribute 'Decodr'"):
        _ = package.Decodr


SUBPACKAGE_USE = (
    "import sys, ld19; assert 'numpy' not in sys.modules; "
    "assert callable(ld19.io.read_log) and ld19.io.read_log is __import__('ld19.io').io.read_log; "
    "assert ld19.sim.VirtualLD19 and ld19.testing.packets and ld19.fleet.convert; print(sorted(ld19.__dict__))"
)


def test_subpackages_are_attributes_loaded_on_first_use() -> None:
    out = subprocess.run([sys.executable, "-c", SUBPACKAGE_USE], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert {"fleet", "io", "sim", "testing"} <= set(ld19._SUBMODULES) <= set(dir(ld19))
    listing = "import sys, ld19; dir(ld19); print(sorted(sys.modules))"  # listing them loads none of them
    assert "ld19.sim" not in subprocess.run([sys.executable, "-c", listing], capture_output=True, text=True).stdout
    with pytest.raises(AttributeError, match="no attribute 'apps'"):  # only the subpackages named load this way
        ld19.__getattr__("apps")


@pytest.mark.parametrize("package", [ld19, ld19.testing], ids=lambda p: p.__name__)
def test_dir_lists_the_public_names_only(package: ModuleType) -> None:
    listed = set(dir(package))
    assert not {"TYPE_CHECKING", "lazy_module", "exports", "import_module", "annotations"} & listed
    assert {n for n in listed if n.startswith("_") and not n.startswith("__")} == set()
    assert set(package.__all__) | set(_subpackages(package)) <= listed


def test_the_front_door_lists_what_a_user_types() -> None:
    assert set(ld19.__all__) == {
        *("open", "Lidar", "read", "Stream", "ScanConfig", "Scan", "LaserScan", "LaserScans", "scans"),
        *("laserscans", "Decoder", "decode", "MODELS", "BACKEND", "LD19Error", "LidarError"),
    }
    assert {n for n, m in ld19._LAZY.items() if m == "errors"} == {"LD19Error", "LidarError"}


@pytest.mark.parametrize("name", sorted({*ld19.errors.__all__, *ld19._UNLISTED}))
def test_the_other_names_still_load_from_ld19_unlisted(name: str) -> None:
    module = importlib.import_module(f"ld19.{ld19._UNLISTED.get(name, 'errors')}")
    assert getattr(ld19, name) is getattr(module, name)
    assert name in module.__all__ or name == "ScanAssembler", f"{module.__name__} documents {name}"
    if name not in ("LD19Error", "LidarError"):  # the error root and LidarError are the front door's
        assert name not in ld19.__all__ and name not in dir(ld19)


def test_typed_packages() -> None:
    assert resources.files("ld19").joinpath("py.typed").is_file()
    assert resources.files("behaviours").joinpath("py.typed").is_file()
    assert {"avoid", "follow", "guard", "Params", "Twist"} <= set(behaviours.__all__)
