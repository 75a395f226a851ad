"""Studies: many independent tuning runs, run stores with resume, executors (processes, Dask)."""
