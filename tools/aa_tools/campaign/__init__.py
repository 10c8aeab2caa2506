"""aa-campaign: sweeps and envelope maps of aa-sim runs on Dask (spec, runner, store, execution, report)."""
