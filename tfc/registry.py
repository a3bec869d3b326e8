"""Registries of model choices (slip model, heat-transfer model, contact model, ...).

A registry maps a name to an implementation plus its declared options and citation. Config
validation reads registries, so a newly registered model shows up in ``tfc list``, in the docs
and in "did you mean" suggestions with no other change (design card, "Choices and registries").
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

from .errors import ConfigError, Problem


def did_you_mean(word: str, choices) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


@dataclass
class Entry:
    """One registered choice: its name, implementation, summary, citation and declared options."""

    name: str
    obj: Any
    summary: str = ""
    citation: str = ""
    options: dict = field(default_factory=dict)
    #: ``"module:attribute"`` of a lazy entry's ``obj`` (:meth:`Registry.declare`); None once loaded
    module: str | None = None


class Registry:
    """Name -> implementation, with validation that suggests close names."""

    def __init__(self, kind: str):
        self.kind = kind
        self._entries: dict[str, Entry] = {}

    def register(self, name: str, *, summary: str = "", citation: str = "",
                 options: dict | None = None) -> Callable[[Any], Any]:
        def deco(obj):
            self.add(name, obj, summary=summary, citation=citation, options=options)
            return obj
        return deco

    def add(self, name: str, obj: Any, *, summary: str = "", citation: str = "",
            options: dict | None = None) -> None:
        old = self._entries.get(name)
        if old is not None and old.module is None:
            raise ValueError(f"{self.kind} '{name}' is registered twice")
        if old is not None:  # the module a declared entry named has registered it
            summary, citation = summary or old.summary, citation or old.citation
        self._entries[name] = Entry(name, obj, summary, citation, dict(options or {}))

    def declare(self, name: str, ref: str, *, summary: str = "", citation: str = "") -> None:
        """A lazy entry: listed (name, summary, citation) at once; its implementation
        ``ref = "package.module:attribute"`` is imported only when :meth:`get` asks for it."""
        if name in self._entries:
            raise ValueError(f"{self.kind} '{name}' is registered twice")
        self._entries[name] = Entry(name, None, summary, citation, module=ref)

    def names(self) -> list[str]:
        return list(self._entries)

    def entries(self) -> Iterator[Entry]:
        return iter(self._entries.values())

    def __contains__(self, name: str) -> bool:
        return name in self._entries

    def check(self, name: Any, path: str) -> Problem | None:
        """A :class:`Problem` if ``name`` is not a registered choice, else ``None``."""
        if isinstance(name, str) and name in self._entries:
            return None
        return Problem(path, f"unknown {self.kind} {name!r}{did_you_mean(name, self.names())}; "
                             f"allowed: {', '.join(self.names())}", name)

    def get(self, name: str, path: str | None = None) -> Any:
        problem = self.check(name, path or self.kind)
        if problem:
            raise ConfigError([problem])
        entry = self._entries[name]
        if entry.module is not None:
            import importlib

            module, _, attr = entry.module.partition(":")
            mod = importlib.import_module(module)   # may add() the implementation itself
            if self._entries[name].module is not None:
                self._entries[name] = Entry(name, getattr(mod, attr), entry.summary, entry.citation,
                                            entry.options)
            entry = self._entries[name]
        return entry.obj

    def entry(self, name: str) -> Entry:
        self.get(name)
        return self._entries[name]
