"""PEP 562 lazy attributes of a package: its submodules and names load on first access."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Iterable, Mapping
from typing import Any

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, submodules: Iterable[str], names: Mapping[str, str],
                    ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Return a package's ``__getattr__`` and ``__dir__`` that import on first access.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    submodules : iterable of str
        Submodule names (``"rig"`` for ``package.rig``) returned as modules.
    names : mapping of str to str
        Name -> full name of the module that defines it; a name equal to its module's last
        component is the module itself. Each value is cached in the package after its first
        access.

    Returns
    -------
    (__getattr__, __dir__) : tuple of callables
        To assign at the package's top level.

    Examples
    --------
    >>> get, names = lazy_attributes("ndclab", ["rig"], {"step": "ndclab.rig.trajectory"})
    >>> get("step").__name__, names()
    ('step', ['rig', 'step'])
    """
    submodules = tuple(submodules)
    names = dict(names)

    def __getattr__(name: str) -> Any:
        if name in submodules:
            return importlib.import_module(f"{package}.{name}")
        if name in names:
            module = importlib.import_module(names[name])
            value = module if module.__name__.endswith("." + name) else getattr(module, name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted({*submodules, *names})

    return __getattr__, __dir__
