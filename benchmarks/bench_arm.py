"""Benchmark of the arm body (issue 14's performance targets), written as JSON.

    python -m benchmarks.bench_arm --out bench_arm.json

Every figure is a median over repeats, with its anchors measured in the same run:

- closed-loop batched demonstration recording on the arm (``envs.batch_rollout``,
  ``body="arm"``: the hand's features and the kinematic Jacobian every control step), in
  demo-control-steps/s, against open-loop physics of the same N-arm model replaying the same
  commands on one thread (target: ratio >= 0.6); the slider's same pair beside it;
- one learner iteration (an A-step and an exact D-step, eqs. 6-7) on the statistics of arm
  demonstrations and of slider demonstrations of the same size: the statistics are F×F,
  so the ratio should be 1 up to timing noise.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys

from ifc_bench import envs  # noqa: F401 - chooses MUJOCO_GL before mujoco is imported
import mujoco
import numpy as np

from ifc_bench.envs.batch import batch_rollout
from ifc_bench.envs.kinematics import arm_kinematics
from ifc_bench.eval.body import body_features
from ifc_bench.eval.primitives import default_dictionary, sample_mixtures
from ifc_bench.ifc import RBFFeatures, demo_stats, mix
from ifc_bench.ifc.steps import AStep, PackedGram, a_step, d_step_exact

from .physics import open_loop_seconds
from .timing import median_time

FRAME_SKIP, T, LAM, K = 10, 100, 1.0, 6
TARGET_RATIO = 0.6


def _tasks(body, n, seed=0):
    """The experiments' tasks (betas (n, F)) and starts (n, J): hands uniform in the box."""
    rng = np.random.default_rng(seed)
    betas = mix(default_dictionary(RBFFeatures()), sample_mixtures(rng, n))
    points = rng.uniform(0.0, 1.0, (n, 2))
    return betas, points if body == "slider" else arm_kinematics().inverse(points)


def recording(body, n, repeats):
    """Closed-loop batched recording against open-loop physics of the same model."""
    betas, starts = _tasks(body, n)
    features = body_features(body, RBFFeatures())
    batch = batch_rollout(betas, starts, T, lam=LAM, features=features, body=body)

    def closed(threads):
        return median_time(lambda: batch_rollout(betas, starts, T, lam=LAM, features=features,
                                                 body=body, n_threads=threads), repeats)
    batched_s, one_thread_s = closed(None), closed(1)
    open_loop_s = open_loop_seconds(batch.commands, starts, repeats,
                                    frame_skip=FRAME_SKIP, body=body)
    steps = n * T
    ratio = open_loop_s / batched_s
    return {"body": body, "n_demos": n, "n_steps": T, "frame_skip": FRAME_SKIP,
            "threads": os.cpu_count(), "fraction_limit_active": float(batch.limit.mean()),
            "fraction_clipped": float(batch.clipped.mean()),
            "demo_steps_per_s": steps / batched_s,
            "batched_one_thread_steps_per_s": steps / one_thread_s,
            "anchor_open_loop_physics_one_model_steps_per_s": steps / open_loop_s,
            "ratio_to_open_loop_physics": ratio,
            "ratio_one_thread_to_open_loop_physics": open_loop_s / one_thread_s,
            "target_ratio": TARGET_RATIO, "meets_target": ratio >= TARGET_RATIO}


def learner_iteration(n, repeats):
    """Seconds of one A-step + exact D-step on arm and on slider statistics of N demos,
    timed interleaved so that drifts in machine load hit both."""
    iterations = {}
    for body in ("slider", "arm"):
        betas, starts = _tasks(body, n, seed=2)
        features = body_features(body, RBFFeatures())
        run = batch_rollout(betas, starts, T, lam=LAM, features=features, body=body)
        stats = demo_stats(None, features, LAM, positions=run.positions, mask=run.mask,
                           dt=run.dt)
        packed = PackedGram(stats)
        d0 = np.linalg.qr(np.random.default_rng(1).standard_normal((25, K)))[0]
        a0 = AStep(stats, d0, 1e-9)

        def iteration(stats=stats, packed=packed, a0=a0):
            a_step(stats, d_step_exact(packed, a0.coefficients), 1e-9)
        iteration()
        iterations[body] = iteration
    times = {body: [] for body in iterations}
    for _ in range(repeats):
        for body, iteration in iterations.items():
            times[body].append(median_time(iteration, 1))
    out = {"n_demos": n, **{f"{body}_iteration_s": statistics.median(t)
                            for body, t in times.items()}}
    out["ratio_arm_over_slider"] = out["arm_iteration_s"] / out["slider_iteration_s"]
    return out


def main(argv=None):
    """Run every figure, write the JSON, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_arm.json")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--n-demos", type=int, default=1000)
    args = parser.parse_args(argv)
    rec = [recording(body, args.n_demos, args.repeats) for body in ("arm", "slider")]
    learn = learner_iteration(200, args.repeats * 4)
    result = {"machine": {"python": platform.python_version(), "numpy": np.__version__,
                          "mujoco": mujoco.__version__, "cpus": os.cpu_count(),
                          "load_average": os.getloadavg()},
              "recording": rec, "learner_iteration": learn}
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    for r in rec:
        print(f"{r['body']:7} closed loop {r['demo_steps_per_s']:10.0f} steps/s, open-loop "
              f"physics {r['anchor_open_loop_physics_one_model_steps_per_s']:10.0f}: ratio "
              f"{r['ratio_to_open_loop_physics']:.2f} (target {TARGET_RATIO}; one thread "
              f"{r['ratio_one_thread_to_open_loop_physics']:.2f})")
    print(f"learner iteration, N = 200: arm {learn['arm_iteration_s'] * 1e3:.2f} ms, slider "
          f"{learn['slider_iteration_s'] * 1e3:.2f} ms, ratio {learn['ratio_arm_over_slider']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
