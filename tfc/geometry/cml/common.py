"""What the CML input readers share: the slip-model and scheme indices of run.dat, and the line,
number and ``*****Name*****`` section reading of the three files (spec §6.4; :mod:`tfc.geometry.cml`)."""
from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

from ...errors import InputFileError

log = logging.getLogger(__name__)


#: run.dat ``imodel`` → tfc slip-model name (tfc.airbearing.SLIP_MODELS): 0 continuum,
#: 1 first-order slip, 2 second-order slip, 3 Fukui–Kaneko from tables, 4 Fukui–Kaneko exact.
CML_SLIP_MODELS: dict[int, str] = {0: "continuum", 1: "first-order", 2: "second-order", 3: "fk", 4: "fk"}
#: The slip-model names of tfc's registry (spec §6.2) that a case may name.
TFC_SLIP_MODELS: tuple[str, ...] = ("continuum", "first-order", "second-order", "fk", "wb1", "wb2", "fk-wb2")
#: run.dat ``ischeme`` → discretization scheme of the CML solver.
CML_SCHEMES: dict[int, str] = {0: "upwind", 1: "hybrid", 2: "power-law", 3: "central"}


def slip_model_name(imodel: int) -> str:
    """The tfc slip-model name for a CML ``imodel`` (0..4); ``ValueError`` for other values."""
    try:
        return CML_SLIP_MODELS[int(imodel)]
    except KeyError:
        raise ValueError(f"unknown CML slip model index imodel={imodel} (allowed 0..4)") from None


# =============================================================================================
# low-level line reading
# =============================================================================================
_NUM_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


def _read_lines(path: str | Path) -> list[str]:
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputFileError(str(p), None, f"cannot read the file: {exc.strerror or exc}") from None
    return data.decode("latin-1").replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _eof_line(lines: list[str]) -> int:
    """Line number just past the last line of the file."""
    n = len(lines) - (1 if lines and lines[-1] == "" else 0)
    return n + 1


def _is_number(tok: str) -> bool:
    return bool(_NUM_RE.match(tok))


def _to_float(tok: str) -> float:
    return float(tok.replace("d", "e").replace("D", "E"))


class _Lines:
    """Sequential reader over numbered lines, with errors that name the line and the field."""

    def __init__(self, path: str | Path, lines: list[str]):
        self.path = str(path)
        self.lines = lines
        self.i = 0  # index of the next line (0-based); line number = i + 1

    def error(self, line: int | None, message: str) -> InputFileError:
        return InputFileError(self.path, line, message)

    def next_nonblank(self, what: str) -> tuple[int, list[str]]:
        while self.i < len(self.lines):
            toks = self.lines[self.i].split()
            self.i += 1
            if toks:
                return self.i, toks
        raise self.error(_eof_line(self.lines), f"unexpected end of file: expected {what}")

    def numbers(self, what: str, n: int, names: str = "", wrap: bool = False) -> tuple[int, list[float]]:
        """Read ``n`` numbers from the next non-blank line (continuing on following lines when
        ``wrap``); extra tokens on the line are an error unless ``wrap``."""
        line, toks = self.next_nonblank(what)
        vals: list[float] = []
        first = line
        while True:
            for t in toks:
                if len(vals) >= n:
                    break
                if not _is_number(t):
                    raise self.error(line, f"expected a number for {what}"
                                     f"{f' ({names})' if names else ''}, got {t!r}")
                vals.append(_to_float(t))
            if len(vals) >= n or not wrap:
                break
            line, toks = self.next_nonblank(what)
        if len(vals) < n:
            raise self.error(line, f"expected {n} numbers for {what}{f' ({names})' if names else ''}, "
                             f"got {len(vals)}")
        return first, vals


def _as_int(r: _Lines, line: int, v: float, what: str) -> int:
    if not float(v).is_integer():
        raise r.error(line, f"expected an integer for {what}, got {v:g}")
    return int(v)




@dataclass
class _Rec:
    labels: list[str]
    values: list[str]
    label_line: int
    value_line: int


_HEADER_RE = re.compile(r"^\s*\*{3,}\s*([^*]*?)\s*\*{3,}\s*$")


def _section_key(name: str) -> str:
    key = re.sub(r"[^a-z0-9]+", "", name.lower())
    return key.replace("intial", "initial")


def _clean_label(tok: str) -> str:
    return re.sub(r"\(.*$", "", tok).strip().lower()


