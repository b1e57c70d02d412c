"""A registry of named plug-ins (wall laws, time-stepping methods): each registered once, found by name."""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")


class Registry(Generic[T]):
    """Plug-ins of one kind (`kind`, e.g. "wall law"; instances of `base`) by their `name` attribute; `order` sorts
    `names` (default: registration order); `reserved` names may not be taken."""

    def __init__(self, kind: str, base: type, order: Callable | None = None, reserved: tuple = ()):
        self.kind, self.base, self.order, self.reserved = kind, base, order, reserved
        self.items: dict[str, T] = {}

    def register(self, item: T) -> T:
        """Add `item`; returns it. A name may be registered once (the same object again is a no-op)."""
        if not isinstance(item, self.base):
            raise TypeError(f"a {self.kind} must be a {self.base.__name__}, not {type(item).__name__}")
        name = getattr(item, "name", None)
        if not isinstance(name, str) or not name.isidentifier() or name in self.reserved:
            allowed = "an identifier" + (f" other than {list(self.reserved)}" if self.reserved else "")
            raise ValueError(f"{self.kind} name {name!r} is invalid: {allowed}")
        if name in self.items and self.items[name] is not item:
            raise ValueError(f"a {self.kind} named {name!r} is registered already")
        self.items[name] = item
        return item

    def unregister(self, name: str) -> None:
        """Remove a plug-in (a plug-in's tests, or a process that replaces one)."""
        self.items.pop(name, None)

    def names(self, where: Callable | None = None) -> tuple[str, ...]:
        """The registered names (in `order`), those `where(item)` accepts if given."""
        names = sorted(self.items, key=lambda n: self.order(self.items[n])) if self.order else list(self.items)
        return tuple(n for n in names if where is None or where(self.items[n]))

    def get(self, name: str) -> T:
        """The plug-in registered as `name`; ValueError naming the registered ones otherwise."""
        try:
            return self.items[name]
        except (KeyError, TypeError):
            raise ValueError(f"{self.kind} {name!r} is invalid: allowed {list(self.names())}") from None

    def find(self, name: str) -> T | None:
        """The plug-in registered as `name`, or None."""
        return self.items.get(name)

    def functions(self) -> tuple:
        """(register, unregister, get, find, names): what a plug-in package exports under those names."""
        return self.register, self.unregister, self.get, self.find, self.names


__all__ = ["Registry"]
