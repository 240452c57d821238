"""The four-bar linkage of a cylinder driving a revolute joint (an excavator's bucket).

Geometry, in the plane perpendicular to the driven joint's axis, with the joint B at the
origin::

    A  ground pivot of the rocker, on the joint's parent body       (fixed)
    E  base pin of the cylinder, on the joint's parent body         (fixed)
    C  pivot of the coupler, on the joint's child body              (C = R(q) C0)
    D  pin joining rocker (A-D, length r) and coupler (C-D, length k); the cylinder's rod pin

The four bars are A-B (parent body), B-C (child body), C-D (coupler), D-A (rocker). For a joint
angle q the closure puts D at the intersection of the circles of radius r about A and k about C,
on the side ``branch`` (+1: left of the line A -> C seen with the joint axis pointing at the
viewer, i.e. ((C - A) x (D - A)) . axis > 0; -1: right):

    d = C - A,  s = |d|^2,  alpha = 1/2 + (r^2 - k^2) / (2 s)
    beta = branch sqrt(r^2 / s - alpha^2)
    D = A + alpha d + beta perp(d),  perp(x, y) = (-y, x)
    c = |D - E|

and dc/dq follows by the chain rule from dC/dq = perp(C). The closed form is branch-free: a
linkage that cannot close makes the square root's argument negative, which `check_four_bar`
refuses at load over the whole joint range. The masses of rocker and coupler are neglected
(docs/assumptions.md).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hydftc.compiler.jit import compiled
from hydftc.core.errors import ModelError

LINKAGE_SIZE = 9
"""Length of a four-bar's constant vector: A (2), E (2), C0 (2), r, k, branch."""

BRANCHES = {"left": 1.0, "right": -1.0}
"""The ``branch`` attribute's values and their sign."""

PLANE_TOLERANCE = 1e-6
"""Largest offset [m] of a linkage pin from the plane of the others along the joint axis."""

MIN_TRANSMISSION_SINE = 0.087
"""Smallest |sin| of the angle between rocker and coupler accepted over the joint range (sin 5
deg): closer to alignment the linkage is at its dead point, the forces in rocker and coupler
exceed 11 times the cylinder's (docs/assumptions.md A72)."""


class FourBar(NamedTuple):
    """A four-bar in the plane of its joint (joint at the origin, coordinates [m]).

    Attributes:
        ground: Rocker pivot A on the parent body (2,) [m].
        base: Cylinder base pin E on the parent body (2,) [m].
        output: Coupler pivot C0 on the child body at q = 0 (2,) [m].
        rocker: Rocker length |A D| [m].
        coupler: Coupler length |C D| [m].
        branch: +1 or -1, the side of A -> C on which D lies.
    """

    ground: tuple[float, float]
    base: tuple[float, float]
    output: tuple[float, float]
    rocker: float
    coupler: float
    branch: float

    def vector(self) -> np.ndarray:
        """The constants as the flat vector the kernels read (LINKAGE_SIZE,)."""
        return np.array([*self.ground, *self.base, *self.output, self.rocker, self.coupler,
                         self.branch])  # fmt: skip


@compiled
def four_bar_pin(q: float, p: np.ndarray) -> tuple[float, float, float, float, float]:
    """The closure of a four-bar at joint angle q [rad]: D, dD/dq and the closure margin.

    Args:
        q: Joint angle [rad].
        p: Constants (LINKAGE_SIZE,) (`FourBar.vector`).

    Returns:
        (D_x, D_y [m], dD_x/dq, dD_y/dq [m/rad], h2): h2 = r^2 / s - alpha^2 = (h / |AC|)^2 [-]
        with h the distance of D from the line A C; the bars close where h2 > 0.
    """
    cq = np.cos(q)
    sq = np.sin(q)
    cx = cq * p[4] - sq * p[5]
    cy = sq * p[4] + cq * p[5]
    dx = cx - p[0]
    dy = cy - p[1]
    ddx = -cy  # dC/dq = perp(C)
    ddy = cx
    s = dx * dx + dy * dy
    ds = 2.0 * (dx * ddx + dy * ddy)
    diff = p[6] * p[6] - p[7] * p[7]
    alpha = 0.5 + diff / (2.0 * s)
    dalpha = -diff / (2.0 * s * s) * ds
    h2 = p[6] * p[6] / s - alpha * alpha
    root = np.sqrt(h2)
    beta = p[8] * root
    dh2 = -p[6] * p[6] / (s * s) * ds - 2.0 * alpha * dalpha
    dbeta = p[8] * dh2 / (2.0 * root)
    px = p[0] + alpha * dx - beta * dy
    py = p[1] + alpha * dy + beta * dx
    dpx = dalpha * dx + alpha * ddx - dbeta * dy - beta * ddy
    dpy = dalpha * dy + alpha * ddy + dbeta * dx + beta * ddx
    return px, py, dpx, dpy, h2


