"""The single env SliderEnv: API checks, physics contract, limit mask, bad inputs, documentation."""

import ast
import copy
import importlib
import inspect
import pickle
import re
import warnings

from ifc_bench import envs
import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from ifc_bench.assets import asset_path
from ifc_bench.envs.policy import DemonstratorPolicy
from ifc_bench.envs.rollout import rollout
from ifc_bench.envs.errors import SimulationInstabilityError, UnsupportedRenderModeError
from ifc_bench.envs.slider import SliderEnv
from ifc_bench.ifc import RBFFeatures, mix
from ifc_bench.ifc.primitives import default_dictionary

IFC_IDS = sorted(spec_id for spec_id in gym.registry if spec_id.startswith("ifc/"))


def unstable_xml(tmp_path):
    """The shipped MJCF made unstable: 10x lighter, 5x stiffer servo, explicit Euler."""
    text = asset_path().read_text()
    text = (text.replace('integrator="implicitfast"', 'integrator="Euler"')
            .replace('mass="0.1"', 'mass="0.01"').replace('kv="20"', 'kv="100"'))
    path = tmp_path / "unstable.xml"
    path.write_text(text)
    return path


# ---------------------------------------------------------------- registration and API checks

def test_ids_are_registered_once_and_reimport_is_idempotent():
    assert IFC_IDS == ["ifc/Arm-v0", "ifc/Slider-v0"]
    spec = gym.spec("ifc/Slider-v0")
    assert spec.entry_point == "ifc_bench.envs.make:make_slider"
    assert spec.vector_entry_point == "ifc_bench.envs.vector:SliderVectorEnv"
    assert spec.max_episode_steps == 100
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an "Overriding environment" warning would fail
        importlib.reload(envs)
    assert sorted(i for i in gym.registry if i.startswith("ifc/")) == IFC_IDS


@pytest.mark.parametrize("env_id", IFC_IDS)
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")  # velocities in m/s
@pytest.mark.filterwarnings("ignore:.*maximum value is infinity")  # q̇ is unbounded, as Reacher's
@pytest.mark.filterwarnings("ignore:.*minimum value is -infinity")
def test_check_env_passes(env_id):
    from ifc_bench.envs.gl import gl_status

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=not gl_status()[0])
    env.close()


def test_module_prefixed_id_works():
    env = gym.make("ifc_bench.envs:ifc/Slider-v0")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4,)


def test_spaces_come_from_the_model():
    env = SliderEnv()
    assert env.observation_space == gym.spaces.Box(np.array([0, 0, -np.inf, -np.inf]),
                                                   np.array([1, 1, np.inf, np.inf]),
                                                   (4,), np.float64)
    assert env.action_space == gym.spaces.Box(-2.0, 2.0, (2,), np.float64)
    assert env.dt == pytest.approx(0.02)
    assert env.metadata["render_fps"] == 50
    assert env.metadata["render_modes"] == ["rgb_array"]
    np.testing.assert_array_equal(env.ctrl_range, [[-2, 2], [-2, 2]])
    assert SliderEnv(frame_skip=5).dt == pytest.approx(0.01)


def test_asset_path_points_at_the_shipped_mjcf():
    path = asset_path()
    assert path.name == "slider.xml" and path.is_file()
    with pytest.raises(FileNotFoundError, match="no asset 'nope.xml'"):
        asset_path("nope.xml")


def test_the_mjcf_names_everything():
    model = mujoco.MjModel.from_xml_path(str(asset_path()))
    for objtype, names in [
        (mujoco.mjtObj.mjOBJ_JOINT, ["slide_x", "slide_y"]),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, ["vel_x", "vel_y"]),
        (mujoco.mjtObj.mjOBJ_BODY, ["mass"]),
        (mujoco.mjtObj.mjOBJ_CAMERA, ["top_down", "oblique"]),
        (mujoco.mjtObj.mjOBJ_MATERIAL, ["floor", "mass"]),
        (mujoco.mjtObj.mjOBJ_TEXTURE, ["floor"]),
        (mujoco.mjtObj.mjOBJ_SENSOR, ["pos_x", "pos_y"]),
    ]:
        for name in names:
            assert mujoco.mj_name2id(model, objtype, name) >= 0, name
    for geom in range(model.ngeom):
        assert model.geom(geom).name, f"geom {geom} has no name"


