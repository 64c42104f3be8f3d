"""The demonstrator of equation 1 driving the MuJoCo slider: one rollout, or hundreds at once.

``DemonstratorPolicy`` maps an observation q to the command −λ J(q)ᵀ β clipped to the actuator
range. ``rollout`` records one trajectory through a gymnasium env; ``batch_rollout`` records N
of them in multi-mass models (``envs.multi.MultiSlider``), computing all N commands with one
vectorised Jacobian per control step. Both give the same trajectories (to rounding). The
imitators use the same functions with their learned β; ``batch_policy_rollout`` runs any
other batched policy q (N, 2) -> command (N, 2) the same way.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os

import numpy as np

from ifc import GradientPolicy, RBFFeatures, Trajectory, descent_velocity

from .checks import check_count, check_lam
from .errors import SimulationInstabilityError
from .multi import MultiSlider

__all__ = ["DemonstratorPolicy", "Rollout", "BatchRollout", "rollout", "batch_rollout",
           "batch_policy_rollout"]

_MIN_CHUNK = 32  # below this many masses per model, splitting across threads does not pay


class DemonstratorPolicy(GradientPolicy):
    """The demonstrator's policy: observation q (2,) -> −λ J(q)ᵀ β clipped to ctrl_range.

    Parameters
    ----------
    features : ifc.RBFFeatures
    beta : array of shape (F,)
        The task.
    lam : float, > 0
        λ of equation 1.
    ctrl_range : array of shape (2, 2)
        [[lo, hi]] per actuator (``SliderEnv.ctrl_range``), m/s.
    """

    def __init__(self, features, beta, lam, ctrl_range):
        """Validate and store (see the class docstring); ctrl_range is required."""
        if ctrl_range is None:
            raise ValueError("ctrl_range: expected the actuator ranges, shape (2, 2), got None")
        super().__init__(features, beta, lam, ctrl_range)

    @classmethod
    def for_env(cls, env, beta, lam):
        """The policy with the features and actuator ranges of a SliderEnv (or wrapper)."""
        base = env.unwrapped
        return cls(base.features, beta, lam, base.ctrl_range)

    def command(self, obs):
        """(clipped, raw) commands for observation(s) obs (..., 2): both (..., 2)."""
        raw = self.raw(obs)
        return np.clip(raw, self.ctrl_range[:, 0], self.ctrl_range[:, 1]), raw


@dataclasses.dataclass(frozen=True)
class Rollout:
    """One recorded trajectory through a gymnasium env, with what the policy asked for."""

    positions: np.ndarray
    """States q_0..q_T, (T + 1, 2)."""
    commands: np.ndarray
    """Commands applied (the action clipped to ctrlrange), (T, 2)."""
    raw_commands: np.ndarray
    """Commands before clipping (−λ J(q)ᵀ β for the demonstrator), (T, 2)."""
    limit: np.ndarray
    """A joint limit was active during the step, bool (T,)."""
    clipped: np.ndarray
    """The command was clipped, bool (T,)."""
    rewards: np.ndarray
    """Env rewards, (T,)."""
    dt: float
    """Control period, s."""

    @property
    def mask(self) -> np.ndarray:
        """Transitions equation 1 cannot explain: limit | clipped, bool (T,)."""
        return self.limit | self.clipped

    def trajectory(self) -> Trajectory:
        """As an ``ifc.Trajectory`` (positions, applied commands, mask, dt)."""
        return Trajectory(self.positions, self.commands, self.mask, self.dt)


@dataclasses.dataclass(frozen=True)
class BatchRollout:
    """N trajectories of T control steps from ``batch_rollout``."""

    positions: np.ndarray
    """States, (N, T + 1, 2)."""
    commands: np.ndarray
    """Commands applied (clipped to ctrlrange), (N, T, 2)."""
    raw_commands: np.ndarray
    """Commands −λ J(q)ᵀ β before clipping, (N, T, 2)."""
    limit: np.ndarray
    """Some joint limit was active during the step, bool (N, T)."""
    clipped: np.ndarray
    """The command was clipped, bool (N, T)."""
    dt: float
    """Control period, s."""

    def __post_init__(self):
        """Check that every field's shape matches positions (N, T + 1, 2)."""
        n, t1, s = self.positions.shape
        for name, shape in (("commands", (n, t1 - 1, s)), ("raw_commands", (n, t1 - 1, s)),
                            ("limit", (n, t1 - 1)), ("clipped", (n, t1 - 1))):
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name}: expected shape {shape} to match positions "
                                 f"{self.positions.shape}, got {getattr(self, name).shape}")

    @property
    def mask(self) -> np.ndarray:
        """Transitions equation 1 cannot explain: limit | clipped, bool (N, T)."""
        return self.limit | self.clipped

    def __len__(self) -> int:
        """N, the number of trajectories."""
        return self.positions.shape[0]

    def trajectory(self, i: int) -> Trajectory:
        """Trajectory i as an ``ifc.Trajectory``."""
        return Trajectory(self.positions[i], self.commands[i], self.mask[i], self.dt)

    def trajectories(self) -> list[Trajectory]:
        """All N trajectories as ``ifc.Trajectory`` objects."""
        mask = self.mask
        return [Trajectory(p, c, m, self.dt) for p, c, m in
                zip(self.positions, self.commands, mask)]


