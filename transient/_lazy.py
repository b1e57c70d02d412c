"""Lazy public exports: a package names what it exports and from which module, and imports the module on
first use (so `import transient` and the verbs that integrate nothing do not import JAX)."""

from __future__ import annotations

import importlib
import sys


def exports(package: str, names: dict[str, str]):
    """(__getattr__, __dir__) for `package`, exporting each name from its module (relative to `package`)."""

    def __getattr__(name):
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(names[name], package)
        return module if names[name].endswith("." + name) else getattr(module, name)

    def __dir__():
        public = {k for k in vars(sys.modules[package]) if not k.startswith("_")}
        return sorted(set(names) | public | {"__version__"} & set(vars(sys.modules[package])))

    return __getattr__, __dir__
