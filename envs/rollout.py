"""``Rollout``: recorded trajectories and what the policy asked for; ``rollout`` records one.

One record type serves one trajectory (from ``rollout``, through a gymnasium env) and N of
them (from ``envs.batch``): every array carries the same leading batch axes B, () or (N,).
Its mask is ``ifc.unexplained``, the one definition of the learners' mask.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ifc_bench.ifc import Trajectory, unexplained

from .checks import check_count
from .observation import POSITION

__all__ = ["Rollout", "rollout", "clipped_steps"]


def clipped_steps(raw_commands, commands):
    """Whether each step's command was clipped: raw != applied in some component, bool (..., T)."""
    return np.any(raw_commands != commands, axis=-1)


@dataclasses.dataclass(frozen=True)
class Rollout:
    """Recorded trajectories with what the policy asked for: one (B = ()) or N (B = (N,)).

    Every array starts with the batch axes B: none for the one trajectory ``rollout``
    records, (N,) for the N that ``batch_rollout`` and ``batch_policy_rollout`` record.
    """

    positions: np.ndarray
    """States q_0..q_T, (*B, T + 1, S)."""
    commands: np.ndarray
    """Commands applied (the action clipped to ctrlrange), (*B, T, S)."""
    raw_commands: np.ndarray
    """Commands before clipping (−λ J(q)ᵀ β for the demonstrator), (*B, T, S)."""
    limit: np.ndarray
    """Some joint limit was active during the step, bool (*B, T)."""
    clipped: np.ndarray
    """The command was clipped, bool (*B, T)."""
    dt: float
    """Control period, s."""
    rewards: np.ndarray | None = None
    """Env rewards, (*B, T); None where no env computed them (the batch rollouts)."""

    def __post_init__(self):
        """Check that B is () or (N,) and that every field's shape matches positions."""
        if self.positions.ndim not in (2, 3):
            raise ValueError(f"positions: expected shape (T + 1, S) or (N, T + 1, S), got "
                             f"{self.positions.shape}")
        *batch, t1, s = self.positions.shape
        expected = [("commands", (*batch, t1 - 1, s)), ("raw_commands", (*batch, t1 - 1, s)),
                    ("limit", (*batch, t1 - 1)), ("clipped", (*batch, t1 - 1))]
        if self.rewards is not None:
            expected.append(("rewards", (*batch, t1 - 1)))
        for name, shape in expected:
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name}: expected shape {shape} to match positions "
                                 f"{self.positions.shape}, got {getattr(self, name).shape}")

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """B: () for one trajectory, (N,) for N."""
        return self.positions.shape[:-2]

    @property
    def mask(self) -> np.ndarray:
        """Transitions eq. 1 cannot explain (``ifc.unexplained``): bool (*B, T)."""
        return unexplained(self.limit, self.clipped)

    def __len__(self) -> int:
        """The number of trajectories: N, or 1 for B = ()."""
        return self.batch_shape[0] if self.batch_shape else 1

    def trajectory(self, i: int | None = None) -> Trajectory:
        """Trajectory i as an ``ifc.Trajectory``; i may be left out when B = () (one trajectory)."""
        if not self.batch_shape:
            if i not in (None, 0):
                raise IndexError(f"i: a rollout of one trajectory has only i = 0, got {i!r}")
            return Trajectory(self.positions, self.commands, self.mask, self.dt)
        if i is None:
            raise TypeError(f"trajectory: which of the {len(self)} trajectories? pass i")
        return Trajectory(self.positions[i], self.commands[i], self.mask[i], self.dt)

    def trajectories(self) -> list[Trajectory]:
        """All len(self) trajectories, in order, as ``ifc.Trajectory`` objects."""
        if not self.batch_shape:
            return [self.trajectory()]
        mask = self.mask
        return [Trajectory(p, c, m, self.dt) for p, c, m in
                zip(self.positions, self.commands, mask)]


def rollout(env, policy, qpos, n_steps: int, *, beta=None) -> Rollout:
    """Reset ``env`` at ``qpos`` and run ``policy`` for ``n_steps`` control steps.

    Parameters
    ----------
    env : gymnasium.Env
        A SliderEnv, possibly wrapped; its episode must last ``n_steps`` (TimeLimit!).
    policy : callable obs (4,) -> action (2,)
        Given the env's observation [q, q̇]; e.g. DemonstratorPolicy. If it has
        ``command(obs) -> (clipped, raw)``, the raw command is recorded too.
    qpos : array of shape (2,)
        Start position, inside the state space.
    n_steps : int
        T, the number of control steps.
    beta : array of shape (F,), optional
        Task the rewards measure (a reset option); None for the default task the env draws
        at the reset (``SliderEnv``'s Starting State).

    Returns
    -------
    Rollout
        One trajectory (B = ()), with the env's rewards.
    """
    n_steps = check_count(n_steps, "n_steps")
    options = {"qpos": qpos} if beta is None else {"qpos": qpos, "beta": beta}
    obs, _ = env.reset(options=options)
    space = env.unwrapped.action_space
    positions = np.empty((n_steps + 1, 2))
    commands = np.empty((n_steps, 2))
    raw_commands = np.empty((n_steps, 2))
    limit = np.empty(n_steps, dtype=bool)
    rewards = np.empty(n_steps)
    positions[0] = obs[POSITION]
    command = getattr(policy, "command", None)
    for t in range(n_steps):
        if command is not None:
            action, raw = command(obs)
        else:
            action = raw = np.asarray(policy(obs), dtype=float)
        obs, reward, terminated, truncated, info = env.step(action)
        positions[t + 1] = obs[POSITION]
        commands[t] = np.clip(action, space.low, space.high)
        raw_commands[t] = raw
        limit[t] = bool(np.any(info["limit_active"]))
        rewards[t] = reward
        if (terminated or truncated) and t < n_steps - 1:
            raise RuntimeError(f"rollout: the env ended the episode after {t + 1} of "
                               f"{n_steps} steps (terminated={terminated}, truncated="
                               f"{truncated}); make it with max_episode_steps >= {n_steps} "
                               f"or pass env.unwrapped")
    return Rollout(positions, commands, raw_commands, limit,
                   clipped_steps(raw_commands, commands), float(env.unwrapped.dt), rewards)
