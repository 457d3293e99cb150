"""The numba options of every jitted function in grainsim and its plugins.

* ``cache=True``: compiled code is kept on disk between runs, in a folder
  named after a hash of the source of grainsim and of every installed
  ``grainsim`` plugin (see :func:`source_fingerprint`). numba's own cache
  only notices a change to the file a function is defined in: a law that
  inlines another plugin's function (the rough contact calls the JKR law)
  would otherwise keep running the old code after that plugin changed.
* ``error_model="numpy"``: a float division by zero gives inf/nan (caught by
  the kernel's non-finite guard) instead of raising; the exception checks
  otherwise cost a factor 3 to 5 in the contact loop (measured: the JKR force
  went from ~120 to ~25 ns per contact).
* no fast-math licence at all, not even FMA contraction: every operation
  rounds as IEEE 754 says, so a result does not depend on how LLVM inlined
  or vectorised the code around it. With contraction allowed, whether a
  multiply and an add fuse depends on the code they were optimised with:
  the same run compiled in-process and loaded from numba's on-disk cache
  parted at step 2850 of the checkpoint test's scene (a pointer turned one
  ulp apart), so a resumed run could not be bit-identical, and a kernel's
  serial and multi-threaded versions would not be either. The price
  (benchmarks/versions.py, docs/performance.md, whole collisions): 1.5 to
  7.6 % per contact-step over 1000 T_n windows, 0.7 % on the median chunk
  of the standard 10 m/s collision.
* no NRT (numba's reference counting, ``_nrt=False``): with it, every call
  that passes arrays increfs and decrefs each of them, two atomic operations
  per array, which numba's pruning does not remove across calls; a contact
  law called once per contact then spends ~60-100 ns per call on them
  (measured: a 4-line law with 3 array arguments, 90 ns per call with NRT,
  1 ns without). The price: a function compiled this way cannot allocate
  arrays. The kernel and the laws never do (scratch arrays come in from
  :class:`grainsim.state.State`); a function that must allocate asks for
  ``jit(allocates=True)``.
"""

import functools
import hashlib
import importlib.metadata
import importlib.util
import os
from pathlib import Path

import numba
import numba.core.config


def _package_folders() -> list[Path]:
    """grainsim's folder and the folder of every module the ``grainsim`` entry points name."""
    folders = {Path(__file__).parent}
    for entry in importlib.metadata.entry_points(group="grainsim"):
        spec = importlib.util.find_spec(entry.value.split(":")[0].split(".")[0])
        if spec is not None and spec.origin:
            folders.add(Path(spec.origin).parent)
    return sorted(folders)


@functools.cache
def source_fingerprint() -> str:
    """Hash of numba's version and of every source file of grainsim and its plugins, their test
    folders left out (no kernel imports a test; editing one need not recompile every kernel)."""
    digest = hashlib.sha256(numba.__version__.encode())
    for folder in _package_folders():
        for path in sorted(folder.rglob("*.py")):
            if "tests" in path.relative_to(folder).parts[:-1]:
                continue
            digest.update(str(path.relative_to(folder)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """$GRAINSIM_CACHE_DIR, else the user cache folder (~/.cache/grainsim)."""
    root = os.environ.get("GRAINSIM_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "grainsim"
    )
    return Path(root)


def _use_fingerprinted_cache() -> None:
    # numba picks a function's cache folder when it is decorated: this runs
    # before any grainsim or plugin function is.
    base = os.environ.get("NUMBA_CACHE_DIR") or str(cache_root() / "numba")
    numba.core.config.CACHE_DIR = os.path.join(base, source_fingerprint())


_use_fingerprinted_cache()


def jit(func=None, *, allocates: bool = False, **options):
    """``numba.njit`` with grainsim's defaults; use as ``@jit``, ``@jit(allocates=True)``
    or ``@jit(inline="always")``."""
    options = {"cache": True, "error_model": "numpy", **options}
    if not allocates:
        options["_nrt"] = False
    if func is None:
        return numba.njit(**options)
    return numba.njit(**options)(func)
