"""Process-wide settings, made here and only here, and only when asked (`configure`).

The package changes nothing of its caller's process on import or on a call, with one exception the physics needs:
loading the numerics turns on JAX's float64 (`jax_enable_x64`), without which no result here means anything.
The `transient` command calls `configure()` for its own process; a program that embeds the package may call it too:

- `threads`: the size of XLA's CPU thread pool for its programs (the `PJRT_NPROC` environment variable, read once,
  when JAX makes its CPU client at the first computation), and of NumPy's BLAS pool (`OPENBLAS_NUM_THREADS`,
  `MKL_NUM_THREADS`, `OMP_NUM_THREADS`, read when NumPy is first imported: set only if it is not yet). The kernels
  and the steady solves' matrices are small, so on few cores one thread is faster than several, and several
  threads contend with any other process on the cores (benchmarks/ measures it). Processes spawned after the call
  inherit it.
- `cache`: a folder for JAX's persistent compilation cache and the package's exported programs (`_jax.aot`), so
  a later process loads its programs instead of compiling them. "default": `$TRANSIENT_JAX_CACHE`, else
  `$XDG_CACHE_HOME/transient/jax` (`~/.cache/transient/jax`); `TRANSIENT_JAX_CACHE=off` or None: no cache.

Without `configure` JAX keeps its own defaults (one thread per core, no persistent cache).
"""

from __future__ import annotations

import os
import sys

CONFIG: dict = {"threads": None, "cache": None}
"""What `configure` set: `threads` (None: JAX's default) and `cache` (a folder, or None)."""


BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")
"""The variables NumPy's BLAS libraries read for their thread pool's size."""


def default_cache() -> str | None:
    """The cache folder `configure(cache="default")` takes, or None where `TRANSIENT_JAX_CACHE` is "off" or empty."""
    path = os.environ.get(
        "TRANSIENT_JAX_CACHE",
        os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "transient", "jax"),
    )
    return path if path and path.lower() != "off" else None


def configure(threads: int | None = 1, cache: str | None = "default") -> dict:
    """Set this process's XLA thread count (kept where `PJRT_NPROC` is already set: the user's choice wins) and
    compilation cache folder; returns `CONFIG`. Threads take effect only before JAX's first computation."""
    from .errors import SettingError

    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise SettingError("threads", threads, "None or an integer >= 1")
    if cache is not None and not isinstance(cache, (str, os.PathLike)):
        raise SettingError("cache", cache, "None, 'default' or a folder's path")
    if threads is not None:
        os.environ.setdefault("PJRT_NPROC", str(threads))
        CONFIG["threads"] = int(os.environ["PJRT_NPROC"])
        if "numpy" not in sys.modules:  # BLAS reads its pool's size once, when NumPy loads it
            for name in BLAS_THREADS:
                os.environ.setdefault(name, str(threads))
    CONFIG["cache"] = default_cache() if cache == "default" else (None if cache is None else os.fspath(cache))
    if "transient._jax" in sys.modules:  # the numerics are loaded: apply the cache now
        sys.modules["transient._jax"].use_cache(CONFIG["cache"])
    return CONFIG


def settings() -> dict:
    """The arguments that give a spawned worker this process's configuration (`configure(**settings())`)."""
    return dict(CONFIG)


__all__ = ["BLAS_THREADS", "CONFIG", "configure", "default_cache", "settings"]
