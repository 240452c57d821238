"""Time profiles of scenario elements (faults, loads): none, step, ramp, exponential.

Intermittent and drift profiles of faults are evaluated by `hydftc.faults.table`.
"""

from __future__ import annotations

import numpy as np

from hydftc.compiler.jit import per_sample_inline

PROFILE_NONE = 0
PROFILE_STEP = 1
PROFILE_RAMP = 2
PROFILE_EXPONENTIAL = 3
PROFILE_INTERMITTENT = 4  # evaluated by hydftc.faults.table (on/off, seeded)
PROFILE_DRIFT = 5  # magnitude * (t - onset): a sensor drift (hydftc.faults.table)

PROFILE_CODES = {
    "none": PROFILE_NONE,
    "step": PROFILE_STEP,
    "ramp": PROFILE_RAMP,
    "exponential": PROFILE_EXPONENTIAL,
    "intermittent": PROFILE_INTERMITTENT,
    "drift": PROFILE_DRIFT,
}


# For x > 40, exp(-x) < 4.3e-18 is below half the spacing of doubles under 1 (2^-54 = 5.6e-17),
# so 1 - exp(-x) rounds to exactly 1.0 and final * 1.0 is final: the same value, without the exp.
SATURATED_EXPONENT = 40.0


@per_sample_inline
def profile_value(kind: int, onset: float, final: float, rate: float, t: float) -> float:
    """Value of a profile at time t (in the unit of `final`).

    Args:
        kind: One of PROFILE_NONE, PROFILE_STEP, PROFILE_RAMP, PROFILE_EXPONENTIAL.
        onset: Start time [s]; the value is 0 before it.
        final: Value reached (step, ramp) or approached (exponential).
        rate: Ramp: 1/duration [1/s]; exponential: rate of 1 - exp(-rate (t - onset)) [1/s].
        t: Time [s].
    """
    if kind == PROFILE_NONE or t < onset:
        return 0.0
    elapsed = t - onset
    if kind == PROFILE_STEP:
        return final
    if kind == PROFILE_RAMP:
        return final * min(1.0, rate * elapsed)
    exponent = rate * elapsed
    if exponent > SATURATED_EXPONENT:  # 1 - exp(-x) rounds to exactly 1.0: skip the exp
        return final
    return final * (1.0 - np.exp(-exponent))
