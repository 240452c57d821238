"""The plant's hot path specialised to one robot: generated, compiled, disk-cached kernels.

Every plant-derivative evaluation needs M(q), C(q, v) v + G(q), the actuator coordinates c(q),
J_a(q) = dc/dq, the end effector's Jacobian, and then the hydraulics. The generic numba kernels
(`hydftc.model.tree_dynamics`, `hydftc.plant.geometry`, `derivative_from_kinematics`) do this for
any robot; at n = 2 most of their time goes to loops, array traffic and multiplications by the
zeros and ones of the robot's axes and placements. This module traces those same kernels once per
robot (`hydftc.compiler.tracer`) into straight-line code with the robot's geometry and inertias
folded in. The result is bit-identical to the generic kernels (tested) and several times faster.

Two kernels, both numba ``cfunc``s taking float64 pointers:

- ``kinematics(q, v, out)``: the rigid-body terms and actuator geometry, laid out as
  `kinematics_layout` (for the controller's nominal model and the recorded true disturbances);
- ``derivative(x, u, time_terms, parameters, out)``: the whole dx/dt (4n,) at state x (4n,),
  command u (n,), the time terms (force (3), plant fault channels (C, n), matched (n)) and the
  runtime parameters. A fault channel no fault of the plant acts on is traced as its constant
  identity, so it is folded out: the kernel holds the arithmetic of the faults it has.

The hydraulic and friction parameters are not folded in but read from `parameters`
(`parameter_vector`), so the truth and the nominal model of one robot, and every point of a sweep
over those parameters, share one kernel. The kernels' sources are generated, cached on disk and
compiled by `hydftc.compiler.cfuncs` (a robot's kernels compile once per machine).

`compile_plant` is the one function that makes a compiled plant (`PlantParams`) from a pure
`PlantDescription`: it holds the kernels' addresses, which compiled code calls through
`hydftc.compiler.pointers`, so the closed loop is compiled (and cached) once for every robot.
An address is valid in one process only, which is why a compiled plant is neither pickled nor
changed (`PlantParams`).
"""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np

from hydftc.compiler.cfuncs import cfunc_source, load_kernel, traced_source
from hydftc.compiler.pointers import call_from_python
from hydftc.compiler.tracer import Tape, pure_python, scratch_like, store_lines, symbolic_array
from hydftc.faults.table import active_plant_channels
from hydftc.model.tree_dynamics import (
    RigidBodyWorkspace,
    make_rigid_body_workspace,
    rigid_body_terms_ws,
)
from hydftc.plant.dynamics import derivative_from_kinematics
from hydftc.plant.geometry import actuator_geometry, valve_geometry
from hydftc.plant.parameters import (
    PlantDescription,
    PlantParams,
    PlantWorkspace,
    joint_count,
    kinematics_layout,
    kinematics_shapes,
    layout_size,
    layout_views,
    make_workspace,
    plant_state_size,
    time_term_shapes,
)
from hydftc.scenario.contact import contact_count

# Runtime parameters of the derivative kernel: (part of PlantDescription, fields). Anything else the
# traced code reads is folded in as a constant (and so part of the kernel's source and hash).
# The valves' fields are those of their valve, supply and oil; the cylinders' those of their
# pistons, chambers and end stops (`hydftc.plant.dynamics.derivative_from_kinematics`).
PARAMETER_FIELDS = (
    ("actuators", ("valve_gain", "supply_pressure", "return_pressure", "bulk_modulus",
                   "leakage_nominal")),
    ("cylinders", ("area_cap", "area_rod", "mid_length", "volume_cap", "volume_rod",
                   "stroke_min", "stroke_max", "end_stop_stiffness", "end_stop_damping")),
    ("disturbances", ("joint_viscous", "joint_coulomb", "joint_velocity_scale",
                      "actuator_viscous", "actuator_coulomb", "actuator_velocity_scale",
                      "matched_to_p1", "matched_to_p2")),
    ("plant", ("orifice_transition", "vapour_pressure", "cavitation_band", "air_fraction")),
)


