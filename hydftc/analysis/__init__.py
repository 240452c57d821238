"""What a run measures: the paper's metrics, transient responses and the reproduction tables.

Owns the metrics of one run (`metrics`, `transient`), the paper's published values (`paper`),
the tables beside them (`report`) and the targets beyond the paper (`targets`, `beyond`). Works on
a `Trace` and its config, never on a `RunResult`; may import the layers up to `simulation`.
"""