# ---------------------------------------------------------------- documentation

def documented_arguments(cls):
    """Parse the '## Arguments' table of a class docstring: {name: default}."""
    section = cls.__doc__.split("## Arguments")[1].split("##")[0]
    rows = re.findall(r"^\s*\|\s*`(\w+)`\s*\|[^|]*\|\s*`([^`]*)`\s*\|", section, re.MULTILINE)
    return {name: ast.literal_eval(default) for name, default in rows}


def test_documented_defaults_match_the_signature():
    documented = documented_arguments(SliderEnv)
    signature = {name: p.default for name, p in
                 inspect.signature(SliderEnv.__init__).parameters.items() if name != "self"}
    assert documented == signature


def test_docstring_has_the_gymnasium_sections():
    for section in ["Description", "Action Space", "Observation Space", "Rewards",
                    "Starting State", "Episode End", "Arguments", "Version History"]:
        assert f"## {section}" in SliderEnv.__doc__, section


# ---------------------------------------------------------------- reset, task, reward

def test_reset_places_the_mass_at_rest_at_qpos():
    env = SliderEnv()
    obs, info = env.reset(options={"qpos": [0.25, 0.75]})
    np.testing.assert_array_equal(obs, [0.25, 0.75, 0.0, 0.0])
    np.testing.assert_array_equal(env.data.joint("slide_x").qpos, [0.25])
    np.testing.assert_array_equal(env.data.qvel, [0.0, 0.0])
    assert set(info) == {"beta", "coefficients", "reward_cost"}  # the default task


def test_random_start_covers_the_space_and_follows_the_seed():
    env = SliderEnv()
    starts = np.array([env.reset(seed=s)[0][:2] for s in range(200)])
    assert starts.min() >= 0 and starts.max() <= 1
    assert starts.min() < 0.05 and starts.max() > 0.95
    again = np.array([env.reset(seed=s)[0][:2] for s in range(200)])
    assert starts.tobytes() == again.tobytes()


def test_reward_is_minus_cost_and_velocity_penalty():
    env = SliderEnv(alpha=0.5)
    features = env.features
    beta = np.linspace(-1, 1, features.n_features)
    obs, info = env.reset(options={"qpos": [0.3, 0.6], "beta": beta})
    obs = obs[:2]
    assert info["reward_cost"] == pytest.approx(-(features.phi(obs) @ beta))
    new, reward, terminated, truncated, info = env.step(np.array([0.5, -0.25]))
    new = new[:2]
    cost = features.phi(new) @ beta
    velocity = (new - obs) / env.dt
    assert info["reward_cost"] == pytest.approx(-cost)
    assert info["reward_velocity"] == pytest.approx(-0.5 * velocity @ velocity)
    assert reward == pytest.approx(info["reward_cost"] + info["reward_velocity"])
    assert not terminated and not truncated


def test_task_from_dictionary_and_coefficients_is_d_times_a():
    env = SliderEnv()
    rng = np.random.default_rng(0)
    dictionary, coefficients = rng.normal(size=(25, 6)), rng.normal(size=6)
    _, info = env.reset(options={"qpos": [0.5, 0.5], "dictionary": dictionary,
                                 "coefficients": coefficients})
    np.testing.assert_allclose(env.beta, mix(dictionary, coefficients))
    np.testing.assert_array_equal(info["coefficients"], coefficients)


def test_a_plain_make_draws_a_default_task_at_each_reset():
    env = gym.make("ifc/Slider-v0")
    base = env.unwrapped
    _, info = env.reset(seed=0)
    coefficients = info["coefficients"]
    assert coefficients.shape == (6,) and 2 <= np.count_nonzero(coefficients) <= 3
    assert np.all((coefficients == 0) | ((coefficients >= 0.5) & (coefficients <= 1.5)))
    np.testing.assert_allclose(info["beta"], base.dictionary @ coefficients, rtol=1e-12)
    np.testing.assert_array_equal(base.beta, info["beta"])
    np.testing.assert_array_equal(base.dictionary, default_dictionary(base.features))
    rewards = [env.step(np.zeros(2))[1] for _ in range(3)]
    assert all(r != 0.0 for r in rewards)
    _, again = env.reset(seed=0)
    assert again["beta"].tobytes() == info["beta"].tobytes()
    tasks = {env.reset()[1]["beta"].tobytes() for _ in range(5)}
    assert len(tasks) == 5  # each reset draws a new one


