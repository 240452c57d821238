"""`residual_bank`: structured residuals plus a windowed bank of fault hypotheses.

The isolating diagnoser (docs/diagnosis.md). Offline over a recorded run (numpy), causal in
every step, so that it can later run in the loop:

1. Residuals r_A, r_B per valve and r_F per joint (`hydftc.diagnosers.residuals`), from the
   measurements through one causal state-variable filter, at `residual_rate`.
2. Their noise scale: the same pipeline on the measurements plus the stated sensor noise
   (`position_noise`, `pressure_noise`, seeded) less the pipeline on the measurements: the
   residuals' healthy statistics under that noise model, per channel and window.
3. Every `step` seconds, over the last `window` seconds, normalised by that scale: the
   bounded model-uncertainty nuisance (valve gain within `gain_tolerance`, bulk modulus within
   `bulk_modulus_tolerance`, each joint's inertial terms within `mass_tolerance`: the declared
   model uncertainty, A134) is fitted and removed; a channel whose mean square is still above
   `detection_factor`^2 (the noise alone gives about 1) detects a fault.
4. Signal checks for what no direction describes: a sensor whose samples stop changing
   over the last STUCK_TIME (stuck), a sensor whose sample-to-sample noise exceeds
   `noise_factor` times the stated noise (a noise burst).
5. Otherwise every hypothesis of the bank (`hydftc.diagnosers.hypotheses`) is fitted alone
   (with the nuisance); the best is the verdict if it explains at least `explained_min` of the
   energy and beats the best hypothesis of any other (type, location) by `margin_min`, else the
   verdict is "unknown".
6. A verdict holding over `confirm_windows` consecutive windows becomes an alarm (a new alarm
   each time the confirmed verdict changes).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydftc.core.schema import Field, nonnegative, positive
from hydftc.diagnosers.base import (
    UNKNOWN,
    Alarm,
    Diagnoser,
    DiagnoserContext,
    Measurements,
    check_measurements,
)
from hydftc.diagnosers.hypotheses import (
    FACTORIES,
    Hypothesis,
    Pipeline,
    WindowFit,
    fit_window,
    gain_nuisance,
    model_nuisance,
    nuisance_bounds,
)
from hydftc.diagnosers.online_bank import OnlineBank, online_bank
from hydftc.diagnosers.residuals import residual_model
from hydftc.diagnosers.state_variable_filter import make_filter, sample_period

#: Stated noise model (standard deviations): the position and pressure noise of the issue's
#: evaluation (docs/diagnosis.md), close to HyQ's encoders and pressure transducers.
POSITION_NOISE = 1.0e-4  # [rad]
PRESSURE_NOISE = 2.0e4  # [Pa]
#: Stated model uncertainty (diagnosis notes, adaptive robust detection): valve flow gain
#: within +-15 %, bulk modulus within +-30 %, link masses within +-25 % of nominal [-].
GAIN_TOLERANCE = 0.15
BULK_MODULUS_TOLERANCE = 0.3
MASS_TOLERANCE = 0.25
#: Decision constants of the diagnosis notes' logic (Blanke et al.; Gayaka & Yao 2008): a
#: hypothesis is accepted if it explains at least 90 % of the residual energy above noise and
#: beats the best other (type, location) by 0.2 of it; otherwise the answer is "unknown".
EXPLAINED_MIN = 0.9
MARGIN_MIN = 0.2
#: A runner-up closer than MARGIN_MIN is still rejected when it leaves at least LEFTOVER_RATIO
#: times the best's leftover energy and at least LEFTOVER_MIN times the stated noise's energy
#: over the window: at a high signal-to-noise ratio a few per cent of unexplained fault energy
#: are far above the noise (the notes' margin was set at a signal-to-noise ratio of ~35; the
#: healthy model error of these residuals is about the stated noise, hence the ratio).
LEFTOVER_RATIO = 10.0
LEFTOVER_MIN = 1.0
#: A channel detects when its windowed RMS after the nuisance exceeds 3x the stated noise's.
DETECTION_FACTOR = 3.0
#: A sensor burst: sample-to-sample noise above 5x the stated noise (3x the stated noise is a
#: noisy but healthy sensor in the false-alarm study).
NOISE_FACTOR = 5.0
#: A stuck sensor: its samples exactly equal over the last STUCK_TIME of the window (a sensor
#: with noise, or a moving joint's, never repeats a sample; 100 samples at 5 kHz).
STUCK_TIME = 0.02  # [s]
#: State-variable filter: third order (q'' needed), 25 Hz: above the references (<= 1 Hz) and
#: their harmonics, below the pressure noise's band.
FILTER_ORDER = 3
FILTER_BANDWIDTH = 2.0 * math.pi * 25.0  # [rad/s]
#: Smallest noise scale of a channel (a noise-free run) [m^3/s, N m, Pa]: 1/700 of the smallest
#: catalogue leak flow, a millinewton metre, a kilopascal.
FLOW_FLOOR, TORQUE_FLOOR, PRESSURE_FLOOR = 1.0e-9, 1.0e-3, 1.0e3
#: Consecutive windows a verdict must hold (windows overlap: 3 of 0.5 s every 0.1 s span 0.7 s).
CONFIRM_WINDOWS = 3
#: Var of a second difference of white noise / its variance [-] (1 + 4 + 1).
SECOND_DIFFERENCE_GAIN = 6.0


#: Blocks the run's own noise is estimated over (the median of their estimates) [s].
NOISE_BLOCK = 0.1


def measured_noise(y: np.ndarray, time: np.ndarray) -> np.ndarray:
    """Each column's white-noise standard deviation (k,), from its second differences.

    The median over blocks of NOISE_BLOCK of sqrt(mean(d2^2) / 6): the motion's own second
    difference is far below the sensors' noise at the controller rate, and the median ignores
    bursts covering less than half of the run (docs/assumptions.md A133).
    """
    period = float(time[1] - time[0])
    block = max(3, round(NOISE_BLOCK / period))
    d2 = np.diff(y, 2, axis=0)  # (N - 2, k)
    blocks = max(1, d2.shape[0] // block)
    parts = d2[: blocks * block].reshape(blocks, -1, d2.shape[1]) if d2.shape[0] >= block \
        else d2[None]
    return np.median(np.sqrt(np.mean(parts**2, axis=1) / SECOND_DIFFERENCE_GAIN), axis=0)


class Verdict(NamedTuple):
    """One window's answer: type, location, mode, magnitude, explained, runner-up."""

    fault_type: str
    location: str
    mode: str
    magnitude: float
    explained: float
    runner_up: str
    runner_up_explained: float

    @property
    def key(self) -> tuple[str, str, str]:
        """What must hold over the confirming windows."""
        return self.fault_type, self.location, self.mode