def rollout(env, policy, qpos, n_steps: int, *, beta=None) -> Rollout:
    """Reset ``env`` at ``qpos`` and run ``policy`` for ``n_steps`` control steps.

    Parameters
    ----------
    env : gymnasium.Env
        A SliderEnv, possibly wrapped; its episode must last ``n_steps`` (TimeLimit!).
    policy : callable obs (2,) -> action (2,)
        E.g. DemonstratorPolicy; if it has ``command(obs) -> (clipped, raw)``, the raw
        command is recorded too.
    qpos : array of shape (2,)
        Start position, inside the state space.
    n_steps : int
        T, the number of control steps.
    beta : array of shape (F,), optional
        Task the rewards measure (a reset option); None keeps the env's current task.

    Returns
    -------
    Rollout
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
    positions[0] = obs
    command = getattr(policy, "command", None)
    for t in range(n_steps):
        if command is not None:
            action, raw = command(obs)
        else:
            action = raw = np.asarray(policy(obs), dtype=float)
        obs, reward, terminated, truncated, info = env.step(action)
        positions[t + 1] = obs
        commands[t] = np.clip(action, space.low, space.high)
        raw_commands[t] = raw
        limit[t] = bool(np.any(info["limit_active"]))
        rewards[t] = reward
        if (terminated or truncated) and t < n_steps - 1:
            raise RuntimeError(f"rollout: the env ended the episode after {t + 1} of "
                               f"{n_steps} steps (terminated={terminated}, truncated="
                               f"{truncated}); make it with max_episode_steps >= {n_steps} "
                               f"or pass env.unwrapped")
    clipped = np.any(raw_commands != commands, axis=1)
    return Rollout(positions, commands, raw_commands, limit, clipped, rewards,
                   float(env.unwrapped.dt))


def _check_starts(qpos0, n, low, high):
    """qpos0 as a float (n, 2) array inside [low, high], else ValueError."""
    qpos0 = np.array(qpos0, dtype=np.float64)
    if qpos0.shape != (n, 2):
        raise ValueError(f"qpos0: expected shape ({n}, 2), got {qpos0.shape}")
    if not np.isfinite(qpos0).all():
        raise ValueError("qpos0: expected finite values")
    outside = np.any((qpos0 < low) | (qpos0 > high), axis=1)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise ValueError(f"qpos0: expected positions inside the state space "
                         f"[{low.tolist()}, {high.tolist()}], got qpos0[{i}] = "
                         f"{qpos0[i].tolist()} ({int(outside.sum())} outside)")
    return qpos0


class _Fleet:
    """N masses in equal chunks, a MultiSlider each; the last chunk padded with idle masses."""

    def __init__(self, n, *, xml_file, frame_skip, chunk_size, n_threads):
        """Pick the chunking and build one MultiSlider per chunk."""
        chunk_size = check_count(chunk_size, "chunk_size")
        cpus = os.cpu_count() or 1
        self.n_threads = cpus if n_threads is None else check_count(n_threads, "n_threads")
        # equal-size chunks (one compiled model), enough of them to keep the threads busy
        n_chunks = max(math.ceil(n / chunk_size), min(self.n_threads, n // _MIN_CHUNK), 1)
        self.size = math.ceil(n / n_chunks)
        self.n_chunks = math.ceil(n / self.size)
        self.n, self.padded = n, self.n_chunks * self.size
        self.sims = [MultiSlider(self.size, xml_file=xml_file, frame_skip=frame_skip)
                     for _ in range(self.n_chunks)]
        first = self.sims[0]
        self.low, self.high, self.dt = first.low, first.high, first.dt
        self.ctrl_low, self.ctrl_high = first.ctrl_low, first.ctrl_high
        self._pool = None  # a thread pool while used as a context manager

    def rows(self, k) -> slice:
        """Rows of chunk k in the padded batch."""
        return slice(k * self.size, (k + 1) * self.size)

    def pad(self, array, fill):
        """array (n, ...) padded to (padded, ...) with rows equal to fill."""
        out = np.empty((self.padded, *array.shape[1:]))
        out[:self.n] = array
        out[self.n:] = fill
        return out

    def __enter__(self):
        """Start the thread pool (if more than one thread and chunk)."""
        threads = min(self.n_threads, self.n_chunks)
        self._pool = concurrent.futures.ThreadPoolExecutor(threads) if threads > 1 else None
        return self

    def __exit__(self, *exc):
        """Stop the thread pool."""
        if self._pool is not None:
            self._pool.shutdown()
        return False

    def run(self, work):
        """Call work(k, sim) for every chunk, on the threads when there are several."""
        if self._pool is None:
            for k, sim in enumerate(self.sims):
                self._guarded(work, k, sim)
            return
        for future in [self._pool.submit(self._guarded, work, k, sim)
                       for k, sim in enumerate(self.sims)]:
            future.result()

    def _guarded(self, work, k, sim):
        """work(k, sim), naming the chunk's trajectories in an instability error."""
        rows = self.rows(k)
        try:
            work(k, sim)
        except SimulationInstabilityError as err:
            raise SimulationInstabilityError(
                f"trajectories {rows.start}..{min(rows.stop, self.n) - 1} (mass numbers below "
                f"count from {rows.start}): {err}") from err