def test_the_seed_gives_the_same_start_with_or_without_a_drawn_task():
    env = SliderEnv()
    drawn, _ = env.reset(seed=4)
    given, _ = env.reset(seed=4, options={"beta": np.ones(25)})
    assert drawn.tobytes() == given.tobytes()


def test_options_set_the_task_for_that_reset_and_none_clears_it():
    env = SliderEnv()
    beta = np.ones(25)
    _, info = env.reset(options={"beta": beta})
    np.testing.assert_array_equal(env.beta, beta)
    np.testing.assert_array_equal(info["beta"], beta)
    assert "coefficients" not in info  # a bare β is no mixture
    _, reward, *_ = env.step(np.zeros(2))
    assert reward != 0.0
    _, info = env.reset(options={"beta": None})
    assert env.beta is None and info == {}
    _, reward, _, _, info = env.step(np.zeros(2))
    assert reward == 0.0 and "reward_cost" not in info
    env.reset()
    assert env.beta is not None and not np.array_equal(env.beta, beta)  # drawn again


# ---------------------------------------------------------------- physics contract

def test_velocity_tracks_the_command():
    env = SliderEnv()
    env.reset(options={"qpos": [0.2, 0.8]})
    for _ in range(3):
        obs, *_ = env.step(np.array([0.5, -0.25]))
    np.testing.assert_allclose(env.data.qvel, [0.5, -0.25], rtol=1e-3)
    np.testing.assert_array_equal(obs[2:], env.data.qvel)  # the observed velocity
    before = obs
    after, *_ = env.step(np.array([0.5, -0.25]))
    np.testing.assert_allclose((after[:2] - before[:2]) / env.dt, [0.5, -0.25], rtol=1e-3)


def test_the_observation_is_the_whole_state():
    """Two histories that end in the same [q, q̇] continue alike; the same q with another q̇
    does not, by a quarter of a step: why the velocity is observed."""
    def arrive(command):  # at (0.5, 0.5), moving at `command` after 5 steps
        env = SliderEnv()
        env.reset(options={"qpos": np.array([0.5, 0.5]) - 5 * env.dt * np.array(command)})
        for _ in range(5):
            obs, *_ = env.step(np.array(command))
        return env, obs

    moving, obs = arrive([1.0, 0.0])
    np.testing.assert_allclose(obs, [0.5, 0.5, 1.0, 0.0], atol=1e-2)
    twin = SliderEnv()  # the same state, set directly: no history at all
    twin.reset(options={"qpos": obs[:2]})
    twin.data.qvel[:] = obs[2:]
    mujoco.mj_forward(twin.model, twin.data)
    still = SliderEnv()
    still.reset(options={"qpos": obs[:2]})  # the same position, at rest
    back = np.array([-1.0, 0.0])
    after = moving.step(back)[0]
    np.testing.assert_allclose(twin.step(back)[0], after, rtol=0, atol=1e-12)
    lag = (after[0] - still.step(back)[0][0]) / (moving.dt * 1.0)  # in steps at 1 m/s
    assert 0.15 < lag < 0.35


