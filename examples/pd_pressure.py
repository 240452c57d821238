"""A PD law with pressure feedback, written once in plain Python and compiled into hydftc's loop.

Run it compiled (``--backend compiled``, the default) or uncompiled (``--backend python``)::

    PYTHONPATH=examples hydftc run configs/paper_fig.toml --controller pd_pressure:pd_pressure

Each valve takes its joint's PD on the tracking error of the reference q_d(t), minus a feedback
``kf (P_L - low-passed P_L)`` of its load pressure P_L = P1 - P2, which damps the leg's hydraulic
mode (without it the HyQ leg's run diverges within a few ms). The gains are the config's
``[controller.params]``, else `DEFAULTS`.
"""

import numpy as np

from hydftc.controllers import law

#: Gains for the HyQ leg: kp [V/rad], kd [V s/rad], kf [V/Pa]; filter_time [s], the low-pass
#: time constant of the load pressure the feedback keeps.
DEFAULTS = {"kp": 200.0, "kd": 2.0, "kf": 5e-7, "filter_time": 0.05}


@law(
    state={"started": (), "previous": "n", "load": "n_v"},
    params={"kp": "n", "kd": "n", "kf": "n_v", "filter_time": ()},
    estimates={"matched": "load"},
)
def step(t, q, p1, p2, u, state, params, constants):
    """Write the commands u (n_v,) [V] at t [s] from q (n,) [rad], p1, p2 (n_v,) [Pa]."""
    first = state.started[0] == 0.0
    blend = -np.expm1(-constants.period / params.filter_time)  # low-pass weight per sample [-]
    for i in range(u.shape[0]):
        j = int(constants.valve_joint[i])
        angle = constants.omega[j] * t + constants.phase[j]
        q_d = constants.offset[j] + constants.amplitude[j] * np.sin(angle)
        q_d_dot = constants.amplitude[j] * constants.omega[j] * np.cos(angle)
        previous = q[j] if first else state.previous[j]
        rate = (q[j] - previous) / constants.period
        pd = params.kp[j] * (q_d - q[j]) + params.kd[j] * (q_d_dot - rate)
        pressure = p1[i] - p2[i]
        if first:
            state.load[i] = pressure
        u[i] = constants.valve_direction[i] * pd - params.kf[i] * (pressure - state.load[i])
        state.load[i] += blend * (pressure - state.load[i])
    for j in range(q.shape[0]):
        state.previous[j] = q[j]
    state.started[0] = 1.0


pd_pressure = step.with_params(**DEFAULTS)