def batch_rollout(betas, qpos0, n_steps: int, *, lam: float, features=None,
                  frame_skip: int = 10, xml_file=None, chunk_size: int = 256,
                  n_threads: int | None = None) -> BatchRollout:
    """Run N demonstrators (or imitators) −λ J(q)ᵀ β_i at once in multi-mass models.

    The N masses are split into chunks of at most ``chunk_size`` masses, one MjModel each
    (compiled once and cached); each chunk runs its closed loop on one of ``n_threads``
    threads (MuJoCo releases the GIL while stepping). A call is deterministic whatever
    ``n_threads``; other chunk sizes change the results only by floating-point rounding
    (numpy's vector kernels), ~1e-15.

    Parameters
    ----------
    betas : array of shape (N, F)
        One task per trajectory.
    qpos0 : array of shape (N, 2)
        Start positions, inside the state space.
    n_steps : int
        T, control steps per trajectory.
    lam : float, > 0
        λ of equation 1.
    features : ifc.RBFFeatures, optional
        Default ``RBFFeatures()``.
    frame_skip : int
        Physics steps per control step (dt = 0.002 s × frame_skip).
    xml_file : path, optional
        Slider MJCF (default the shipped one).
    chunk_size : int
        Most masses in one model.
    n_threads : int, optional
        Default: the number of CPUs (at most one thread per chunk).

    Returns
    -------
    BatchRollout

    Raises
    ------
    SimulationInstabilityError
        If any mass's simulation diverges; nothing is returned.
    """
    features = RBFFeatures() if features is None else features
    betas = np.array(betas, dtype=np.float64)
    if betas.ndim != 2 or betas.shape[1] != features.n_features or len(betas) < 1:
        raise ValueError(f"betas: expected shape (N, {features.n_features}) with N >= 1, "
                         f"got {betas.shape}")
    if not np.isfinite(betas).all():
        raise ValueError("betas: expected finite values")
    lam = check_lam(lam)
    n_steps = check_count(n_steps, "n_steps")
    n = len(betas)
    if np.shape(qpos0) != (n, 2):
        raise ValueError(f"qpos0: expected shape ({n}, 2) to match betas, got "
                         f"{np.shape(qpos0)}")
    fleet = _Fleet(n, xml_file=xml_file, frame_skip=frame_skip, chunk_size=chunk_size,
                   n_threads=n_threads)
    qpos0 = _check_starts(qpos0, n, fleet.low, fleet.high)
    # idle padding masses: no task (β = 0), at the centre
    betas_p = fleet.pad(betas, 0.0)
    qpos_p = fleet.pad(qpos0, (fleet.low + fleet.high) / 2)
    positions = np.empty((fleet.padded, n_steps + 1, 2))
    commands = np.empty((fleet.padded, n_steps, 2))
    raw_commands = np.empty((fleet.padded, n_steps, 2))
    limit = np.empty((fleet.padded, n_steps), dtype=bool)

    def work(k, sim):
        rows = fleet.rows(k)
        _run_chunk(sim, features, betas_p[rows], qpos_p[rows], lam, positions[rows],
                   commands[rows], raw_commands[rows], limit[rows])

    with fleet:
        fleet.run(work)
    clipped = np.any(raw_commands != commands, axis=2)
    return BatchRollout(positions[:n], commands[:n], raw_commands[:n], limit[:n],
                        clipped[:n], fleet.dt)