def compile_plant(description: PlantDescription) -> PlantParams:
    """The compiled plant of `description`: its kernels' addresses and runtime parameters.

    The kernels are generated (or found in the cache) and compiled (or loaded). The only maker
    of a `PlantParams`: the same description gives the same kernels (and, in one process, the
    same addresses); from the disk caches (the traced sources included, `traced_source`) this
    takes a few milliseconds.
    """
    inputs = pickle.dumps(description, protocol=pickle.HIGHEST_PROTOCOL)
    kinematics = load_kernel("kinematics", traced_source(
        "kinematics", inputs, lambda: kinematics_source(description)))
    derivative = load_kernel("derivative", traced_source(
        "derivative", inputs, lambda: derivative_source(description)))
    return PlantParams(
        actuators=description.actuators, cylinders=description.cylinders,
        disturbances=description.disturbances,
        orifice_transition=description.orifice_transition,
        pressure_tolerance=description.pressure_tolerance,
        vapour_pressure=description.vapour_pressure,
        cavitation_band=description.cavitation_band, air_fraction=description.air_fraction,
        valve=description.valve, supply=description.supply,
        stop_at_limit=description.stop_at_limit, kinematics=kinematics.address,
        derivative=derivative.address, parameters=parameter_vector(description),
        contacts=description.contacts,
    )


# --- tracing ----------------------------------------------------------------------------------


def _trace_kinematics(
    params: PlantDescription, q: np.ndarray, v: np.ndarray
) -> dict[str, np.ndarray]:
    """Run the generic tree passes and actuator geometry on symbolic q, v.

    Returns:
        The traced parts of the kinematics output (object arrays of symbols), named and ordered
        as `kinematics_shapes`.
    """
    tree, cyl = params.tree, params.cylinders
    n, nf, n_a = q.shape[0], tree.frame_joint.shape[0], cyl.kind.shape[0]
    n_v = params.actuators.kind.shape[0]
    contacts = params.contacts.frame  # (k,) tree-frame indices
    # only the shapes matter: the Python body (compiling the allocator took 2.5 s of a cold start;
    # under NUMBA_DISABLE_JIT=1 the function is its Python body already)
    zeros = getattr(make_rigid_body_workspace, "py_func", make_rigid_body_workspace)(tree)
    workspace = RigidBodyWorkspace(*(scratch_like(a) for a in zeros))
    mass, bias = scratch_like(np.zeros((n, n))), scratch_like(np.zeros(n))
    positions, jacobians = scratch_like(np.zeros((nf, 3))), scratch_like(np.zeros((nf, 3, n)))
    length, jacobian = scratch_like(np.zeros(n_v)), scratch_like(np.zeros((n_v, n)))
    lengths, rows = scratch_like(np.zeros(n_a)), scratch_like(np.zeros((n_a, n)))
    pure_python(rigid_body_terms_ws)(tree, workspace, q, v, mass, bias, positions, jacobians)
    pure_python(actuator_geometry)(
        cyl.kind, cyl.joint, params.base_frame, params.rod_frame, cyl.linkage, q, positions,
        jacobians, lengths, rows,
    )
    pure_python(valve_geometry)(params.valve_of, params.valve_weight, lengths, rows, length,
                                jacobian)
    traced = dict(mass=mass, bias=bias, length=length, jacobian=jacobian,
                  end_effector_jacobian=jacobians[params.end_effector_frame],
                  cylinder_length=lengths, cylinder_jacobian=rows,
                  contact_position=positions[contacts].reshape(contacts.shape[0], 3),
                  contact_jacobian=jacobians[contacts].reshape(contacts.shape[0], 3, n))
    return {name: traced[name] for name in kinematics_shapes(n, n_a, n_v, contacts.shape[0])}


def kinematics_source(params: PlantDescription) -> str:
    """Python source of the plant's kinematics kernel, ``kernel(q, v, out)``."""
    n = joint_count(params)
    tape = Tape()
    terms = _trace_kinematics(params, symbolic_array(tape, "q", n), symbolic_array(tape, "v", n))
    outputs = [value for block in terms.values() for value in block.ravel()]
    return _source("kinematics", n, "q, v, out", store_lines(tape, "out", outputs))


