"""The built-in controllers, built from a config: one backstepping law, four declared variants.

The paper's three (Section V.B): proposed, BC2 and BCA; beyond the paper: composite, the
proposed scheme with the matched observer kept on the residual of the identified leakage
(docs/reconfiguration.md). Each is a `Variant` in `VARIANTS`, keyed by its registry name
(`hydftc.controllers.names`): the variant, not the caller, says how the law's switching term s
is set and whether the identifier is warm-started at detection.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from hydftc.actuators.valve import ideal_valves
from hydftc.controllers.backstepping import (
    SWITCH_ALWAYS,
    SWITCH_COMPOSITE,
    SWITCH_NEVER,
    SWITCH_ON_DETECTION,
    BacksteppingLaw,
    BacksteppingParams,
    BacksteppingState,
    BacksteppingWork,
    backstepping_step,
)
from hydftc.controllers.base import Controller, ControllerContext, Estimates
from hydftc.controllers.names import BC2, BCA, COMPOSITE, PROPOSED
from hydftc.controllers.spool import make_spool_model
from hydftc.core.errors import ConfigError
from hydftc.core.schema import per_joint
from hydftc.estimators import (
    detector_state,
    eso_state,
    identifier_state,
    levant_state,
    make_detector,
    make_identifier,
    make_levant,
    make_matched_observer,
    make_mismatched_observer,
)
from hydftc.plant.parameters import make_workspace


@dataclass(frozen=True)
class Variant:
    """One registered configuration of the backstepping law.

    Attributes:
        name: Registry name (`hydftc.controllers.names`).
        switch: How the law sets s (`SWITCH_*` of `hydftc.controllers.backstepping`).
        warm_start: Whether C_t_hat starts at detection from -x5_hat / f3.
        paper: Whether the paper's Tables 3-6 report it.
        summary: One line for help texts.
    """

    name: str
    switch: int
    warm_start: bool
    paper: bool
    summary: str


#: The built-in controllers by registry name, in registration order.
VARIANTS = MappingProxyType({v.name: v for v in (
    Variant(PROPOSED, SWITCH_ON_DETECTION, False, True,
            "the paper's active FTC: s from the fault detector (26)"),
    Variant(BC2, SWITCH_NEVER, False, True,
            "backstepping with two disturbance observers, no identification (s = 0)"),
    Variant(BCA, SWITCH_ALWAYS, False, True,
            "backstepping with the mismatched observer and always-on identification (s = 1)"),
    Variant(COMPOSITE, SWITCH_COMPOSITE, True, False,
            "proposed without the reconfiguration jump: the matched observer stays in the loop"),
)})


#: Unit of a force rate (the detector's threshold) per actuator kind: x3 is a force or a torque.
RATE_UNITS = {"cylinder": "N/s", "rotary": "N m/s", "motor": "N m/s"}


#: Unit of the identifier gain Gamma, as `controller.identifier_gain` and `hydftc calibrate`
#: state it for every actuator kind.
GAIN_UNITS = dict.fromkeys(RATE_UNITS, "m^6/(N^2 Pa s)")


def per_valve(context: ControllerContext, key: str, units: dict[str, str]) -> np.ndarray:
    """``controller.<key>``, one value for all valves or one per valve, as an (n_v,) array.

    The observers, the detector and the identifier run per valve (`Robot.valve_actuators`): per
    cylinder where a cylinder has a valve of its own, per group for a valve group.

    Raises:
        ConfigError: If a list does not have one value per valve (the message lists the valves,
            a group with its cylinders, and their units).
    """
    robot = context.robot
    valves = robot.valve_actuators
    values = np.atleast_1d(np.asarray(context.settings[key], dtype=float))
    if values.size not in (1, len(valves)):
        labels = robot.valve_groups.labels(robot.all_actuators)
        listed = ", ".join(f"{label} [{units[a.kind]}]"
                           for label, a in zip(labels, valves, strict=True))
        raise ConfigError(
            f"controller.{key} has {values.size} values; allowed one, or one per valve "
            f"({len(valves)}): {listed}"
        )
    return np.broadcast_to(values, (len(valves),)).copy()


def detection_thresholds(context: ControllerContext) -> np.ndarray:
    """The detection threshold rho per valve (n_v,) [N/s cylinder, N m/s rotary actuator].

    ``controller.detection_threshold`` is one value for all valves or one per valve
    (`per_valve`).
    """
    return per_valve(context, "detection_threshold", RATE_UNITS)


def per_joint_of_valve(context: ControllerContext, key: str, value) -> np.ndarray:
    """A per-joint setting (`per_joint`, n values) taken by each valve from its joint (n_v,).

    The force step's gains are per joint in the config; a joint's valves (a valve each,
    n_v > n) share its value (docs/assumptions.md A113). With one valve per joint, valve i is
    on joint i and this is `per_joint` itself.
    """
    robot = context.robot
    values = per_joint(key, value, robot.n)  # (n,)
    return values[[valve.joint_index for valve in robot.valve_actuators]]


def law_params(context: ControllerContext, switch: int) -> BacksteppingParams:
    """Assemble the backstepping law's parameters from the `[controller]` settings."""
    s = context.settings
    n = context.robot.n
    period = context.period

    def joints(key: str, value) -> np.ndarray:  # (n,)
        return per_joint(key, value, n)

    def valves(key: str, value) -> np.ndarray:  # (n_v,)
        return per_joint_of_valve(context, key, value)

    def differentiator(key: str, per):
        d = s[key]
        return make_levant(d["order"], per(f"controller.{key}.lipschitz", d["lipschitz"]))

    return BacksteppingParams(
        model=context.model,
        reference=context.reference,
        k1=per_joint("controller.k1", s["k1"], n),
        k2=per_joint("controller.k2", s["k2"], n),
        k3=valves("controller.k3", s["k3"]),
        switch=switch,
        period=period,
        min_authority=float(s["min_authority"]),
        rate_differentiator=differentiator("rate_differentiator", joints),
        force_differentiator=differentiator("force_differentiator", valves),
        alpha2_differentiator=differentiator("alpha2_differentiator", valves),
        mismatched=make_mismatched_observer(
            per_joint("controller.mismatched_bandwidth", s["mismatched_bandwidth"], n), period
        ),
        matched=make_matched_observer(
            valves("controller.matched_bandwidth", s["matched_bandwidth"]), period
        ),
        identifier=make_identifier(
            per_valve(context, "identifier_gain", GAIN_UNITS), period,
            c_max=float(s["leakage_max"]),
        ),
        detector=make_detector(
            detection_thresholds(context), period,
            ignore_until=float(s["detection_ignore_until"]),
            hold_time=float(s["detection_hold_time"]),
        ),
        spool=make_spool_model(
            s["valve_model"],
            context.valves if context.valves is not None
            else ideal_valves(len(context.robot.valve_actuators)),
            period,
        ),
    )