def test_random_commands_stay_stable_and_inside_the_space():
    """Long rollouts of random, bang-bang and out-of-range commands: never unstable, never out."""
    env = SliderEnv()
    rng = np.random.default_rng(1)
    low, high = env.action_space.low, env.action_space.high
    for episode in range(4):
        env.reset(seed=episode)
        for t in range(1500):
            kind = (t // 100) % 3
            if kind == 0:
                action = rng.uniform(low, high)
            elif kind == 1:
                action = rng.choice([-1.0, 1.0], size=2) * high
            else:
                action = rng.uniform(2.5 * low, 2.5 * high)  # clamped by MuJoCo
            obs, _, _, _, info = env.step(action)
            assert env.observation_space.contains(obs), (episode, t, obs)
            assert np.all(np.abs(env.data.qvel) <= high + 1e-6), (episode, t, env.data.qvel)
        assert not any(env.data.warning.number)


def test_out_of_range_action_is_clamped_by_mujoco_and_reported():
    env = SliderEnv()
    env.reset(options={"qpos": [0.5, 0.5]})
    _, _, _, _, info = env.step(np.array([3.0, 0.1]))
    np.testing.assert_array_equal(info["action_clipped"], [True, False])
    clamped = SliderEnv()
    clamped.reset(options={"qpos": [0.5, 0.5]})
    clamped.step(np.array([2.0, 0.1]))
    np.testing.assert_array_equal(env.data.qpos, clamped.data.qpos)
    _, _, _, _, info = env.step(np.array([0.0, 0.0]))
    np.testing.assert_array_equal(info["action_clipped"], [False, False])


def efc_limit_flags(model, data, n_substeps, ctrl):
    """Ground truth: step one substep at a time and read MuJoCo's constraint rows."""
    active = np.zeros(2, dtype=bool)
    data.ctrl[:] = ctrl
    for _ in range(n_substeps):
        mujoco.mj_step(model, data)
        for row in range(data.nefc):
            if data.efc_type[row] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT:
                active[data.efc_id[row]] = True
    return active


def test_limit_active_matches_mujocos_constraint_rows():
    env = SliderEnv()
    model, data = env.model, mujoco.MjData(env.model)
    rng = np.random.default_rng(2)
    seen = np.zeros(2, dtype=int)
    for episode in range(6):
        start = rng.uniform(0, 1, 2) if episode else np.array([0.0, 1.0])  # bounds included
        env.reset(options={"qpos": start})
        mujoco.mj_resetData(model, data)
        data.qpos[:] = start
        mujoco.mj_forward(model, data)
        for t in range(150):
            action = rng.choice([-2.0, -0.3, 0.0, 0.4, 2.0], size=2)
            _, _, _, _, info = env.step(action)
            expected = efc_limit_flags(model, data, env.frame_skip, action)
            np.testing.assert_array_equal(data.qpos, env.data.qpos)
            np.testing.assert_array_equal(info["limit_active"], expected, err_msg=f"{t}")
            seen += expected
    assert np.all(seen > 20)  # the walls were hit on both axes


def test_limit_is_reported_at_the_wall_and_not_in_the_middle():
    env = SliderEnv()
    env.reset(options={"qpos": [0.5, 0.5]})
    _, _, _, _, info = env.step(np.array([0.3, 0.0]))
    np.testing.assert_array_equal(info["limit_active"], [False, False])
    env.reset(options={"qpos": [0.02, 0.5]})
    _, _, _, _, info = env.step(np.array([-1.0, 0.0]))
    np.testing.assert_array_equal(info["limit_active"], [True, False])


def test_instability_raises_and_keeps_raising(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs the warning to ./MUJOCO_LOG.TXT
    env = SliderEnv(xml_file=unstable_xml(tmp_path))
    env.reset(options={"qpos": [0.5, 0.5]})
    with pytest.raises(SimulationInstabilityError, match="mjWARN_BAD"):
        env.step(np.array([1.0, 1.0]))
    with pytest.raises(SimulationInstabilityError):
        env.step(np.array([0.0, 0.0]))
    assert issubclass(SimulationInstabilityError, RuntimeError)


def test_rollout_through_the_wrapped_env_and_time_limit():
    env = gym.make("ifc/Slider-v0")
    features = RBFFeatures()
    beta = np.zeros(25)
    beta[0] = -3.0  # a well at the corner (0, 0)
    policy = DemonstratorPolicy.for_env(env, beta, lam=1.0)
    result = rollout(env, policy, [0.6, 0.7], 100, beta=beta)
    assert result.positions.shape == (101, 2) and result.rewards.shape == (100,)
    trajectory = result.trajectory()
    assert len(trajectory) == 100 and trajectory.dt == pytest.approx(0.02)
    assert np.linalg.norm(result.positions[-1]) < np.linalg.norm(result.positions[0])
    np.testing.assert_array_equal(result.mask, result.limit | result.clipped)
    np.testing.assert_allclose(result.raw_commands[0],
                               -features.jacobian(result.positions[0]).T @ beta)
    with pytest.raises(RuntimeError, match="ended the episode after 100 of 101"):
        rollout(env, policy, [0.6, 0.7], 101)


# ---------------------------------------------------------------- data hygiene, determinism

def test_observations_share_no_memory_with_the_simulation():
    env = SliderEnv()
    obs, _ = env.reset(seed=0)
    assert not np.shares_memory(obs, env.data.qpos)
    step_obs, _, _, _, info = env.step(np.array([0.1, 0.1]))
    assert not np.shares_memory(step_obs, env.data.qpos)
    before = env.data.qpos.copy()
    obs[:] = -5.0
    step_obs[:] = -5.0
    info["limit_active"][:] = True
    np.testing.assert_array_equal(env.data.qpos, before)
    _, _, _, _, info2 = env.step(np.array([0.1, 0.1]))
    assert not np.shares_memory(info["limit_active"], info2["limit_active"])
    assert not info2["limit_active"].any()


def test_same_seed_same_bytes():
    def run(seed):
        env = SliderEnv()
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed, options={"beta": np.linspace(0, 1, 25)})
        out = [obs.tobytes()]
        for _ in range(50):
            obs, reward, _, _, info = env.step(env.action_space.sample())
            out += [obs.tobytes(), np.float64(reward).tobytes(), info["limit_active"].tobytes()]
        return b"".join(out)

    assert run(7) == run(7)
    assert run(7) != run(8)


def _episode_bytes(env, seed, n_steps=30):
    """Observations, rewards and limit flags of an episode from reset(seed) under seeded actions."""
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed, options={"beta": np.linspace(0, 1, 25)})
    out = [obs.tobytes()]
    for _ in range(n_steps):
        obs, reward, _, _, info = env.step(env.action_space.sample())
        out += [obs.tobytes(), np.float64(reward).tobytes(), info["limit_active"].tobytes()]
    return b"".join(out)


