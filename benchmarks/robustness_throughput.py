"""Do robustness trials run as fast as the evaluator's own episodes? Episodes per second of
``nsmbs robustness``'s trials (``robustness.TrialRunner``: per-episode initial states and model
fields) against the plain evaluator on the same batch of episodes, same backend and threads, in
alternating rounds of one process (the ratio survives a noisy host). Target: at least 0.8.

    python benchmarks/robustness_throughput.py --scene kuka_iiwa14/cube --entries 8 --trials 32 [--rounds 3]
        [--preset reference] [--backend native|mjx|warp] [--threads 2] [--json out.json]

On ``mjx`` and ``warp`` the trials are one batch of worlds with per-world model fields
(``robustness.MJXTrialRunner``, ``robustness.WarpTrialRunner``) against the evaluator's own batch of
as many episodes.

The batch is ``entries x trials`` episodes: the fixture's good grasp and Gaussian neighbours of it.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def main(argv=None):
    import jax

    from helpers import FIXTURES
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.bench import device_label
    from nsmbs_jax.robustness import PRESETS, RUNNERS, TrialRunner, draw
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="kuka_iiwa14/cube")
    p.add_argument("--entries", type=int, default=8)
    p.add_argument("--trials", type=int, default=32)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--preset", default="reference", choices=sorted(PRESETS))
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--backend", default="native", choices=sorted(RUNNERS))
    p.add_argument("--json")
    a = p.parse_args(argv)
    robot, obj = a.scene.split("/")
    ev = make_evaluator(robot, obj, a.backend, threads=a.threads)
    rng = np.random.default_rng(0)
    good = np.asarray(FIXTURES[a.scene]["good"], np.float64)
    entries = np.clip(good + 0.01 * rng.standard_normal((a.entries, good.size)), -1, 1)
    entries[0] = good
    batch = np.repeat(entries, a.trials, axis=0)  # the evaluator's own run of the same number of episodes
    draws = draw(jax.random.PRNGKey(0), PRESETS[a.preset], a.trials, ev.scene.model.nu, ev.scene.n_dof)
    runner = TrialRunner(ev, draws) if a.backend == "native" else RUNNERS[a.backend](ev, draws, entries=a.entries)
    ev(batch[:2] if a.backend == "native" else batch), runner.outcomes(entries[:1])  # compiles
    plain, trials = [], []
    for _ in range(a.rounds):
        t = time.perf_counter()
        ev(batch)
        plain.append(time.perf_counter() - t)
        t = time.perf_counter()
        runner.outcomes(entries)
        trials.append(time.perf_counter() - t)
    n = batch.shape[0]
    ratios = [p_ / t_ for p_, t_ in zip(plain, trials)]
    row = dict(scene=a.scene, backend=a.backend, threads=ev._native.threads if a.backend == "native" else None, episodes=n, entries=a.entries, trials=a.trials,
               preset=a.preset, evaluator_episodes_per_s=n / statistics.median(plain),
               robustness_episodes_per_s=n / statistics.median(trials), ratio=statistics.median(ratios),
               ratio_per_round=ratios, device=device_label())
    print(json.dumps(row))
    print(f"{a.scene}: evaluator {row['evaluator_episodes_per_s']:.1f} episodes/s, robustness trials "
          f"{row['robustness_episodes_per_s']:.1f} episodes/s, ratio {row['ratio']:.3f} (target >= 0.8)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump([row], fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
