"""The arm envs: ifc/Arm-v0, its vector env and batched rollouts, the tasks on the hand."""

import inspect
import pickle
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv

from ifc_bench import envs
from ifc_bench.envs.arm import ArmEnv
from ifc_bench.envs.arm_vector import ArmVectorEnv
from ifc_bench.envs.batch import batch_policy_rollout, batch_rollout
from ifc_bench.envs.gl import gl_status
from ifc_bench.envs.policy import DemonstratorPolicy
from ifc_bench.envs.rollout import rollout
from ifc_bench.ifc import RBFFeatures, mix

N_STEPS = 60


@pytest.fixture(scope="module")
def tasks():
    """Strong tasks from poses near the joint limits and inside them, hands in and out of the box."""
    rng = np.random.default_rng(5)
    env = ArmEnv()
    betas = rng.normal(0.0, 3.0, size=(16, 25))
    starts = rng.uniform(env.observation_space.low[:2], env.observation_space.high[:2], (16, 2))
    starts[:2] = [[-1.2, 0.1], [2.695, 2.995]]  # at and in the margins
    return betas, starts


def test_registered_beside_the_slider():
    spec = gym.spec(envs.ARM_ID)
    assert spec.entry_point == "ifc_bench.envs.make:make_arm"
    assert spec.vector_entry_point == "ifc_bench.envs.arm_vector:ArmVectorEnv"
    assert spec.max_episode_steps == 100
    env = gym.make("ifc/Arm-v0")
    assert isinstance(env.unwrapped, ArmEnv)
    np.testing.assert_array_equal(env.observation_space.low[:2], [-1.2, 0.1])
    np.testing.assert_array_equal(env.action_space.high, [2.0, 2.0])


def test_reward_is_the_hands_cost_and_velocity():
    env = ArmEnv(alpha=0.3)
    beta = np.random.default_rng(0).normal(0, 0.2, 25)
    obs, info = env.reset(options={"qpos": [0.4, 1.6], "beta": beta})
    x0 = env.hand(obs)
    assert info["reward_cost"] == pytest.approx(-RBFFeatures().phi(x0) @ beta, abs=1e-15)
    obs, reward, _, _, info = env.step([0.5, -0.7])
    x1 = env.hand(obs)
    v = (x1 - x0) / env.dt
    assert info["reward_cost"] == pytest.approx(-RBFFeatures().phi(x1) @ beta, abs=1e-14)
    assert info["reward_velocity"] == pytest.approx(-0.3 * v @ v, rel=1e-12)
    assert reward == pytest.approx(info["reward_cost"] + info["reward_velocity"], rel=1e-12)
    # the hand moved, not the joint state: their velocities differ
    assert not np.allclose(v, (obs[:2] - [0.4, 1.6]) / env.dt, atol=1e-3)


def test_default_task_is_a_mixture_of_the_primitives_on_the_hand():
    env = ArmEnv()
    _, info = env.reset(seed=3)
    np.testing.assert_allclose(info["beta"], mix(env.dictionary, info["coefficients"]))
    _, again = ArmEnv().reset(seed=3)
    np.testing.assert_array_equal(info["beta"], again["beta"])


def _singles(betas, starts, lam, n_steps):
    env = ArmEnv()
    return [rollout(env, DemonstratorPolicy.for_env(env, b, lam=lam), s, n_steps)
            for b, s in zip(betas, starts)]


def test_batched_rollouts_match_the_single_env_on_the_demonstrators_tasks(tasks):
    starts = tasks[1]
    env = ArmEnv()
    betas = np.stack([env.reset(seed=i)[1]["beta"] for i in range(len(starts))])
    batch = batch_rollout(betas, starts, 100, lam=1.0, body="arm")
    for i, single in enumerate(_singles(betas, starts, 1.0, 100)):
        for field in ("positions", "commands", "raw_commands"):
            np.testing.assert_allclose(getattr(batch, field)[i], getattr(single, field),
                                       rtol=0, atol=1e-12)
        np.testing.assert_array_equal(batch.limit[i], single.limit)
    assert batch.limit.any()


def test_batched_rollouts_match_the_single_env_at_limits_and_saturation(tasks):
    betas, starts = tasks
    batch = batch_rollout(betas, starts, N_STEPS, lam=1.5, body="arm")
    for i, single in enumerate(_singles(betas, starts, 1.5, N_STEPS)):
        np.testing.assert_allclose(batch.positions[i], single.positions, rtol=0, atol=1e-12)
        # numpy's vectorised sin/cos may round the last bit differently for a batch than for
        # one pose; these strong tasks' command fields (|∂u/∂q| ~ 50) amplify that ~1e-13
        # position difference to ~2e-11 in the commands (measured)
        np.testing.assert_allclose(batch.raw_commands[i], single.raw_commands, rtol=0,
                                   atol=1e-10)
        np.testing.assert_array_equal(batch.limit[i], single.limit)
        np.testing.assert_array_equal(batch.clipped[i], single.clipped)
    assert batch.limit.any() and batch.clipped.any() and not batch.limit.all()
    # a policy that commands rest keeps the arms away from the limits still
    policy = batch_policy_rollout(lambda q: np.zeros_like(q), starts[2:], 5, body="arm")
    np.testing.assert_allclose(policy.positions, np.repeat(starts[2:, None], 6, axis=1),
                               atol=1e-12)