def _run_chunk(sim, features, betas, qpos0, lam, positions, commands, raw_commands, limit):
    """Closed loop over one chunk; writes into the (n, T + 1, 2), (n, T, 2), (n, T) outputs."""
    n_steps = commands.shape[1]
    sim.reset(qpos0)
    positions[:, 0] = sim.qpos
    low, high = sim.ctrl_low, sim.ctrl_high
    for t in range(n_steps):
        raw = descent_velocity(features, betas, sim.qpos, lam)
        command = np.clip(raw, low, high)
        limit[:, t] = sim.step(command).any(axis=1)
        positions[:, t + 1] = sim.qpos
        commands[:, t] = command
        raw_commands[:, t] = raw


def batch_policy_rollout(policy, qpos0, n_steps: int, *, frame_skip: int = 10, xml_file=None,
                         chunk_size: int = 256, n_threads: int | None = None) -> BatchRollout:
    """Run one batched policy on N masses in lockstep: policy(q (N, 2)) -> commands (N, 2).

    Row i of the policy's output drives mass i (row i of ``qpos0``); the policy sees all N
    positions at every control step, so it may treat each row differently (e.g. one fitted
    model per row). Commands are clipped to ctrlrange, as the demonstrator's are, and
    ``clipped`` marks where. Chunks step on threads; the policy runs on the calling thread.

    Parameters
    ----------
    policy : callable (N, 2) -> (N, 2)
        Receives a fresh copy of the positions each step.
    qpos0 : array of shape (N, 2)
        Start positions, inside the state space.
    n_steps, frame_skip, xml_file, chunk_size, n_threads :
        As for ``batch_rollout``.

    Returns
    -------
    BatchRollout

    Raises
    ------
    ValueError
        If the policy returns the wrong shape or a non-finite command.
    SimulationInstabilityError
        If any mass's simulation diverges.
    """
    if not callable(policy):
        raise TypeError(f"policy: expected a callable (N, 2) -> (N, 2), got "
                        f"{type(policy).__name__}")
    n_steps = check_count(n_steps, "n_steps")
    n = np.shape(qpos0)[0] if np.ndim(qpos0) == 2 else -1
    if n < 1:
        raise ValueError(f"qpos0: expected shape (N, 2) with N >= 1, got {np.shape(qpos0)}")
    fleet = _Fleet(n, xml_file=xml_file, frame_skip=frame_skip, chunk_size=chunk_size,
                   n_threads=n_threads)
    qpos0 = _check_starts(qpos0, n, fleet.low, fleet.high)
    qpos_p = fleet.pad(qpos0, (fleet.low + fleet.high) / 2)
    positions = np.empty((fleet.padded, n_steps + 1, 2))
    commands = np.zeros((fleet.padded, n_steps, 2))  # padding rows stay at rest
    raw_commands = np.zeros((fleet.padded, n_steps, 2))
    limit = np.empty((fleet.padded, n_steps), dtype=bool)
    with fleet:
        _lockstep(fleet, policy, n, qpos_p, positions, commands, raw_commands, limit)
    clipped = np.any(raw_commands != commands, axis=2)
    return BatchRollout(positions[:n], commands[:n], raw_commands[:n], limit[:n],
                        clipped[:n], fleet.dt)


def _lockstep(fleet, policy, n, qpos_p, positions, commands, raw_commands, limit):
    """The policy on all N rows, then every chunk one control step; writes the outputs."""
    fleet.run(lambda k, sim: sim.reset(qpos_p[fleet.rows(k)]))
    positions[:, 0] = qpos_p
    for t in range(commands.shape[1]):
        raw = np.asarray(policy(positions[:n, t].copy()), dtype=np.float64)
        if raw.shape != (n, 2):
            raise ValueError(f"policy: expected commands of shape ({n}, 2) at step {t}, "
                             f"got {raw.shape}")
        if not np.isfinite(raw).all():
            bad = np.flatnonzero(~np.isfinite(raw).all(axis=1))
            raise ValueError(f"policy: expected finite commands; rows {bad[:10].tolist()} "
                             f"are not at step {t}")
        raw_commands[:n, t] = raw
        commands[:n, t] = np.clip(raw, fleet.ctrl_low, fleet.ctrl_high)

        def work(k, sim, t=t):
            rows = fleet.rows(k)
            limit[rows, t] = sim.step(commands[rows, t]).any(axis=1)
            positions[rows, t + 1] = sim.qpos

        fleet.run(work)
