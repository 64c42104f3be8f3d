"""The bodies the benchmark can run on, by name: which MJCF, and the names of what moves in it."""

from __future__ import annotations

import dataclasses

__all__ = ["BodySpec", "SLIDER", "ARM", "BODIES", "body_spec"]


@dataclasses.dataclass(frozen=True)
class BodySpec:
    """One body: its asset and the names its MJCF must give (see ``envs.model``)."""

    name: str
    """The body's name on the command line and in data files: ``"slider"``, ``"arm"``."""
    asset: str
    """The shipped MJCF, in ``assets/``."""
    env_id: str
    """The gymnasium id of its env."""
    root: str
    """The moving body whose subtree is the body (copied N times in a multi-body model)."""
    joints: tuple
    """Joints, in observation order."""
    actuators: tuple
    """Velocity actuators, in action order, one per joint."""
    sensors: tuple
    """jointpos sensors, one per joint, whose history keeps the position at every substep."""
    joint_type: str
    """``"slide"`` or ``"hinge"``: every joint's type."""
    hand: str | None = None
    """The site whose position the task's cost is written on; None: the joints' own positions."""
    speed_unit: str = "m/s"
    """The unit of a commanded joint velocity."""

    @property
    def n_joints(self) -> int:
        """The joint-space dimension (nq = nu)."""
        return len(self.joints)


SLIDER = BodySpec("slider", "slider.xml", "ifc/Slider-v0", "mass", ("slide_x", "slide_y"),
                  ("vel_x", "vel_y"), ("pos_x", "pos_y"), "slide")
"""The point mass on two slide joints: the task space is its joint space."""
ARM = BodySpec("arm", "arm.xml", "ifc/Arm-v0", "upper_arm", ("shoulder", "elbow"),
               ("vel_shoulder", "vel_elbow"), ("pos_shoulder", "pos_elbow"), "hinge", "hand",
               "rad/s")
"""The planar two-link arm: the task is written on its hand's position."""

BODIES = {spec.name: spec for spec in (SLIDER, ARM)}
"""Every body, by name."""


def body_spec(name) -> BodySpec:
    """The BodySpec named ``name`` (a BodySpec passes through), else ValueError."""
    if isinstance(name, BodySpec):
        return name
    if name not in BODIES:
        raise ValueError(f"body: expected one of {sorted(BODIES)}, got {name!r}")
    return BODIES[name]