def derivative_source(params: PlantDescription) -> str:
    """Python source of the plant's derivative kernel, ``kernel(x, u, tt, p, out)``."""
    n, n_v = joint_count(params), params.actuators.kind.shape[0]
    tape = Tape()
    x = symbolic_array(tape, "x", plant_state_size(params))
    u = symbolic_array(tape, "u", n_v)
    time_terms = symbolic_array(tape, "tt", layout_size(time_term_shapes(n_v)))
    symbolic = _symbolic_parameters(tape, params)
    terms = _trace_kinematics(params, x[:n], x[n : 2 * n])
    work = _symbolic_workspace(params, terms, time_terms)
    out = scratch_like(np.zeros(plant_state_size(params)))
    pure_python(derivative_from_kinematics)(symbolic, work, x, u, out)
    return _source("derivative", n, "x, u, tt, p, out", store_lines(tape, "out", out))


def _symbolic_workspace(
    params: PlantDescription, terms: dict[str, np.ndarray], time_terms: np.ndarray
) -> PlantWorkspace:
    """A PlantWorkspace of object arrays: traced kinematics, symbolic time terms, scratch."""
    real = make_workspace(params)
    fields = {field: scratch_like(getattr(real, field)) for field in real._fields}
    fields.update(terms)
    views = layout_views(time_terms, time_term_shapes(terms["length"].shape[0]))
    # A plant fault channel no fault acts on is the constant identity, folded out of the kernel.
    faults = params.disturbances.faults
    for code, active in enumerate(active_plant_channels(faults)):
        if not active:
            views["plant_faults"][code, :] = faults.identity[code]
    fields.update(time_terms=time_terms, **views)
    return PlantWorkspace(**fields)


def _parameter_values(params: PlantDescription):
    """(part, field, value) of every runtime parameter, in vector order."""
    for part, fields in PARAMETER_FIELDS:
        owner = params if part == "plant" else getattr(params, part)
        for field in fields:
            yield part, field, getattr(owner, field)


def parameter_vector(params: PlantDescription) -> np.ndarray:
    """The derivative kernel's runtime parameters of this plant (m,)."""
    values = [np.atleast_1d(np.asarray(value, dtype=float)).ravel()
              for _, _, value in _parameter_values(params)]
    return np.ascontiguousarray(np.concatenate(values))


def _symbolic_parameters(tape: Tape, params: PlantDescription) -> PlantDescription:
    """`params` with every runtime parameter replaced by the symbol ``p[k]`` that reads it."""
    replaced: dict[str, dict[str, Any]] = {part: {} for part, _ in PARAMETER_FIELDS}
    offset = 0
    for part, field, value in _parameter_values(params):
        size = np.size(value)
        symbols = np.empty(size, dtype=object)
        for k in range(size):
            symbols[k] = tape.symbol(f"p[{offset + k}]")
        offset += size
        replaced[part][field] = symbols.reshape(np.shape(value)) if np.ndim(value) else symbols[0]
    return params._replace(
        actuators=params.actuators._replace(**replaced["actuators"]),
        cylinders=params.cylinders._replace(**replaced["cylinders"]),
        disturbances=params.disturbances._replace(**replaced["disturbances"]),
        **replaced["plant"],
    )


def _source(name: str, n: int, arguments: str, lines: list[str]) -> str:
    return cfunc_source(name, f"{n} joints", arguments, lines)


# --- calls from Python (tests, notebooks) -----------------------------------------------------


def evaluate_kinematics(params: PlantParams, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The kinematics kernel's output at (q, v), laid out as `kinematics_layout`."""
    out = np.zeros(kinematics_layout(joint_count(params), params.cylinders.kind.shape[0],
                                     params.actuators.kind.shape[0],
                                     contact_count(params.contacts)).size)
    call_from_python(params.kinematics, np.array(q, dtype=float), np.array(v, dtype=float), out)
    return out
