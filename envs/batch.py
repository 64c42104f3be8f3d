"""Closed-loop rollouts of N bodies at once, in multi-body models stepped on threads.

``batch_rollout`` runs N demonstrators (or imitators) −λ J(q)ᵀ β_i, computing all N
commands with one vectorised Jacobian per control step; ``batch_policy_rollout`` runs any
batched policy q (N, J) -> command (N, J) the same way. The body is the slider (J = 2) by
default, or the arm (``body="arm"``: joint angles, the tasks on the hand). Both give, to rounding, the
trajectories ``envs.rollout`` records one at a time through the gymnasium env, in the same
``Rollout`` record (B = (N,)).
"""

from __future__ import annotations

import concurrent.futures
import math
import os

import numpy as np

from ifc_bench.ifc import RBFFeatures, descent_velocity
from ifc_bench.ifc.validation import check_lam

from .bodies import SLIDER, body_spec
from .checks import check_count
from .errors import SimulationInstabilityError
from .kinematics import arm_features
from .multi import MultiSlider
from .rollout import Rollout, clipped_steps

__all__ = ["batch_rollout", "batch_policy_rollout"]

_MIN_CHUNK = 32  # below this many masses per model, splitting across threads does not pay


def _check_starts(qpos0, n, low, high):
    """qpos0 as a float (n, J) array inside [low, high], else ValueError."""
    qpos0 = np.array(qpos0, dtype=np.float64)
    if qpos0.shape != (n, len(low)):
        raise ValueError(f"qpos0: expected shape ({n}, {len(low)}), got {qpos0.shape}")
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

    def __init__(self, n, *, xml_file, frame_skip, chunk_size, n_threads, body=SLIDER):
        """Pick the chunking and build one MultiSlider per chunk."""
        chunk_size = check_count(chunk_size, "chunk_size")
        cpus = os.cpu_count() or 1
        self.n_threads = cpus if n_threads is None else check_count(n_threads, "n_threads")
        # equal-size chunks (one compiled model), enough of them to keep the threads busy
        n_chunks = max(math.ceil(n / chunk_size), min(self.n_threads, n // _MIN_CHUNK), 1)
        self.size = math.ceil(n / n_chunks)
        self.n_chunks = math.ceil(n / self.size)
        self.n, self.padded = n, self.n_chunks * self.size
        self.sims = [MultiSlider(self.size, xml_file=xml_file, frame_skip=frame_skip,
                                 body=body) for _ in range(self.n_chunks)]
        self.n_joints = self.sims[0].body.n_joints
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
                  n_threads: int | None = None, body=SLIDER) -> Rollout:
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
    qpos0 : array of shape (N, J)
        Start positions (joint angles for the arm), inside the joint ranges.
    n_steps : int
        T, control steps per trajectory.
    lam : float, > 0
        λ of eq. 1.
    features : ifc.RBFFeatures or ifc.KinematicFeatures, optional
        φ of the joint state; default ``RBFFeatures()`` for the slider, the hand's
        ``envs.kinematics.arm_features()`` for the arm.
    frame_skip : int
        Physics steps per control step (dt = 0.002 s × frame_skip).
    xml_file : path, optional
        The body's MJCF (default the shipped one).
    chunk_size : int
        Most masses in one model.
    n_threads : int, optional
        Default: the number of CPUs (at most one thread per chunk).
    body : str or envs.bodies.BodySpec
        ``"slider"`` (default) or ``"arm"``.

    Returns
    -------
    Rollout
        N trajectories (B = (N,)), without rewards.

    Raises
    ------
    SimulationInstabilityError
        If any mass's simulation diverges; nothing is returned.
    """
    body = body_spec(body)
    features = _default_features(body, xml_file) if features is None else features
    if features.n_states != body.n_joints:
        raise ValueError(f"features: expected features of the {body.name}'s "
                         f"{body.n_joints} joints, got {features!r}")
    betas = np.array(betas, dtype=np.float64)
    if betas.ndim != 2 or betas.shape[1] != features.n_features or len(betas) < 1:
        raise ValueError(f"betas: expected shape (N, {features.n_features}) with N >= 1, "
                         f"got {betas.shape}")
    if not np.isfinite(betas).all():
        raise ValueError("betas: expected finite values")
    lam = check_lam(lam)
    n_steps = check_count(n_steps, "n_steps")
    n, j = len(betas), body.n_joints
    if np.shape(qpos0) != (n, j):
        raise ValueError(f"qpos0: expected shape ({n}, {j}) to match betas, got "
                         f"{np.shape(qpos0)}")
    fleet = _Fleet(n, xml_file=xml_file, frame_skip=frame_skip, chunk_size=chunk_size,
                   n_threads=n_threads, body=body)
    qpos0 = _check_starts(qpos0, n, fleet.low, fleet.high)
    # idle padding masses: no task (β = 0), at the centre
    betas_p = fleet.pad(betas, 0.0)
    qpos_p = fleet.pad(qpos0, (fleet.low + fleet.high) / 2)
    positions = np.empty((fleet.padded, n_steps + 1, j))
    commands = np.empty((fleet.padded, n_steps, j))
    raw_commands = np.empty((fleet.padded, n_steps, j))
    limit = np.empty((fleet.padded, n_steps), dtype=bool)

    def work(k, sim):
        rows = fleet.rows(k)
        _run_chunk(sim, features, betas_p[rows], qpos_p[rows], lam, positions[rows],
                   commands[rows], raw_commands[rows], limit[rows])

    with fleet:
        fleet.run(work)
    clipped = clipped_steps(raw_commands, commands)
    return Rollout(positions[:n], commands[:n], raw_commands[:n], limit[:n], clipped[:n],
                   fleet.dt)


def _default_features(body, xml_file):
    """The body's φ of the joint state: the slider's RBFFeatures, the arm's hand features."""
    return RBFFeatures() if body.hand is None else arm_features(xml_file=xml_file, body=body)


def _run_chunk(sim, features, betas, qpos0, lam, positions, commands, raw_commands, limit):
    """Closed loop over one chunk; writes into the (n, T + 1, J), (n, T, J), (n, T) outputs."""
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
                         chunk_size: int = 256, n_threads: int | None = None,
                         body=SLIDER) -> Rollout:
    """Run one batched policy on N bodies in lockstep: policy(q (N, J)) -> commands (N, J).

    Row i of the policy's output drives mass i (row i of ``qpos0``); the policy sees all N
    positions at every control step, so it may treat each row differently (e.g. one fitted
    model per row). Commands are clipped to ctrlrange, as the demonstrator's are, and
    ``clipped`` marks where. Chunks step on threads; the policy runs on the calling thread.

    Parameters
    ----------
    policy : callable (N, J) -> (N, J)
        Receives a fresh copy of the positions each step.
    qpos0 : array of shape (N, J)
        Start positions, inside the joint ranges.
    n_steps, frame_skip, xml_file, chunk_size, n_threads, body :
        As for ``batch_rollout``.

    Returns
    -------
    Rollout
        As ``batch_rollout``'s: N trajectories, no rewards.

    Raises
    ------
    ValueError
        If the policy returns the wrong shape or a non-finite command.
    SimulationInstabilityError
        If any mass's simulation diverges.
    """
    if not callable(policy):
        raise TypeError(f"policy: expected a callable (N, J) -> (N, J), got "
                        f"{type(policy).__name__}")
    n_steps = check_count(n_steps, "n_steps")
    body = body_spec(body)
    n, j = (np.shape(qpos0)[0] if np.ndim(qpos0) == 2 else -1), body.n_joints
    if n < 1:
        raise ValueError(f"qpos0: expected shape (N, {j}) with N >= 1, got {np.shape(qpos0)}")
    fleet = _Fleet(n, xml_file=xml_file, frame_skip=frame_skip, chunk_size=chunk_size,
                   n_threads=n_threads, body=body)
    qpos0 = _check_starts(qpos0, n, fleet.low, fleet.high)
    qpos_p = fleet.pad(qpos0, (fleet.low + fleet.high) / 2)
    positions = np.empty((fleet.padded, n_steps + 1, j))
    commands = np.zeros((fleet.padded, n_steps, j))  # padding rows stay at rest
    raw_commands = np.zeros((fleet.padded, n_steps, j))
    limit = np.empty((fleet.padded, n_steps), dtype=bool)
    with fleet:
        _lockstep(fleet, policy, n, qpos_p, positions, commands, raw_commands, limit)
    clipped = clipped_steps(raw_commands, commands)
    return Rollout(positions[:n], commands[:n], raw_commands[:n], limit[:n], clipped[:n],
                   fleet.dt)


def _lockstep(fleet, policy, n, qpos_p, positions, commands, raw_commands, limit):
    """The policy on all N rows, then every chunk one control step; writes the outputs."""
    fleet.run(lambda k, sim: sim.reset(qpos_p[fleet.rows(k)]))
    positions[:, 0] = qpos_p
    for t in range(commands.shape[1]):
        raw = np.asarray(policy(positions[:n, t].copy()), dtype=np.float64)
        if raw.shape != (n, fleet.n_joints):
            raise ValueError(f"policy: expected commands of shape ({n}, {fleet.n_joints}) "
                             f"at step {t}, "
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
