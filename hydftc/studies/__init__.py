"""Many runs: comparisons, sweeps and the fault catalogue, calibration, the convergence study.

Owns the comparison of controllers on one scenario, its reproduction document and figures
(`comparison`), the study files and their execution (`sweep`), the calibration of thresholds
and gains for a robot (`calibration`), and the step-size study with its stiffness estimate
(`convergence`, `stiffness`). May import the layers up to `results`.
"""
