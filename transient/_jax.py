"""JAX set-up shared by every numerical module: float64, the one process-wide setting the package makes itself
(`transient.process`), the persistent compilation cache where `transient.process.configure` asked for one, and
programs compiled ahead of time (`aot`). Equinox's runtime checks are made NaN-valued only while the integrator is
traced, in `transient.integration.integrate`."""

import contextlib
import os
import re

import jax

from . import process

jax.config.update("jax_enable_x64", True)

_cache: str | None = None


def use_cache(path: str | None) -> None:
    """Put JAX's persistent compilation cache, and `aot`'s exported programs, under `path` (None: neither)."""
    global _cache
    if _cache and not path:
        jax.config.update("jax_compilation_cache_dir", None)
    _cache = None
    if path:
        try:
            os.makedirs(path, exist_ok=True)
        except OSError:  # read-only home: run without the cache
            return
        jax.config.update("jax_compilation_cache_dir", path)
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
        _cache = path


use_cache(process.CONFIG["cache"])


_SOURCE_DIGEST: list[str] = []


def _source_digest() -> str:
    """sha256 of the package's source and of the versions of what it traces through: an exported program is
    reused only by the code that made it."""
    if not _SOURCE_DIGEST:
        import hashlib
        import importlib.metadata as md
        import pathlib

        h = hashlib.sha256()
        for dist in ("jax", "jaxlib", "equinox", "diffrax", "lineax", "optimistix"):
            try:
                h.update(f"{dist}={md.version(dist)};".encode())
            except md.PackageNotFoundError:
                h.update(f"{dist}=none;".encode())
        root = pathlib.Path(__file__).resolve().parent
        for path in sorted(root.rglob("*.py")):
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
        h.update(jax.default_backend().encode())
        _SOURCE_DIGEST.append(h.hexdigest())
    return _SOURCE_DIGEST[0]


_AOT: dict = {}


def structure_key(args) -> tuple:
    """What a compiled program depends on in `args` (equinox's split: arrays are traced, the rest static): the tree
    (with the static fields its nodes carry), the non-array leaves, and the arrays' shapes and dtypes. Arguments
    with equal keys differ only in values: one program serves them all. Cheap (tens of microseconds: no pretty
    printing) and the same in every process (functions by name, no addresses), so it also keys the disk."""
    import equinox as eqx

    leaves, treedef = jax.tree_util.tree_flatten(args)
    static = tuple(None if eqx.is_array(x) else _leaf_key(x) for x in leaves)
    shapes = tuple((tuple(x.shape), _dtype_name(x.dtype)) for x in leaves if eqx.is_array(x))
    return str(treedef), static, shapes


_DTYPE_NAMES: dict = {}


def _dtype_name(dtype) -> str:
    """str(dtype), remembered (NumPy builds the name anew on every call: a Newton iterate's key asked it ten times)."""
    name = _DTYPE_NAMES.get(dtype)
    if name is None:
        name = _DTYPE_NAMES[dtype] = str(dtype)
    return name


def _leaf_key(x) -> str:
    if callable(x) and hasattr(x, "__qualname__"):
        return f"{getattr(x, '__module__', '')}.{x.__qualname__}"
    return re.sub(r" at 0x[0-9a-fA-F]+", "", repr(x))


def aot(name: str, fn, *args):
    """`fn(*args)` compiled ahead of time for the static structure of `args` (equinox's split: arrays are traced,
    everything else is static), as a callable taking the same arguments; `name` must name everything `fn`
    closes over that is not in `args`.

    Cached in the process, and on disk beside the persistent compilation cache as a `jax.export` program keyed by
    the name, the structure, the shapes and dtypes, the package's source and the library versions: a later
    process deserialises it instead of tracing and lowering `fn` again, and XLA's compilation of it is served by
    the persistent cache. Returns (callable, how: "process", "disk" or "traced"). `fn` must return a pytree of
    arrays in tuples, lists and dicts (what `jax.export` serialises)."""
    import equinox as eqx

    key = (name, *structure_key(args))
    if key in _AOT:
        return _AOT[key], "process"
    dynamic, static = eqx.partition(args, eqx.is_array)
    leaves, treedef = jax.tree_util.tree_flatten(dynamic)
    path = None
    if _cache:
        import hashlib

        digest = hashlib.sha256(repr((key, _source_digest())).encode()).hexdigest()[:32]
        path = os.path.join(_cache, "export", f"{name}-{digest}.jaxexport")
    exported, how = None, "traced"
    if path and os.path.exists(path):
        try:
            with open(path, "rb") as f:
                exported = jax.export.deserialize(bytearray(f.read()))
            how = "disk"
        except Exception:  # a truncated or foreign file: trace again and overwrite it
            exported = None
    if exported is None:

        def flat(*xs):
            return fn(*eqx.combine(jax.tree_util.tree_unflatten(treedef, xs), static))

        exported = jax.export.export(jax.jit(flat))(*(jax.ShapeDtypeStruct(a.shape, a.dtype) for a in leaves))
        if path:
            tmp = f"{path}.{os.getpid()}.tmp"
            try:
                data = exported.serialize()
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(tmp, "wb") as out:
                    out.write(data)
                os.replace(tmp, path)  # atomic: a concurrent process reads the whole program or none
            except Exception:  # the cache is an optimisation: a failure to write it costs only the next start-up
                with contextlib.suppress(OSError):
                    os.remove(tmp)
    compiled = jax.jit(exported.call).lower(*leaves).compile()

    def call(*a):
        return compiled(*jax.tree_util.tree_leaves(eqx.filter(a, eqx.is_array)))

    _AOT[key] = call
    return call, how


def aot_later(name: str, fn):
    """`fn` as a callable compiled by `aot` on its first call (and again for new shapes); like `jax.jit`, every
    argument is traced (Python numbers become arrays)."""

    def call(*args):  # an argument already on the device is passed as it is (asarray of it is not free)
        args = jax.tree_util.tree_map(lambda x: x if isinstance(x, jax.Array) else jax.numpy.asarray(x), args)
        return aot(name, fn, *args)[0](*args)

    return call
