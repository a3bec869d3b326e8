from pathlib import Path

from tfc.config.docs import render

ROOT = Path(__file__).resolve().parents[2]


def test_configuration_reference_is_generated_from_the_schema():
    committed = (ROOT / "docs" / "configuration.md").read_text()
    assert committed.strip() == render().strip(), (
        "docs/configuration.md is stale: run `python -m tfc.config.docs > docs/configuration.md`")


def test_declared_bounds_are_the_builders_bounds():
    """A [heat]/[interface] value at a declared bound (just inside an open one) is accepted: the
    builders, which own the rules between keys, enforce no tighter bound than the reference shows;
    just outside it, the one message format names the bound."""
    import math

    import pytest

    from tfc.config import load_case
    from tfc.config.schema import HEAT, INTERFACE
    from tfc.errors import ConfigError

    base = {"interface.contact_model": "gw", "interface.adhesion_model": "intermolecular", "heat.model": "zhou"}
    for sec in (HEAT, INTERFACE):
        for f in sec.fields:
            if f.kind not in ("float", "int"):
                continue
            for bound, excl, sign in ((f.min, f.min_exclusive, 1), (f.max, f.max_exclusive, -1)):
                if bound is None:
                    continue
                inside = bound + sign * (max(abs(bound), 1.0) * 1e-6 if excl else 0.0)
                inside = int(math.ceil(inside) if sign > 0 else math.floor(inside)) if f.kind == "int" else inside
                path = f"{sec.name}.{f.key}"
                try:
                    load_case("builtin:femto-tfc", {**base, path: inside})
                except ConfigError as e:   # (a rule between keys may still apply, e.g. two of A, Δγ, ε)
                    bounds = [p.message for p in e.problems if p.path == path and
                              any(w in p.message for w in ("range", "must be >", "must be <", "must be in"))]
                    assert not bounds, (path, inside, bounds)
                outside = bound - sign * (max(abs(bound), 1.0) * 1e-3 if not excl else 0.0)
                if f.kind == "int":
                    outside = int(bound - sign) if not excl else int(bound)
                with pytest.raises(ConfigError) as e:
                    load_case("builtin:femto-tfc", {**base, path: outside})
                msgs = [p.message for p in e.value.problems if p.path == path]
                assert msgs and "is out of range; allowed:" in msgs[0], (path, outside, msgs)