def test_batched_rollouts_are_deterministic_whatever_the_threads(tasks):
    betas, starts = tasks
    a = batch_rollout(betas, starts, 20, lam=1.0, body="arm", n_threads=1, chunk_size=4)
    b = batch_rollout(betas, starts, 20, lam=1.0, body="arm", n_threads=2, chunk_size=4)
    assert a.positions.tobytes() == b.positions.tobytes()


def test_vector_env_matches_sync_vector_env_of_single_envs(tasks):
    betas, starts = (t[:5] for t in tasks)
    n, max_steps = 5, 4
    ours = gym.make_vec("ifc/Arm-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        max_episode_steps=max_steps)
    assert isinstance(ours.unwrapped, ArmVectorEnv)
    sync = SyncVectorEnv([lambda: gym.wrappers.TimeLimit(ArmEnv(), max_steps)
                          for _ in range(n)])
    obs_a, info_a = ours.reset(options={"qpos": starts, "beta": betas})
    obs_b = np.stack([e.reset(options={"qpos": s, "beta": b})[0]
                      for e, s, b in zip(sync.envs, starts, betas)])
    sync._autoreset_envs[:] = False
    np.testing.assert_array_equal(obs_a, obs_b)
    rng = np.random.default_rng(1)
    for _ in range(max_steps):
        actions = rng.uniform(-2.5, 2.5, (n, 2))
        a, b = ours.step(actions), sync.step(actions)
        np.testing.assert_allclose(a[0], b[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a[1], b[1], rtol=0, atol=1e-9)
        np.testing.assert_allclose(a[4]["reward_cost"], b[4]["reward_cost"], atol=1e-9)
        np.testing.assert_array_equal(a[4]["action_clipped"], b[4]["action_clipped"])
    assert a[3].all()


def test_pickle_rebuilds_an_arm_that_steps_identically():
    env = ArmEnv()
    twin = pickle.loads(pickle.dumps(env))
    assert isinstance(twin, ArmEnv)
    a, b = env.reset(seed=2), twin.reset(seed=2)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(env.step([1.0, -1.0])[0], twin.step([1.0, -1.0])[0])


def test_documented_defaults_match_the_signature():
    rows = re.findall(r"^\s*\| `(\w+)`\s*\|[^|]*\|\s*`([^`]*)`", ArmEnv.__doc__, re.M)
    documented = {name: eval(value) for name, value in rows}
    signature = {name: p.default for name, p in
                 inspect.signature(ArmEnv.__init__).parameters.items() if name != "self"}
    assert documented == signature


def test_bad_inputs_name_the_argument():
    env = ArmEnv()
    with pytest.raises(ValueError, match=r"action: .*'vel_shoulder', 'vel_elbow'.*rad/s"):
        env.reset(seed=0) and env.step([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="qpos"):
        env.reset(options={"qpos": [3.0, 0.5]})
    with pytest.raises(ValueError, match=r"qpos0: expected shape \(2, 2\)"):
        batch_rollout(np.zeros((2, 25)), np.zeros((2, 3)), 3, lam=1.0, body="arm")
    with pytest.raises(ValueError, match="body: expected one of"):
        batch_rollout(np.zeros((2, 25)), np.zeros((2, 2)), 3, lam=1.0, body="octopus")


@pytest.mark.skipif(not gl_status()[0], reason="no OpenGL backend")
def test_render_shows_the_cost_the_arm_and_the_hands_trail():
    env = ArmEnv(render_mode="rgb_array", width=96, height=96)
    env.reset(options={"qpos": [0.9, 1.5], "beta": None})
    plain = env.render()
    env.reset(options={"qpos": [0.9, 1.5], "beta": 0.3 * np.ones(25)})
    for _ in range(15):
        env.step([1.0, 0.5])
    frame = env.render()
    assert frame.shape == (96, 96, 3) and frame.dtype == np.uint8
    assert np.abs(frame.astype(int) - plain.astype(int)).max() > 50   # cost map and trail
    assert env._trail[0] == pytest.approx([0.9, 1.5])                # kept in joint space


def test_an_unsupported_render_mode_names_the_arm():
    with pytest.raises(ValueError, match="render_mode: got 'human'; ArmEnv supports None or"):
        ArmEnv(render_mode="human")
