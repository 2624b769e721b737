"""Build script for the optional C extensions, the decoder core (``ld19._native``) and the behaviours' kernels
(``behaviours._kernels``); everything else is in pyproject.toml.

By default both are optional: if one does not compile, a warning is printed and ld19 installs with its pure twin
(the pure-Python decoder, the behaviours' numpy code). Set ``LD19_REQUIRE_C=1`` to make a failed compile fail the
build (CI does).
``LD19_CFLAGS`` adds compiler flags (e.g. sanitizers for ``.ci/memcheck``).
"""

from __future__ import annotations

import os
import shlex
import sys
from glob import glob

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

REQUIRE_C = os.environ.get("LD19_REQUIRE_C", "") not in ("", "0")


def _numpy_include() -> str:
    import numpy

    return numpy.get_include()


class OptionalBuildExt(build_ext):
    """build_ext that degrades to a warning when the C extension cannot be built (unless LD19_REQUIRE_C=1)."""

    def finalize_options(self) -> None:
        super().finalize_options()
        try:
            self.include_dirs.append(_numpy_include())
        except ImportError:
            if REQUIRE_C:
                raise
            # Leave the include out: the compile fails below and is reported as a warning.

    def run(self) -> None:
        try:
            super().run()
        except Exception as exc:
            self._fail(exc)

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
        except Exception as exc:
            self._fail(exc, ext.name)

    def _fail(self, exc: Exception, name: str = "ld19._native") -> None:
        if REQUIRE_C:
            raise
        what, twin = _WHAT.get(name, _WHAT["ld19._native"])
        bar = "*" * 78
        print(
            f"\n{bar}\nWARNING: {what} ({name}) could not be built:\n  {exc!r}\n"
            f"ld19 is installed with {twin} only (slower, same results).\n"
            "Install a C compiler and the Python headers and reinstall to get it; set LD19_REQUIRE_C=1 to make "
            f"this an error.\n{bar}\n",
            file=sys.stderr,
        )


_WHAT = {
    "ld19._native": ("the ld19 C decoder", "the pure-Python decoder"),
    "behaviours._kernels": ("the behaviours' C kernels", "their numpy twins"),
}
"""Each extension's name in the warning, and what is installed in its place."""

# -ffp-contract=off: no fused multiply-add, so the C core gives the same bits as the pure-Python twin (on aarch64
# too, where GCC would otherwise contract a * b + c). -fno-trapping-math lets selects of floating-point values be
# computed branch-free (vectorised); it changes no result, only whether FP exception flags may be raised.
if os.name != "nt":
    extra_compile_args = ["-O3", "-Wall", "-Wextra", "-ffp-contract=off", "-fno-trapping-math"]
else:
    extra_compile_args = ["/O2", "/fp:precise"]
extra_compile_args += shlex.split(os.environ.get("LD19_CFLAGS", ""))
extra_link_args = shlex.split(os.environ.get("LD19_LDFLAGS", ""))

# The binding (src/ld19/_bind, see bind.h) over the plain-C cores (src/ld19/_c): every .c file of both folders.
SOURCES = sorted(glob("src/ld19/_bind/*.c")) + sorted(glob("src/ld19/_c/*.c"))
HEADERS = sorted(glob("src/ld19/_bind/*.h")) + sorted(glob("src/ld19/_c/*.h"))

# The behaviours' kernels (src/behaviours/_c): one file over Python's and numpy's C API (its head says why the
# same bits).
KERNELS = sorted(glob("src/behaviours/_c/*.c"))

setup(
    ext_modules=[
        Extension(
            "ld19._native",
            sources=SOURCES,
            depends=HEADERS,
            extra_compile_args=extra_compile_args,
            extra_link_args=extra_link_args,
            optional=not REQUIRE_C,
        ),
        Extension(
            "behaviours._kernels",
            sources=KERNELS,
            extra_compile_args=extra_compile_args,
            extra_link_args=extra_link_args,
            optional=not REQUIRE_C,
        ),
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
