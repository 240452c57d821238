"""One run, simulated or loaded: `RunResult`, `simulate`, `load_run` and the HDF5 record format.

A `RunResult` offers the run's metrics, tables and figures, so this layer sits above `analysis`
and `visualisation`; the record format (`record`) reads and writes plain data. May import the
layers up to `visualisation`.
"""
