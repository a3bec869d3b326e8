"""Lazy package exports (PEP 562): a package names what it exports and where it lives; each
submodule is imported on first access of one of its names.

A package ``__init__`` that imported every submodule at once made ``import tfc.contact`` (and
everything that reads one of its registries, such as ``tfc check``) import scipy.special,
scipy.interpolate and scikit-fem, most of ``tfc``'s start-up time. With::

    __getattr__, __dir__, __all__ = lazy_exports(__name__, {".asperity": ["CONTACT_MODELS", ...]})

``from tfc.contact import CONTACT_MODELS`` imports ``tfc.contact.asperity`` alone.
"""
from __future__ import annotations

import importlib
import sys
from typing import Any, Callable, Mapping, Sequence


def lazy_exports(package: str, exports: Mapping[str, Sequence[str]]
                 ) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``(__getattr__, __dir__, __all__)`` of ``package``; ``exports`` maps a (relative)
    submodule to the names it provides."""
    where = {name: sub for sub, names in exports.items() for name in names}

    def __getattr__(name: str) -> Any:
        sub = where.get(name)
        if sub is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(sub, package), name)
        setattr(sys.modules[package], name, value)  # later lookups skip __getattr__
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__, list(where)
