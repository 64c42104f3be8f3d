"""The batched paths: batch_rollout and the VectorEnv give the single env's trajectories."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

from ifc_bench.assets import asset_path
from ifc_bench.envs.batch import batch_policy_rollout, batch_rollout
from ifc_bench.envs.policy import DemonstratorPolicy
from ifc_bench.envs.rollout import Rollout, rollout
from ifc_bench.envs.errors import SimulationInstabilityError
from ifc_bench.envs.multi import MultiSlider
from ifc_bench.envs.slider import SliderEnv
from ifc_bench.envs.vector import SliderVectorEnv
from ifc_bench.ifc import RBFFeatures, Trajectory

N_STEPS = 80


@pytest.fixture(scope="module")
def tasks():
    """Tasks strong enough to drive many masses into walls and to saturate the actuators."""
    rng = np.random.default_rng(11)
    betas = rng.normal(0.0, 3.0, size=(24, 25))
    starts = rng.uniform(0.0, 1.0, size=(24, 2))
    starts[:4] = [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.995, 0.003]]  # at and in the margins
    return betas, starts


@pytest.fixture(scope="module")
def singles(tasks):
    """The reference: each task run alone through SliderEnv with DemonstratorPolicy."""
    betas, starts = tasks
    env = SliderEnv()
    return [rollout(env, DemonstratorPolicy.for_env(env, beta, lam=1.5), start, N_STEPS)
            for beta, start in zip(betas, starts)]


def test_batch_matches_the_single_env(tasks, singles):
    betas, starts = tasks
    batch = batch_rollout(betas, starts, N_STEPS, lam=1.5)
    assert isinstance(batch, Rollout) and len(batch) == len(betas)
    for i, single in enumerate(singles):
        np.testing.assert_allclose(batch.positions[i], single.positions, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch.commands[i], single.commands, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch.raw_commands[i], single.raw_commands, rtol=0,
                                   atol=1e-12)
        np.testing.assert_array_equal(batch.limit[i], single.limit)
        np.testing.assert_array_equal(batch.clipped[i], single.clipped)
    # the comparison covered walls and saturation, not only free motion
    assert batch.limit.mean() > 0.1 and batch.clipped.mean() > 0.1
    assert batch.limit[:4, 0].all()  # started inside the margin: limit active at once
    assert 0 < (~batch.mask).mean() < 1


FIELDS = ("positions", "commands", "raw_commands", "limit", "clipped")


def test_same_call_same_bytes_whatever_the_threads(tasks):
    betas, starts = tasks
    reference = batch_rollout(betas, starts, 30, lam=1.5, chunk_size=7, n_threads=1)
    for n_threads in (1, 2, 4):
        other = batch_rollout(betas, starts, 30, lam=1.5, chunk_size=7, n_threads=n_threads)
        for field in FIELDS:
            assert getattr(other, field).tobytes() == getattr(reference, field).tobytes()


def test_chunking_changes_the_result_only_by_rounding(tasks):
    """numpy's vector kernels may round differently for other array sizes, nothing more."""
    betas, starts = tasks
    reference = batch_rollout(betas, starts, 30, lam=1.5, n_threads=1, chunk_size=1000)
    for chunk_size in (1, 5, 24):
        other = batch_rollout(betas, starts, 30, lam=1.5, chunk_size=chunk_size)
        np.testing.assert_allclose(other.positions, reference.positions, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(other.limit, reference.limit)
        np.testing.assert_array_equal(other.clipped, reference.clipped)


def test_batch_rollout_gives_ifc_trajectories(tasks):
    betas, starts = tasks
    batch = batch_rollout(betas[:3], starts[:3], 10, lam=1.0)
    trajectories = batch.trajectories()
    assert all(isinstance(t, Trajectory) for t in trajectories)
    one = batch.trajectory(2)
    np.testing.assert_array_equal(one.positions, batch.positions[2])
    np.testing.assert_array_equal(one.mask, batch.limit[2] | batch.clipped[2])
    assert one.dt == pytest.approx(0.02) and len(one) == 10
    np.testing.assert_array_equal(batch.commands,
                                  np.clip(batch.raw_commands, -2.0, 2.0))


def test_batch_policy_rollout_runs_any_batched_policy_in_lockstep(tasks, singles):
    betas, starts = tasks
    features = RBFFeatures()
    seen = []

    def policy(q):
        seen.append(q)
        return -1.5 * np.einsum("nfs,nf->ns", features.jacobian(q), betas)

    batch = batch_policy_rollout(policy, starts, N_STEPS, chunk_size=7)
    assert len(seen) == N_STEPS and seen[0].shape == (24, 2)
    np.testing.assert_array_equal(seen[0], starts)
    for i, single in enumerate(singles):
        np.testing.assert_allclose(batch.positions[i], single.positions, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(batch.limit[i], single.limit)
        np.testing.assert_array_equal(batch.clipped[i], single.clipped)


@pytest.mark.parametrize("policy, message", [
    (lambda q: np.zeros((len(q), 3)), r"policy: expected commands of shape \(5, 2\) at step 0"),
    (lambda q: np.where(q > 0.9, np.nan, 0.0), r"policy: expected finite commands; rows \[4\]"),
])
def test_batch_policy_rollout_rejects_bad_policy_outputs(policy, message):
    starts = np.array([[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.4, 0.4], [0.95, 0.5]])
    with pytest.raises(ValueError, match=message):
        batch_policy_rollout(policy, starts, 3)
    with pytest.raises(TypeError, match="policy: expected a callable"):
        batch_policy_rollout("descend", starts, 3)


def test_batch_positions_stay_inside_the_space_under_random_commands():
    """Open-loop random and bang-bang commands on many masses at once: stable, inside [0, 1]²."""
    sim = MultiSlider(64)
    rng = np.random.default_rng(3)
    sim.reset(rng.uniform(0, 1, (64, 2)))
    for t in range(600):
        if t % 200 < 100:
            command = rng.uniform(-2, 2, (64, 2))
        else:
            command = rng.choice([-2.0, 2.0], (64, 2))
        sim.step(command)
        assert sim.qpos.min() >= 0.0 and sim.qpos.max() <= 1.0, t
    assert np.abs(sim.qvel).max() <= 2.0 + 1e-6


def test_batch_rollout_detects_instability(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs the warning to ./MUJOCO_LOG.TXT
    text = asset_path().read_text()
    unstable = tmp_path / "unstable.xml"
    unstable.write_text(text.replace('integrator="implicitfast"', 'integrator="Euler"')
                        .replace('mass="0.1"', 'mass="0.01"').replace('kv="20"', 'kv="100"'))
    betas = np.random.default_rng(0).normal(0, 3, (4, 25))
    with pytest.raises(SimulationInstabilityError, match="trajectories 0..3"):
        batch_rollout(betas, np.full((4, 2), 0.5), 20, lam=1.0, xml_file=unstable)


@pytest.mark.parametrize("kwargs, message", [
    ({"betas": np.zeros((3, 24))}, r"betas: expected shape \(N, 25\)"),
    ({"qpos0": np.full((2, 2), 0.5)}, r"qpos0: expected shape \(3, 2\)"),
    ({"qpos0": [[0.5, 0.5], [0.5, 1.5], [0.1, 0.1]]}, r"qpos0\[1\] = \[0.5, 1.5\]"),
    ({"betas": np.full((3, 25), np.nan)}, "expected finite values"),
    ({"lam": 0.0}, "lam: expected a finite value > 0"),
    ({"n_steps": 0}, "n_steps: expected an int >= 1"),
    ({"chunk_size": 0}, "chunk_size: expected an int >= 1"),
])
def test_batch_rollout_rejects_bad_inputs(kwargs, message):
    args = {"betas": np.zeros((3, 25)), "qpos0": np.full((3, 2), 0.5), "n_steps": 5,
            "lam": 1.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        batch_rollout(**args)


def test_demonstrator_policy_is_the_clipped_descent_direction():
    features = RBFFeatures()
    beta = np.random.default_rng(5).normal(0, 5, 25)
    policy = DemonstratorPolicy(features, beta, 2.0, [[-2, 2], [-2, 2]])
    q = np.array([0.3, 0.4])
    raw = -2.0 * features.jacobian(q).T @ beta
    clipped, raw_out = policy.command(q)
    np.testing.assert_allclose(raw_out, raw)
    np.testing.assert_allclose(clipped, np.clip(raw, -2, 2))
    np.testing.assert_allclose(policy(q), clipped)
    with pytest.raises(ValueError, match="ctrl_range"):
        DemonstratorPolicy(features, beta, 1.0, None)


# ---------------------------------------------------------------- the VectorEnv

def test_make_vec_uses_the_vector_entry_point():
    vec = gym.make_vec("ifc/Slider-v0", num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, SliderVectorEnv)
    assert vec.num_envs == 8 and vec.unwrapped.max_episode_steps == 100
    assert vec.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert vec.observation_space.shape == (8, 4) and vec.action_space.shape == (8, 2)
    assert vec.single_observation_space == SliderEnv().observation_space  # [q, q̇]
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    vec.action_space.seed(0)
    obs, rewards, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert vec.observation_space.contains(obs)
    np.testing.assert_array_equal(obs[:, 2:], vec.unwrapped.sim.qvel)
    assert rewards.shape == terminated.shape == truncated.shape == (8,)
    assert info["limit_active"].shape == (8, 2) and info["_limit_active"].all()
    vec.close()


def make_sync(n, max_steps):
    return SyncVectorEnv([lambda: gym.wrappers.TimeLimit(SliderEnv(), max_steps)
                          for _ in range(n)])


def test_vector_env_matches_sync_vector_env_of_single_envs():
    n, max_steps = 5, 4
    rng = np.random.default_rng(9)
    betas = rng.normal(0, 3, (n, 25))
    starts = rng.uniform(0, 1, (n, 2))
    starts[0] = [0.0, 0.0]
    ours = SliderVectorEnv(num_envs=n, max_episode_steps=max_steps, alpha=0.3)
    sync = SyncVectorEnv([lambda: gym.wrappers.TimeLimit(SliderEnv(alpha=0.3), max_steps)
                          for _ in range(n)])
    obs_a, _ = ours.reset(seed=1, options={"qpos": starts, "beta": betas})
    obs_b = np.stack([env.reset(options={"qpos": s, "beta": b})[0]
                      for env, s, b in zip(sync.envs, starts, betas)])
    sync._autoreset_envs[:] = False
    np.testing.assert_array_equal(obs_a, obs_b)
    for t in range(max_steps):
        actions = rng.uniform(-2.5, 2.5, (n, 2))
        a = ours.step(actions)
        b = sync.step(actions)
        np.testing.assert_allclose(a[0], b[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a[1], b[1], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(a[2], b[2])
        np.testing.assert_array_equal(a[3], b[3])
        for key in ("limit_active", "action_clipped"):
            np.testing.assert_array_equal(a[4][key], b[4][key])
        np.testing.assert_allclose(a[4]["reward_cost"], b[4]["reward_cost"], atol=1e-9)
    assert a[3].all()  # truncated by the time limit at step max_steps
    assert a[4]["limit_active"].any()
    # next-step autoreset: new starts, reward 0, no movement from the (ignored) actions
    obs, rewards, terminated, truncated, info = ours.step(np.full((n, 2), 2.0))
    assert ours.observation_space.contains(obs)
    np.testing.assert_array_equal(rewards, 0.0)
    assert not terminated.any() and not truncated.any()
    assert "reward_cost" not in info and not info["limit_active"].any()  # nobody stepped
    np.testing.assert_array_equal(ours.sim.qvel, 0.0)
    # each restarted sub-env has a newly drawn default task, as a SliderEnv reset gives it
    assert info["_beta"].all() and info["_coefficients"].all()
    np.testing.assert_array_equal(info["beta"], ours.betas)
    np.testing.assert_allclose(ours.betas, info["coefficients"] @ ours.dictionary.T,
                               rtol=1e-12)
    assert not np.isclose(ours.betas, betas).all(axis=1).any()


def test_vector_env_autoreset_restarts_like_a_fresh_single_env():
    """After an autoreset, a sub-env continues exactly like SliderEnv reset at the new start."""
    vec = SliderVectorEnv(num_envs=3, max_episode_steps=2)
    vec.reset(seed=4, options={"qpos": np.full((3, 2), 0.02)})
    rng = np.random.default_rng(4)
    for _ in range(2):
        vec.step(rng.uniform(-2, 2, (3, 2)))
    starts, *_ = vec.step(np.zeros((3, 2)))
    actions = rng.uniform(-2, 2, (2, 3, 2))
    after = [vec.step(a)[0] for a in actions]
    for i in range(3):
        env = SliderEnv()
        env.reset(options={"qpos": starts[i, :2]})
        for k in range(2):
            obs, *_ = env.step(actions[k, i])
            np.testing.assert_allclose(after[k][i], obs, rtol=0, atol=1e-12)


def test_vector_env_reset_mask_resets_only_the_masked():
    vec = SliderVectorEnv(num_envs=4)
    vec.reset(seed=0, options={"qpos": np.full((4, 2), 0.5)})
    moved, *_ = vec.step(np.full((4, 2), 1.0))
    mask = np.array([True, False, True, False])
    obs, _ = vec.reset(options={"reset_mask": mask, "qpos": np.full((4, 2), 0.25)})
    np.testing.assert_array_equal(obs[mask, :2], 0.25)
    np.testing.assert_array_equal(obs[mask, 2:], 0.0)
    np.testing.assert_array_equal(obs[~mask], moved[~mask])
    np.testing.assert_array_equal(vec.sim.qvel[mask], 0.0)
    assert np.all(vec.sim.qvel[~mask] > 0.5)


def test_vector_env_same_seed_same_bytes_and_fresh_arrays():
    def run(seed):
        vec = SliderVectorEnv(num_envs=6, max_episode_steps=5)
        vec.action_space.seed(seed)
        obs, _ = vec.reset(seed=seed, options={"beta": np.ones(25)})
        out, seen = [obs.tobytes()], [obs]
        for _ in range(12):
            obs, rewards, _, truncated, info = vec.step(vec.action_space.sample())
            out += [obs.tobytes(), rewards.tobytes(), truncated.tobytes()]
            seen.append(obs)
        return b"".join(out), seen, vec

    first, seen, vec = run(3)
    assert first == run(3)[0] and first != run(4)[0]
    assert not any(np.shares_memory(a, b) for a in seen for b in seen if a is not b)
    assert not any(np.shares_memory(a, vec.sim.qpos) for a in seen)


@pytest.mark.parametrize("duplicate", [lambda env: pickle.loads(pickle.dumps(env)),
                                       copy.deepcopy], ids=["pickle", "deepcopy"])
def test_vector_env_pickles_and_deepcopies(duplicate):
    def run(vec):
        vec.action_space.seed(5)
        obs, _ = vec.reset(seed=5, options={"beta": np.ones(25)})
        out = [obs.tobytes()]
        for _ in range(8):  # past the time limit, through an autoreset
            obs, rewards, _, truncated, _ = vec.step(vec.action_space.sample())
            out += [obs.tobytes(), rewards.tobytes(), truncated.tobytes()]
        return b"".join(out)

    vec = SliderVectorEnv(num_envs=3, max_episode_steps=4, alpha=0.5)
    vec.reset(seed=0)
    twin = duplicate(vec)
    assert twin is not vec and twin.sim is not vec.sim
    assert (twin.num_envs, twin.max_episode_steps, twin.alpha) == (3, 4, 0.5)
    assert run(twin) == run(vec)


@pytest.mark.parametrize("actions, message", [
    (np.zeros((3, 2)), r"actions: expected shape \(4, 2\)"),
    (np.zeros(8), r"actions: expected shape \(4, 2\)"),
    (np.array([[0, 0], [np.nan, 0], [0, 0], [0, np.inf]]),
     r"sub-env\(s\) \[1, 3\]"),
])
def test_vector_env_rejects_bad_actions(actions, message):
    vec = SliderVectorEnv(num_envs=4)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        vec.step(actions)


def test_vector_env_rejects_bad_options_and_arguments():
    vec = SliderVectorEnv(num_envs=4)
    with pytest.raises(RuntimeError, match="call reset"):
        vec.step(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"options\['qpos'\]: expected shape \(4, 2\)"):
        vec.reset(options={"qpos": np.full((3, 2), 0.5)})
    with pytest.raises(ValueError, match=r"options\['qpos'\]: expected a position inside"):
        vec.reset(options={"qpos": [[0.5, 0.5]] * 3 + [[2.0, 0.5]]})
    with pytest.raises(ValueError, match=r"reset_mask"):
        vec.reset(options={"reset_mask": np.zeros(4, dtype=bool)})
    with pytest.raises(ValueError, match="render_mode"):
        SliderVectorEnv(num_envs=2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="num_envs"):
        SliderVectorEnv(num_envs=0)


def test_vector_env_draws_default_tasks_from_its_seed():
    def reset(seed, **options):
        vec = SliderVectorEnv(num_envs=5)
        return vec, *vec.reset(seed=seed, options=options or None)

    vec, obs, info = reset(2)
    assert vec.has_task.all() and info["_beta"].all() and info["_coefficients"].all()
    np.testing.assert_allclose(info["beta"], info["coefficients"] @ vec.dictionary.T,
                               rtol=1e-12)
    assert len({row.tobytes() for row in info["beta"]}) == 5
    _, obs_again, again = reset(2)
    assert obs_again.tobytes() == obs.tobytes()
    assert again["beta"].tobytes() == info["beta"].tobytes()
    _, obs_given, given = reset(2, beta=np.ones(25))
    assert obs_given.tobytes() == obs.tobytes() and "coefficients" not in given
    mask = np.array([True, False, True, False, False])
    before = vec.betas
    _, info = vec.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(info["_beta"], mask)
    np.testing.assert_array_equal(vec.betas[~mask], before[~mask])
    assert not np.isclose(vec.betas[mask], before[mask]).all(axis=1).any()