@compiled
def four_bar_length(q: float, p: np.ndarray) -> tuple[float, float]:
    """Cylinder length c = |D - E| [m] and lever arm dc/dq [m/rad] at joint angle q [rad].

    Args:
        q: Joint angle [rad].
        p: Constants (LINKAGE_SIZE,) (`FourBar.vector`).
    """
    px, py, dpx, dpy, _ = four_bar_pin(q, p)
    ex = px - p[2]
    ey = py - p[3]
    c = np.sqrt(ex * ex + ey * ey)
    return c, (ex * dpx + ey * dpy) / c


class LinkageSpec(NamedTuple):
    """A ``<hydftc:linkage>`` as parsed: the pins' frame names and the bars (module docstring)."""

    ground: str  # A, on the joint's parent body
    base: str  # E, the cylinder's base pin, on the joint's parent body
    output: str  # C, on the joint's child body
    rocker: float  # |A D| [m]
    coupler: float  # |C D| [m]
    branch: float  # +1 (D left of A -> C) or -1


def plane_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors e1, e2 (3,) perpendicular to the unit `axis` (3,) with e1 x e2 = axis."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = np.cross(helper, axis)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def four_bar_from_frames(
    model: pin.Model, joint_id: int, axis: np.ndarray, spec: LinkageSpec, where: str
) -> FourBar:
    """The four-bar of `spec` about revolute joint `joint_id` of `model`.

    Args:
        model: Pinocchio model.
        joint_id: Pinocchio id of the driven revolute joint.
        axis: Its unit axis in its joint frame (3,).
        spec: The linkage; ground and base on the joint's parent body, output on its child.
        where: Error-message prefix naming file and element.

    Raises:
        ModelError: A pin on the wrong body, or the pins not in one plane across the axis.
    """
    q = pin.neutral(model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    joint_frame = data.oMi[joint_id]  # the joint at q_B = 0: parent-side placement
    e1, e2 = plane_basis(axis)
    owners = {"ground": model.parents[joint_id], "base": model.parents[joint_id],
              "output": joint_id}  # fmt: skip
    points, heights = {}, {}
    for attr in owners:
        name = getattr(spec, attr)
        frame = model.frames[model.getFrameId(name)]
        if frame.parentJoint != owners[attr]:
            body = "parent" if attr != "output" else "child"
            raise ModelError(
                f"{where}: attribute '{attr}' = '{name}' moves with joint "
                f"{model.names[frame.parentJoint]}; allowed: a frame on the {body} body of joint "
                f"'{model.names[joint_id]}' ({model.names[owners[attr]]})"
            )
        local = joint_frame.actInv(data.oMf[model.getFrameId(name)].translation)  # (3,) [m]
        points[attr] = (float(local @ e1), float(local @ e2))
        heights[attr] = float(local @ axis)
    for attr, height in heights.items():
        if abs(height - heights["ground"]) > PLANE_TOLERANCE:
            raise ModelError(
                f"{where}: attribute '{attr}' = '{getattr(spec, attr)}' lies "
                f"{1e3 * (height - heights['ground']):.3f} mm off the linkage plane along the "
                f"joint axis; allowed: within {1e3 * PLANE_TOLERANCE:g} mm (a planar four-bar)"
            )
    return FourBar(points["ground"], points["base"], points["output"], spec.rocker,
                   spec.coupler, spec.branch)


def check_four_bar(
    bar: FourBar, q: np.ndarray, pose: Callable[[int], str], where: str
) -> None:
    """The bars must close, away from a dead point, at every sampled joint angle.

    Args:
        bar: The four-bar.
        q: Joint angles over the range (N,) [rad].
        pose: k -> text naming the k-th sample.
        where: Error-message prefix naming file and element.

    Raises:
        ModelError: At the first sample where the bars cannot close, or where rocker and coupler
            are aligned (|sin| of their angle below MIN_TRANSMISSION_SINE).
    """
    p = bar.vector()
    ground, output = np.array(bar.ground), np.array(bar.output)
    for k, angle in enumerate(q):
        c, s = np.cos(angle), np.sin(angle)
        span = float(np.linalg.norm(np.array([c * output[0] - s * output[1],
                                              s * output[0] + c * output[1]]) - ground))
        if not abs(bar.rocker - bar.coupler) < span < bar.rocker + bar.coupler:
            raise ModelError(
                f"{where}: the bars cannot close at {pose(k)}: ground-output distance "
                f"|A C| = {span:.5f} m, allowed between |rocker - coupler| = "
                f"{abs(bar.rocker - bar.coupler):.5g} m and rocker + coupler = "
                f"{bar.rocker + bar.coupler:.5g} m"
            )
        h2 = four_bar_pin(angle, p)[4]
        sine = np.sqrt(max(h2, 0.0)) * span**2 / (bar.rocker * bar.coupler)
        if not sine >= MIN_TRANSMISSION_SINE:
            raise ModelError(
                f"{where}: the linkage passes a dead point at {pose(k)}: rocker and coupler "
                f"aligned (|sin| of their angle {sine:.3g}, allowed >= "
                f"{MIN_TRANSMISSION_SINE}) inside the joint range"
            )
