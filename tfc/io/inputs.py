"""Content-addressed inputs: the files a configuration reads enter its hash by their content.

A configuration names files (a case TOML, ``rail.dat``/``run.dat``/``TFCrun.dat``, a protrusion
NPZ, a track or target file). Hashing only their names would let an edited input reuse a stale
result (a sweep cache hit, the same run-record hash). :func:`input_digests` finds every file a
configuration references and returns its SHA-256; :func:`content_hash` folds them into the
configuration hash. A referenced TOML file is followed in turn (its own references resolve
against its directory), so a workflow → case → ``rail.dat`` chain is covered.

A value counts as a file reference when its key is one of :data:`FILE_KEYS` or ends in
``_file``/``_path``, it is a string (or a list of strings) that is not ``builtin:...``, and it
names an existing file.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Mapping

__all__ = ["FILE_KEYS", "file_digest", "input_digests", "content_hash"]

#: Keys whose string values are file paths (besides ``*_file`` and ``*_path``).
FILE_KEYS = frozenset({"case", "rail", "run", "tfcrun", "protrusion", "track", "target", "base_case"})

_MAX_DEPTH = 4


def file_digest(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _is_file_key(key: str) -> bool:
    return key in FILE_KEYS or key.endswith("_file") or key.endswith("_path")


def _candidates(value: Any) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)):
        return [v for v in value if isinstance(v, str)]
    return []


def input_digests(config: Mapping[str, Any], base_dir: str | Path | None = None,
                  *, _prefix: str = "", _depth: int = 0, _out: dict | None = None) -> dict[str, dict[str, str]]:
    """Every file ``config`` references, with its content hash.

    Parameters
    ----------
    config : mapping
        A configuration (case, workflow, sweep case document, command record).
    base_dir : path, optional
        Directory relative paths resolve against (default: the working directory).

    Returns
    -------
    dict
        Dotted key → ``{"path": absolute path, "sha256": hex digest}``, sorted by key.
    """
    out: dict[str, dict[str, str]] = {} if _out is None else _out
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    for key, value in config.items():
        dotted = f"{_prefix}{key}"
        if isinstance(value, Mapping):
            input_digests(value, base, _prefix=dotted + ".", _depth=_depth, _out=out)
            continue
        if not _is_file_key(str(key)):
            continue
        for i, text in enumerate(_candidates(value)):
            if not text or text.startswith("builtin:"):
                continue
            path = Path(text).expanduser()
            path = path if path.is_absolute() else base / path
            if not path.is_file():
                continue
            name = dotted if isinstance(value, str) else f"{dotted}[{i}]"
            out[name] = {"path": str(path.resolve()), "sha256": file_digest(path)}
            if path.suffix == ".toml" and _depth < _MAX_DEPTH:
                _follow_toml(path, name, _depth, out)
    return dict(sorted(out.items()))


def _follow_toml(path: Path, name: str, depth: int, out: dict) -> None:
    try:
        from ..toml_io import read_toml

        doc = read_toml(path)
    except Exception:  # an unreadable file is reported by whoever loads it; its bytes are hashed
        return
    input_digests(doc, path.resolve().parent, _prefix=name + ">", _depth=depth + 1, _out=out)


def content_hash(config: Mapping[str, Any], base_dir: str | Path | None = None) -> tuple[str, dict]:
    """Hash of a configuration and the content of every file it references.

    Returns ``(hash, digests)``. Without file references the hash equals
    :func:`tfc.io.records.config_hash` of the configuration alone (existing hashes stay valid).
    """
    from .records import config_hash

    digests = input_digests(config, base_dir)
    if not digests:
        return config_hash(config), digests
    return config_hash({"config": dict(config), "inputs": {k: v["sha256"] for k, v in digests.items()}}), digests