class ResidualBank(Diagnoser):
    """Isolating diagnoser: structured residuals and a hypothesis bank (module docstring)."""

    name = "residual_bank"
    description = "structured residuals r_A, r_B, r_F and a windowed least-squares hypothesis bank"
    parameters = {
        "filter_bandwidth": positive("rad/s", FILTER_BANDWIDTH),
        "residual_rate": positive("Hz", 500.0),
        "window": positive("s", 0.5),
        "step": positive("s", 0.1),
        "start": nonnegative("s", 0.5),
        "position_noise": nonnegative("rad", POSITION_NOISE),
        "pressure_noise": nonnegative("Pa", PRESSURE_NOISE),
        "gain_tolerance": Field("float", GAIN_TOLERANCE, "-", 0.0, 1.0),
        "bulk_modulus_tolerance": Field("float", BULK_MODULUS_TOLERANCE, "-", 0.0, 0.9),
        "mass_tolerance": Field("float", MASS_TOLERANCE, "-", 0.0, 1.0),
        "detection_factor": positive("-", DETECTION_FACTOR),
        "noise_factor": positive("-", NOISE_FACTOR),
        "explained_min": Field("float", EXPLAINED_MIN, "-", 0.0, 1.0),
        "margin_min": Field("float", MARGIN_MIN, "-", 0.0, 1.0),
        "confirm_windows": Field("int", CONFIRM_WINDOWS, "", 1, 100),
        "force_balance": Field("bool", True),
        "load_force": Field("floats", [0.0, 0.0, 0.0], "N", length=3),
        "load_rate": nonnegative("1/s", 0.0),
        "friction": Field("bool", True),
        "joint_velocity_scale": positive("rad/s", 1.0),
        "actuator_velocity_scale": positive("m/s", 1.0),
        "orifice_transition": positive("Pa", 1.0e4),
        "seed": Field("int", 0, "", 0, 2**32 - 1),
    }

    def compiled(self, context: DiagnoserContext) -> OnlineBank:
        """The online form for the compiled loop (`hydftc.diagnosers.online_bank`)."""
        return online_bank(context.robot, context.model, context.period, self.params)

    def analyse(self, measurements: Measurements) -> Analysis:
        """Residuals, noise scales, hypotheses and the per-window fits (for reports, tests)."""
        p = self.params
        meas = check_measurements(measurements, self.robot)
        period = sample_period(meas.time)
        stride = max(1, round(1.0 / (p["residual_rate"] * period)))
        rows = np.arange(0, meas.time.size, stride)
        model = residual_model(self.robot, p["orifice_transition"], p["friction"],
                               p["joint_velocity_scale"], p["actuator_velocity_scale"],
                               np.asarray(p["load_force"]), p["load_rate"])
        filt = make_filter(p["filter_bandwidth"], FILTER_ORDER, period)
        pipe = Pipeline(self.robot, model, filt, meas, rows, p["force_balance"])
        hypotheses = [h for factory in FACTORIES for h in factory(pipe)]
        nuisance = np.concatenate([gain_nuisance(pipe), model_nuisance(pipe)], axis=-1)
        bounds = nuisance_bounds(len(self.robot.valve_actuators), self.robot.n,
                                 p["gain_tolerance"], p["bulk_modulus_tolerance"],
                                 p["mass_tolerance"])
        return Analysis(pipe, hypotheses, nuisance, self._noise_scale(pipe), bounds)

    def _noise_scale(self, pipe: Pipeline) -> np.ndarray:
        """The noise's residual per row and channel (R, C), from a seeded noise draw.

        Each sensor's noise is the stated one, or the run's own where that is larger
        (`measured_noise`: a noisier machine than stated is not a fault).
        """
        meas, p = pipe.meas, self.params
        rng = np.random.default_rng(p["seed"])

        def draw(y: np.ndarray, stated: float) -> np.ndarray:
            std = np.maximum(stated, measured_noise(y, meas.time))  # (k,)
            return y + rng.normal(0.0, 1.0, y.shape) * std[None, :]

        noisy = meas._replace(
            q=draw(meas.q, p["position_noise"]), p1=draw(meas.p1, p["pressure_noise"]),
            p2=draw(meas.p2, p["pressure_noise"]),
            supply_pressure=None if meas.supply_pressure is None
            else draw(meas.supply_pressure, p["pressure_noise"]),
        )
        return pipe.rerun(noisy) - pipe.stacked(pipe.base)

    def diagnose(self, measurements: Measurements) -> tuple[Alarm, ...]:
        """Alarms over the run, in time order (module docstring)."""
        analysis = self.analyse(measurements)
        alarms: list[Alarm] = []
        streak: list[Verdict] = []
        last: tuple[str, str, str] | None = None
        for end, verdict in self.verdicts(analysis):
            if verdict is None:
                streak = []
                continue
            streak = [v for v in streak if v.key == verdict.key] + [verdict]
            if len(streak) >= self.params["confirm_windows"] and verdict.key != last:
                last = verdict.key
                alarms.append(Alarm(end, verdict.fault_type, verdict.location,
                                    verdict.magnitude, verdict.explained, verdict.runner_up,
                                    verdict.runner_up_explained, verdict.mode))
        return tuple(alarms)

    def verdicts(self, analysis: Analysis) -> list[tuple[float, Verdict | None]]:
        """(window end [s], verdict or None for healthy) for every window."""
        p, pipe = self.params, analysis.pipeline
        time = pipe.base.time
        z_all = pipe.stacked(pipe.base)
        floors = self._floors(pipe)
        out: list[tuple[float, Verdict | None]] = []
        width = max(2, round(p["window"] * p["residual_rate"]))
        hop = max(1, round(p["step"] * p["residual_rate"]))
        first = int(np.searchsorted(time, p["start"])) + width
        for end in range(first, time.size + 1, hop):
            w = slice(end - width, end)
            scale = np.maximum(np.sqrt(np.mean(analysis.noise[w] ** 2, axis=0)), floors)
            fit = fit_window(z_all[w] / scale,
                             [h.direction[w] / scale for h in analysis.hypotheses],
                             analysis.nuisance[w] / scale[None, :, None],
                             analysis.bounds, analysis.hypotheses)
            raw = pipe.rows[w.start], pipe.rows[end - 1] + 1
            out.append((float(time[end - 1]), self._verdict(analysis, fit, raw)))
        return out

    def _floors(self, pipe: Pipeline) -> np.ndarray:
        n, n_v = self.robot.n, len(self.robot.valve_actuators)
        floors = [FLOW_FLOOR] * (2 * n_v) + ([TORQUE_FLOOR] * n if pipe.force else [])
        return np.array(floors + ([PRESSURE_FLOOR] * n_v
                                  if pipe.meas.supply_pressure is not None else []))

    def _verdict(self, analysis: Analysis, fit: WindowFit, raw: tuple[int, int]) \
            -> Verdict | None:
        """The window's verdict from its fit and the raw samples [raw[0], raw[1])."""
        p = self.params
        checked = self._signal_check(analysis.pipeline.meas, slice(*raw))
        if checked is not None:
            return checked
        if not np.any(fit.unexplained > p["detection_factor"] ** 2):
            return None
        hyps = analysis.hypotheses
        order = np.argsort(-fit.explained)
        best = hyps[order[0]]
        others = [k for k in order[1:] if (hyps[k].fault_type, hyps[k].location)
                  != (best.fault_type, best.location)]
        runner = hyps[others[0]] if others else None
        second = float(fit.explained[others[0]]) if others else -math.inf
        explained = float(fit.explained[order[0]])
        runner_label = runner.label if runner is not None else ""
        separated = explained - second >= p["margin_min"] or (
            others and fit.leftover[others[0]] >= LEFTOVER_MIN
            and fit.leftover[others[0]] >= LEFTOVER_RATIO * fit.leftover[order[0]])
        if explained < p["explained_min"] or not separated:
            return Verdict(UNKNOWN, "", "", math.nan, explained, runner_label, second)
        return Verdict(best.fault_type, best.location, best.mode,
                       best.magnitude(float(fit.parameters[order[0]])), explained,
                       runner_label, second)

    def _signal_check(self, meas: Measurements, raw: slice) -> Verdict | None:
        """Stuck or noise-burst sensors over the raw samples of the window."""
        p = self.params
        robot = self.robot
        sensors = [("position_sensor", j, meas.q[raw, k], p["position_noise"])
                   for k, j in enumerate(robot.joint_names)]
        for field, chamber in (("p1", "cap"), ("p2", "rod")):
            sensors += [("pressure_sensor", f"{spec.name} {chamber}",
                         getattr(meas, field)[raw, i], p["pressure_noise"])
                        for i, spec in enumerate(robot.valve_actuators)]
        period = float(meas.time[1] - meas.time[0])
        recent = max(2, round(STUCK_TIME / period))
        if meas.supply_pressure is not None:  # a constant signal: stuck once it stops moving
            sensors += [("supply_sensor", spec.name, meas.supply_pressure[raw, i],
                         p["pressure_noise"]) for i, spec in enumerate(robot.valve_actuators)]
        for fault_type, location, y, std in sensors:
            frozen = y.size >= recent and np.all(y[-recent:] == y[-1])
            if frozen and (fault_type != "supply_sensor" or np.any(y[:-recent] != y[-1])):
                return Verdict(fault_type, location, "stuck", math.nan, 1.0, "", math.nan)
            if std > 0.0 and y.size > 2 and fault_type != "supply_sensor":  # no noise mode
                sigma = math.sqrt(np.mean(np.diff(y, 2) ** 2) / SECOND_DIFFERENCE_GAIN)
                if sigma > p["noise_factor"] * std:
                    extra = math.sqrt(max(sigma**2 - std**2, 0.0))
                    return Verdict(fault_type, location, "noise", extra,
                                   1.0 - (std / sigma) ** 2, "", math.nan)
        return None


class Analysis(NamedTuple):
    """What `ResidualBank.analyse` computed once per run.

    Attributes:
        pipeline: The residual pipeline (its base residuals at the rows).
        hypotheses: The bank.
        nuisance: The model-uncertainty nuisance directions (R, C, 2 n_v + n): valve gains,
            bulk moduli, joints' inertial terms (`hydftc.diagnosers.hypotheses`).
        noise: The stated noise's residual (R, C).
    """

    pipeline: Pipeline
    hypotheses: list[Hypothesis]
    nuisance: np.ndarray
    noise: np.ndarray
    bounds: tuple[np.ndarray, np.ndarray]  # the nuisance's (lower, upper) (2 n_v + n,)