@pytest.mark.parametrize("duplicate", [lambda env: pickle.loads(pickle.dumps(env)),
                                       copy.deepcopy], ids=["pickle", "deepcopy"])
def test_pickle_and_deepcopy_rebuild_an_env_that_steps_identically(duplicate):
    env = SliderEnv(frame_skip=5, alpha=0.5)
    env.reset(seed=1)
    env.step(np.array([1.0, -1.0]))  # a state of its own, which the copy does not carry
    twin = duplicate(env)
    assert twin is not env and twin.data is not env.data
    assert (twin.frame_skip, twin.alpha) == (5, 0.5)
    assert _episode_bytes(twin, 7) == _episode_bytes(env, 7)


def test_a_made_env_pickles_with_its_wrappers():
    env = gym.make("ifc/Slider-v0", alpha=0.25)
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.alpha == 0.25 and twin._max_episode_steps == 100  # TimeLimit
    assert _episode_bytes(twin, 3) == _episode_bytes(env, 3)


# ---------------------------------------------------------------- bad inputs

@pytest.mark.parametrize("action, message", [
    (np.zeros(3), r"action: expected shape \(2,\).*got shape \(3,\)"),
    (np.zeros((1, 2)), r"got shape \(1, 2\)"),
    (0.5, r"got shape \(\)"),
    (np.array([np.nan, 0.0]), "action: expected finite velocities"),
    (np.array([0.0, np.inf]), "action: expected finite velocities"),
    (np.array([-np.inf, 0.0]), "action: expected finite velocities"),
])
def test_bad_actions_raise_clear_errors(action, message):
    env = SliderEnv()
    env.reset(options={"qpos": [0.5, 0.5]})
    with pytest.raises(ValueError, match=message):
        env.step(action)
    np.testing.assert_array_equal(env.data.qpos, [0.5, 0.5])  # nothing was simulated
    assert env.data.time == 0.0


