"""Detecting a divergent simulation: MuJoCo's divergence warnings, or a non-finite state."""

from __future__ import annotations

import mujoco
import numpy as np

from .errors import SimulationInstabilityError

__all__ = ["DIVERGENCE_SLICE", "raise_if_unstable"]

_DIVERGENCE = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
               mujoco.mjtWarning.mjWARN_BADQACC)
DIVERGENCE_SLICE = slice(int(_DIVERGENCE[0]), int(_DIVERGENCE[-1]) + 1)
"""The divergence counters in ``data.warning.number`` (bad qpos, qvel, qacc: consecutive)."""
if [int(w) for w in _DIVERGENCE] != list(range(DIVERGENCE_SLICE.start, DIVERGENCE_SLICE.stop)):
    raise ImportError("envs.stability: MuJoCo's mjtWarning order changed; "
                      "update DIVERGENCE_SLICE")


def raise_if_unstable(model: mujoco.MjModel, data: mujoco.MjData, dofs_per_mass: int = 2):
    """Raise SimulationInstabilityError if MuJoCo flagged divergence or the state is non-finite."""
    counts = data.warning.number
    flagged = [w for w in _DIVERGENCE if counts[w]]
    finite = np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    if not flagged and finite:
        return
    if flagged:
        what = "; ".join(
            f"{w.name} x{counts[w]} (dof {data.warning[w].lastinfo}, "
            f"mass {data.warning[w].lastinfo // dofs_per_mass})" for w in flagged)
        detail = f"MuJoCo flagged {what} and reset the state"
    else:
        detail = "the state (qpos/qvel) became non-finite"
    raise SimulationInstabilityError(
        f"simulation unstable at t={data.time:.4f} s: {detail}. The last control step is "
        f"invalid and was not recorded. Check the MJCF (timestep={model.opt.timestep}, "
        f"integrator={mujoco.mjtIntegrator(model.opt.integrator).name}, actuator kv vs. mass): "
        f"the shipped slider.xml is stable for every command in ctrlrange.")
