"""Sweeps: many designs of one problem, on one machine or a Dask cluster.

The pipeline, in dependency order: :mod:`~certify.sweep.spec` (the sweep file),
:mod:`~certify.sweep.designs` (the designs it names), :mod:`~certify.sweep.engine`
(where chunks of designs are evaluated, by :func:`certify.batch.evaluate`),
:mod:`~certify.sweep.checkpoint` (finished chunks kept until the table is
written), :mod:`~certify.sweep.run` (:func:`run_sweep`),
:mod:`~certify.sweep.summary` and :mod:`~certify.sweep.plots` (what is printed
and drawn).
"""

from certify.sweep.run import SweepResult, run_sweep
from certify.sweep.spec import Sweep, load_sweep

__all__ = ["Sweep", "SweepResult", "load_sweep", "run_sweep"]