@pytest.mark.parametrize("options, error, message", [
    ({"qpos": [1.2, 0.5]}, ValueError, r"options\['qpos'\]: expected a position inside"),
    ({"qpos": [-1e-9, 0.5]}, ValueError, "inside the state space"),
    ({"qpos": [0.5]}, ValueError, r"options\['qpos'\]: expected shape \(2,\)"),
    ({"qpos": [np.nan, 0.5]}, ValueError, "expected finite values"),
    ({"qpos": "middle"}, ValueError, r"options\['qpos'\]"),
    ({"beta": np.zeros(24)}, ValueError, r"options\['beta'\]: expected shape \(25,\)"),
    ({"beta": np.full(25, np.nan)}, ValueError, "expected finite values"),
    ({"dictionary": np.zeros((25, 3))}, ValueError, "missing \\['coefficients'\\]"),
    ({"coefficients": np.zeros(3)}, ValueError, "missing \\['dictionary'\\]"),
    ({"dictionary": np.zeros((24, 3)), "coefficients": np.zeros(3)}, ValueError,
     r"options\['dictionary'\]: expected shape \(25, K\)"),
    ({"dictionary": np.zeros((25, 3)), "coefficients": np.zeros(4)}, ValueError,
     r"options\['coefficients'\]: expected shape \(3,\)"),
    ({"beta": np.zeros(25), "dictionary": np.zeros((25, 3)), "coefficients": np.zeros(3)},
     ValueError, "either 'beta' or 'dictionary'"),
    ({"start": [0.5, 0.5]}, ValueError, r"unknown key\(s\) \['start'\]"),
    ([0.5, 0.5], TypeError, "options: expected a dict or None, got list"),
])
def test_bad_reset_options_raise_clear_errors(options, error, message):
    env = SliderEnv()
    with pytest.raises(error, match=message):
        env.reset(options=options)


@pytest.mark.parametrize("kwargs, message", [
    ({"render_mode": "human"}, "render_mode: got 'human'; SliderEnv supports None or"),
    ({"frame_skip": 0}, "frame_skip: expected an int >= 1"),
    ({"frame_skip": 2.5}, "frame_skip: expected an int >= 1"),
    ({"alpha": -1.0}, "alpha: expected a finite value >= 0"),
    ({"features": RBFFeatures(grid=(3,), low=(0,), high=(1,))}, "features: expected ifc"),
    ({"render_mode": "rgb_array", "visual": "ugly"}, "visual: expected one of"),
    ({"render_mode": "rgb_array", "camera": "side"}, "camera: expected one of"),
    ({"render_mode": "rgb_array", "width": 0}, "width: expected a positive int"),
])
def test_bad_constructor_arguments_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SliderEnv(**kwargs)


@pytest.mark.parametrize("make", [
    lambda: gym.make("ifc/Slider-v0", render_mode="human"),
    lambda: gym.make_vec("ifc/Slider-v0", num_envs=2, vectorization_mode="sync",
                         render_mode="human"),
    lambda: gym.make_vec("ifc/Slider-v0", num_envs=2, vectorization_mode="vector_entry_point",
                         render_mode="human"),
], ids=["make", "make_vec sync", "make_vec vector_entry_point"])
def test_human_rendering_is_refused_when_the_env_is_made(make):
    with pytest.raises(UnsupportedRenderModeError, match=r"render_mode: got 'human'; \w+ "
                       r"supports (only )?None"):
        make()


def test_make_keeps_rgb_array_list_through_render_collection():
    env = gym.make("ifc/Slider-v0", render_mode="rgb_array_list")
    assert env.render_mode == "rgb_array_list" and env.unwrapped.render_mode == "rgb_array"
    assert isinstance(env.unwrapped, SliderEnv)


def test_missing_or_wrong_mjcf_is_rejected(tmp_path):
    with pytest.raises(FileNotFoundError, match="xml_file: no MJCF file"):
        SliderEnv(xml_file=tmp_path / "missing.xml")
    renamed = tmp_path / "renamed.xml"
    renamed.write_text(asset_path().read_text().replace('"slide_y"', '"slide_z"'))
    with pytest.raises(ValueError, match="on joint 'slide_y', got mjSENS_JOINTPOS on 'slide_z'"):
        SliderEnv(xml_file=renamed)
    no_sensors = tmp_path / "no_sensors.xml"
    text = asset_path().read_text()
    no_sensors.write_text(text[:text.index("<sensor>")] + text[text.index("</sensor>") + 9:])
    env = SliderEnv(xml_file=no_sensors)  # the position sensors are added
    env.reset(options={"qpos": [0.005, 0.5]})
    np.testing.assert_array_equal(env.step(np.zeros(2))[4]["limit_active"], [True, False])
