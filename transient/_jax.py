"""JAX set-up shared by every numerical module: float64 and the persistent compilation cache (JAX's own config,
no environment variable is changed; equinox's runtime checks are made NaN-valued only while the integrator is
traced, in `transient.integration.integrate`)."""

import os

import jax

jax.config.update("jax_enable_x64", True)

_cache = os.environ.get(
    "TRANSIENT_JAX_CACHE",
    os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "transient", "jax"),
)
if _cache and _cache.lower() != "off":
    try:
        os.makedirs(_cache, exist_ok=True)
        jax.config.update("jax_compilation_cache_dir", _cache)
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    except OSError:  # read-only home: run without the cache
        pass