def _split_sections(lines: list[str]) -> list[tuple[str, int, list[tuple[int, str]]]]:
    """The sections of a CML file: ``[(section name, header line number, [(line number, text), ...]), ...]``."""
    out: list[tuple[str, int, list[tuple[int, str]]]] = []
    for i, text in enumerate(lines):
        m = _HEADER_RE.match(text)
        if m and m.group(1):
            out.append((m.group(1), i + 1, []))
        elif out:
            out[-1][2].append((i + 1, text))
    return out


def _records(path: str, name: str, body: list[tuple[int, str]], strict: bool = True) -> list[_Rec]:
    """Alternating label and value lines; a blank line after a label is an empty value list.

    With ``strict=False`` lines that do not fit the pattern are skipped instead of raising.
    """
    recs: list[_Rec] = []
    k = 0
    while k < len(body):
        ln, text = body[k]
        toks = text.split()
        if not toks:
            k += 1
            continue
        if not strict and (_is_number(toks[0]) or k + 1 >= len(body)
                           or (body[k + 1][1].split() and not _is_number(body[k + 1][1].split()[0]))):
            k += 1
            continue
        if _is_number(toks[0]):
            raise InputFileError(path, ln, f"section '{name}': expected a label line, got values {text.strip()!r}")
        if k + 1 >= len(body):
            # a label at the end of a section: no values (an error only where values are needed)
            recs.append(_Rec(toks, [], ln, ln + 1))
            break
        vln, vtext = body[k + 1]
        vt = vtext.split()
        if vt and not _is_number(vt[0]):
            raise InputFileError(path, vln, f"section '{name}': expected numbers for "
                                 f"{' '.join(toks)!r}, got {vtext.strip()!r}")
        recs.append(_Rec(toks, vt, ln, vln))
        k += 2
    return recs


class _Section:
    """Positional access to a run.dat section's records, with precise errors."""

    def __init__(self, path: str, name: str, header_line: int, body: list[tuple[int, str]]):
        self.path, self.name, self.header_line, self.body = path, name, header_line, body
        self._recs: list[_Rec] | None = None

    @property
    def recs(self) -> list[_Rec]:
        if self._recs is None:
            self._recs = _records(self.path, self.name, self.body)
        return self._recs

    def _end_line(self) -> int:
        return self.body[-1][0] + 1 if self.body else self.header_line + 1

    def rec(self, idx: int, what: str) -> _Rec:
        if idx >= len(self.recs):
            raise InputFileError(self.path, self._end_line(),
                                 f"section '{self.name}': missing {what} (label line and value line)")
        return self.recs[idx]

    def values(self, idx: int, what: str, n_min: int, n_max: int | None = None) -> list[float]:
        """Numbers of record ``idx``: at least ``n_min``; as many as the labels, up to ``n_max``."""
        r = self.rec(idx, what)
        n_want = max(n_min, min(len(r.labels), n_max if n_max is not None else len(r.labels)))
        labels = " ".join(r.labels[:n_want])
        if len(r.values) < n_want:
            got = len(r.values)
            raise InputFileError(self.path, r.value_line,
                                 f"section '{self.name}': expected {n_want} numbers for {what} ({labels}), "
                                 f"got {got}")
        out = []
        for t in r.values[:n_want]:
            if not _is_number(t):
                raise InputFileError(self.path, r.value_line,
                                     f"section '{self.name}': expected a number for {what} ({labels}), got {t!r}")
            out.append(_to_float(t))
        return out

    def list_values(self, idx: int, what: str, n: int) -> list[float]:
        """Exactly ``n`` numbers (a list whose length another field gives)."""
        r = self.rec(idx, what)
        if len(r.values) < n:
            raise InputFileError(self.path, r.value_line,
                                 f"section '{self.name}': expected {n} numbers for {what}, got {len(r.values)}")
        for t in r.values[:n]:
            if not _is_number(t):
                raise InputFileError(self.path, r.value_line,
                                     f"section '{self.name}': expected a number for {what}, got {t!r}")
        return [_to_float(t) for t in r.values[:n]]

    def as_dict(self) -> dict[str, float]:
        """Every label → numeric value pair of the section (lenient: odd lines are skipped)."""
        d: dict[str, float] = {}
        for r in _records(self.path, self.name, self.body, strict=False):
            for lab, val in zip(r.labels, r.values):
                if _is_number(val):
                    d[_clean_label(lab)] = _to_float(val)
        return d

    def int_(self, v: float, idx: int, what: str) -> int:
        if not float(v).is_integer():
            raise InputFileError(self.path, self.rec(idx, what).value_line,
                                 f"section '{self.name}': expected an integer for {what}, got {v:g}")
        return int(v)


