"""Benchmark of the MuJoCo body (issue targets of envs/), written as JSON.

    python -m benchmarks.bench_env --out bench_env.json

Every figure is a median over repeats, with its anchors measured in the same run:

- closed-loop batched demonstration generation (``envs.batch_rollout``), in
  demo-control-steps/s at frame_skip 10 (target >= 300,000), against open-loop physics of
  many masses in one model (the same commands replayed, one thread) and against one
  closed-loop trajectory at a time in a plain Python loop (``envs.rollout`` on SliderEnv);
  workload: the default dictionary's 2-3-primitive mixtures (the experiments' tasks), and a
  stress workload (random β ~ N(0, 3²): walls and saturated commands most of the time);
- one SliderEnv.step against a bare ``mj_step(nstep=frame_skip)`` loop driving the same model
  with the same starts and actions, the demonstrator's, replayed (target: within 10%); for
  both workloads, without and with a task (the reward then costs φ(q) each step);
- rendering frames/s at 480x480 with the fast preset (``SliderEnv.render``: heat map, mass,
  trail), target >= 200, against MuJoCo's defaults (``mujoco.Renderer`` as it comes: 4x MSAA,
  shadows) on the same scene.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

from ifc_bench import envs  # noqa: F401 - chooses MUJOCO_GL before mujoco is imported
import mujoco
import numpy as np

from ifc_bench.assets import asset_path
from ifc_bench.envs.batch import batch_rollout
from ifc_bench.envs.gl import gl_status
from ifc_bench.envs.policy import DemonstratorPolicy
from ifc_bench.envs.rollout import rollout
from ifc_bench.envs.slider import SliderEnv
from ifc_bench.ifc import RBFFeatures, mix

from ifc_bench.eval.primitives import default_dictionary, sample_mixtures

from .physics import open_loop_seconds
from .timing import median_time

FRAME_SKIP, T, LAM = 10, 100, 1.0
TARGETS = {"demo_steps_per_s": 300_000, "step_overhead": 0.10, "render_fps": 200}


def _tasks(workload, n, seed=0):
    """(betas (n, F), starts (n, 2)) of a workload."""
    rng = np.random.default_rng(seed)
    features = RBFFeatures()
    if workload == "paper":
        betas = mix(default_dictionary(features), sample_mixtures(rng, n))
    else:
        betas = rng.normal(0.0, 3.0, (n, features.n_features))
    return betas, rng.uniform(0.0, 1.0, (n, 2))


def demo_generation(workload, n, repeats):
    """Closed-loop batched demonstrations vs open-loop physics vs one-at-a-time Python."""
    betas, starts = _tasks(workload, n)
    start = time.perf_counter()
    batch = batch_rollout(betas, starts, T, lam=LAM, frame_skip=FRAME_SKIP)  # compiles
    first_call_s = time.perf_counter() - start
    steps = n * T
    batched_s = median_time(lambda: batch_rollout(betas, starts, T, lam=LAM), repeats)
    one_thread_s = median_time(lambda: batch_rollout(betas, starts, T, lam=LAM, n_threads=1),
                           repeats)
    open_loop_s = open_loop_seconds(batch.commands, starts, repeats, frame_skip=FRAME_SKIP)
    env = SliderEnv(frame_skip=FRAME_SKIP)
    k = 10

    def singles():
        for i in range(k):
            rollout(env, DemonstratorPolicy.for_env(env, betas[i], LAM), starts[i], T)
    single_s = median_time(singles, repeats)
    figure = steps / batched_s
    return {
        "workload": workload, "n_demos": n, "n_steps": T, "frame_skip": FRAME_SKIP,
        "threads": os.cpu_count(),
        "fraction_limit_active": float(batch.limit.mean()),
        "fraction_clipped": float(batch.clipped.mean()),
        "demo_steps_per_s": figure,
        "target": TARGETS["demo_steps_per_s"],
        "meets_target": figure >= TARGETS["demo_steps_per_s"],
        "first_call_s_with_compile": first_call_s,
        "batched_one_thread_steps_per_s": steps / one_thread_s,
        "anchor_open_loop_physics_one_model_steps_per_s": steps / open_loop_s,
        "anchor_single_closed_loop_python_steps_per_s": k * T / single_s,
        "ratio_to_open_loop_physics": figure / (steps / open_loop_s),
        "ratio_to_single_python_loop": figure / (k * T / single_s),
    }


def env_step(workload, repeats, n_episodes=200):
    """SliderEnv.step against the bare mj_step loop on the same model, starts and actions.

    The actions are the demonstrator's, recorded on ``n_episodes`` tasks of the workload and
    replayed open loop by both: each episode resets (``env.reset`` / ``mj_resetData``) and
    then runs T steps.
    """
    env = SliderEnv(frame_skip=FRAME_SKIP)
    betas, starts = _tasks(workload, n_episodes, seed=1)
    recorded = batch_rollout(betas, starts, T, lam=LAM, frame_skip=FRAME_SKIP)
    episodes = [(start, list(actions)) for start, actions in zip(starts, recorded.commands)]
    n_steps = n_episodes * T
    model, data = env.model, env.data

    def bare():
        for start, actions in episodes:
            mujoco.mj_resetData(model, data)
            data.qpos[:] = start
            mujoco.mj_forward(model, data)
            for a in actions:
                data.ctrl[:] = a
                mujoco.mj_step(model, data, nstep=FRAME_SKIP)

    def stepped(beta):
        def run():
            step = env.step
            for start, actions in episodes:
                env.reset(options={"qpos": start, "beta": beta})
                for a in actions:
                    step(a)
        return run

    body = stepped(None)
    task = stepped(np.linspace(-0.1, 0.1, env.features.n_features))
    times = {"bare": [], "env": [], "env_task": []}
    for _ in range(repeats):  # interleaved, so that drifts in machine speed hit all three
        for name, fn in (("bare", bare), ("env", body), ("env_task", task)):
            times[name].append(median_time(fn, 1))
    bare_us, env_us, task_us = (statistics.median(times[k]) / n_steps * 1e6
                                for k in ("bare", "env", "env_task"))
    overhead = env_us / bare_us - 1
    return {"workload": workload, "n_steps": n_steps, "frame_skip": FRAME_SKIP,
            "fraction_limit_active": float(recorded.limit.mean()),
            "env_step_us": env_us, "anchor_bare_mj_step_us": bare_us,
            "ratio_env_over_bare": env_us / bare_us, "overhead": overhead,
            "target_overhead": TARGETS["step_overhead"],
            "meets_target": overhead <= TARGETS["step_overhead"],
            "env_step_with_task_reward_us": task_us,
            "ratio_env_with_task_over_bare": task_us / bare_us}


def rendering(repeats, size=480, n_frames=100):
    """Frames/s of SliderEnv.render (fast preset) and of MuJoCo's default renderer."""
    ok, message = gl_status()
    if not ok:
        return {"skipped": message}
    env = SliderEnv(render_mode="rgb_array", width=size, height=size, visual="fast")
    betas, starts = _tasks("paper", 1)
    policy = DemonstratorPolicy.for_env(env, betas[0], LAM)
    env.reset(options={"qpos": starts[0], "beta": betas[0]})
    env.render()  # creates the GL context and uploads the heat map, once
    states = []

    def ours():  # one episode, a frame per control step, the trail growing to n_frames
        obs, _ = env.reset(options={"qpos": starts[0], "beta": betas[0]})
        states.clear()
        for _ in range(n_frames):
            obs, *_ = env.step(policy(obs))
            states.append(obs[:2])                  # the position part of [x, y, ẋ, ẏ]
            env.render()

    ours()
    default_model = mujoco.MjModel.from_xml_path(str(asset_path()))  # as MuJoCo loads it
    default_model.vis.global_.offwidth = default_model.vis.global_.offheight = size
    default_data = mujoco.MjData(default_model)
    renderer = mujoco.Renderer(default_model, size, size)

    def defaults():
        for q in states:
            default_data.qpos[:] = q
            mujoco.mj_forward(default_model, default_data)
            renderer.update_scene(default_data, camera="top_down")
            renderer.render()

    ours_s = median_time(ours, repeats)
    default_s = median_time(defaults, max(1, repeats // 2))
    renderer.close()
    env.close()
    fps = n_frames / ours_s
    return {"width": size, "height": size, "preset": "fast", "backend": message,
            "frames": n_frames, "render_fps": fps, "target": TARGETS["render_fps"],
            "meets_target": fps >= TARGETS["render_fps"],
            "anchor_mujoco_defaults_fps": n_frames / default_s,
            "ratio_to_mujoco_defaults": fps / (n_frames / default_s)}


def main(argv=None):
    """Run every figure, write the JSON, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_env.json")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--n-demos", type=int, default=1000)
    args = parser.parse_args(argv)
    demos = [demo_generation("paper", args.n_demos, args.repeats),
             demo_generation("paper", 200, args.repeats),
             demo_generation("stress", args.n_demos, args.repeats)]
    steps = [env_step("paper", args.repeats), env_step("stress", args.repeats)]
    render = rendering(args.repeats)
    result = {
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "mujoco": mujoco.__version__, "cpus": os.cpu_count(),
                    "processor": platform.processor() or platform.machine(),
                    "MUJOCO_GL": os.environ.get("MUJOCO_GL")},
        "demo_generation": demos,
        "env_step": steps,
        "rendering": render,
    }
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    print(f"{'figure':48} {'ours':>11} {'anchor':>11} {'ratio':>7} {'target':>9}")
    for d in demos:
        label = f"demo steps/s, {d['workload']}, N={d['n_demos']}"
        print(f"{label:48} {d['demo_steps_per_s']:11.0f} "
              f"{d['anchor_open_loop_physics_one_model_steps_per_s']:11.0f} "
              f"{d['ratio_to_open_loop_physics']:7.2f} {d['target']:9.0f}  vs open-loop physics")
        print(f"{'':48} {'':11} {d['anchor_single_closed_loop_python_steps_per_s']:11.0f} "
              f"{d['ratio_to_single_python_loop']:7.1f} {'':9}  vs one-at-a-time Python")
    for step in steps:
        label = f"env step (us), {step['workload']}, no task"
        print(f"{label:48} {step['env_step_us']:11.2f} {step['anchor_bare_mj_step_us']:11.2f} "
              f"{step['ratio_env_over_bare']:7.3f} {1 + step['target_overhead']:9.2f}")
        label = f"env step (us), {step['workload']}, with task reward"
        print(f"{label:48} {step['env_step_with_task_reward_us']:11.2f} "
              f"{step['anchor_bare_mj_step_us']:11.2f} "
              f"{step['ratio_env_with_task_over_bare']:7.3f}")
    if "skipped" in render:
        print(f"rendering skipped: {render['skipped']}")
    else:
        print(f"{'render fps 480x480, fast preset':48} {render['render_fps']:11.1f} "
              f"{render['anchor_mujoco_defaults_fps']:11.1f} "
              f"{render['ratio_to_mujoco_defaults']:7.1f} {render['target']:9.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
