"""Experiments at scale: sweeps of missions on Dask, their metrics, the paper's model, reports.

Nothing here is imported by ``buzzpy run``: dask, pyarrow, pandas and
statsmodels are loaded only by ``buzzpy sweep`` and ``buzzpy report``.
"""
