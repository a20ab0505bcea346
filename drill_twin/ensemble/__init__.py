"""What-if ensembles: sweeps of the twin over scene keys (full grid or Latin hypercube) run on Dask,
per-point stick-slip metrics, the map table, heat maps, and operating windows / advisory setpoints."""
