"""Parameter sweeps over workflow configurations (``tfc sweep``; reference: ``docs/sweeps.md``).

A sweep runs one workflow (:func:`tfc.workflows.base.run_workflow`) per point of a cartesian
product of axes and zipped axis groups, on an engine: in-process ``serial``, a local
``process`` pool, or ``dask`` distributed. Finished cases are cached by the hash of their
resolved workflow document, so re-running a sweep (or resuming a killed one) only runs what is
missing. The sweep's own run record holds a table (CSV, netCDF-3, JSON) and comparison plots.

>>> from tfc.sweep import run_sweep                     # doctest: +SKIP
>>> res = run_sweep("rpm.toml", engine="process", jobs=4)
>>> res.counts, res.column("touchdown_power_mW")
"""
from .core import SweepCaseFailed, SweepResult, run_sweep
from ..workflows.engines import ENGINES, make_engine
from .spec import Axis, Dimension, SweepPoint, SweepSpec, load_sweep
from .table import read_netcdf

__all__ = ["ENGINES", "Axis", "Dimension", "SweepCaseFailed", "SweepPoint", "SweepResult", "SweepSpec", "load_sweep",
           "make_engine", "read_netcdf", "run_sweep"]