def law_state(params: BacksteppingParams, n: int) -> BacksteppingState:
    """Fresh state of the law for n joints (initialised on its first sample)."""
    zeros, valves = np.zeros(n), np.zeros(params.k3.shape[0])  # (n,), (n_v,)
    return BacksteppingState(
        rate=levant_state(params.rate_differentiator, zeros),
        force_rate=levant_state(params.force_differentiator, valves),
        alpha2_rate=levant_state(params.alpha2_differentiator, valves),
        mismatched=eso_state(params.mismatched, zeros),
        matched=eso_state(params.matched, valves),
        leakage=identifier_state(params.identifier),
        detector=detector_state(valves.shape[0]),
        switch=valves.copy(),
        spool=valves.copy(),
        started=np.zeros(1),
    )


#: The law's scratch arrays with one entry per valve; the others have one per joint.
VALVE_WORK = ("force", "p1", "p2", "motion", "regressor", "nominal_rate", "matched_input",
              "alpha2")


def law_work(params: BacksteppingParams, n: int) -> BacksteppingWork:
    """Scratch arrays of the law for n joints (and the valves of `params.k3`)."""
    n_v = params.k3.shape[0]
    return BacksteppingWork(
        plant=make_workspace(params.model),
        **{name: np.zeros(n_v if name in VALVE_WORK else n)
           for name in BacksteppingWork._fields[1:-1]},
        matrix=np.zeros((n, n)),
    )


class BacksteppingController(Controller):
    """Backstepping law (28)-(32) with observers (19), (21), identifier (24), detector (26).

    Args:
        context: What the factory was given.
        variant: Which configuration of the law (`VARIANTS`), or its registry name.
    """

    def __init__(self, context: ControllerContext, variant: Variant | str) -> None:
        self.variant = VARIANTS[variant] if isinstance(variant, str) else variant
        self.n = context.robot.n
        self.params = law_params(context, self.variant.switch)._replace(
            warm_start=self.variant.warm_start)
        self.work = law_work(self.params, self.n)
        self.reset()

    def reset(self) -> None:
        """Forget everything learnt; the next sample initialises the estimators."""
        self.state = law_state(self.params, self.n)

    def step(self, t: float, q: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
        """Valve voltages (n_v,) [V] for the sample at t [s]."""
        u = np.zeros(self.params.k3.shape[0])
        backstepping_step(
            self.params, self.state, self.work, float(t), np.ascontiguousarray(q, float),
            np.ascontiguousarray(p1, float), np.ascontiguousarray(p2, float), u,
        )
        return u

    def estimates(self) -> Estimates:
        """Current x4_hat, x5_hat, C_t_hat and s."""
        st = self.state
        return Estimates(
            st.mismatched[:, 2].copy(), st.matched[:, 1].copy(), st.leakage.copy(),
            st.switch.copy(),
        )

    def compiled(self) -> BacksteppingLaw:
        """The law for the compiled loop, its estimates declared as views of its state."""
        return BacksteppingLaw(self.params, self.state, self.work)


def proposed(context: ControllerContext) -> Controller:
    """The paper's active FTC: s from the fault detector (26)."""
    return BacksteppingController(context, VARIANTS[PROPOSED])


def bc2(context: ControllerContext) -> Controller:
    """Backstepping with two disturbance observers, no identification (s = 0)."""
    return BacksteppingController(context, VARIANTS[BC2])


def bca(context: ControllerContext) -> Controller:
    """Backstepping with the mismatched observer and always-on identification (s = 1)."""
    return BacksteppingController(context, VARIANTS[BCA])


def composite(context: ControllerContext) -> Controller:
    """Proposed FTC without the reconfiguration jump: the matched observer stays in the loop.

    s from the fault detector (26) as in `proposed`; after detection the identifier's
    s f3 C_t_hat enters the matched observer's model and the law, and the observer estimates and
    rejects only the residual the identified leakage leaves. The transfer is conditioned: at
    detection C_t_hat starts from -x5_hat / f3 and r_hat from x5_hat + f3 C_t_hat, so the applied
    compensation is continuous and the identifier starts near the leakage
    (docs/reconfiguration.md).
    """
    return BacksteppingController(context, VARIANTS[COMPOSITE])
