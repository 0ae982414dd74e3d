"""Paper §V-A, Fig. 3: which mug grasp styles a hand still holds at another hand friction.

The paper finds that Pepper's hand cannot hold the mug `in-out` (one finger inside, the others
outside), "the Pepper robot's weaker hand being unable to hold the mug this way". A contact's
sliding friction is the product of the two bodies' coefficients in the reference (Bullet's rule),
and its Pepper links have Bullet's default 0.5, so a Pepper-mug contact has 0.25; the scene's links
have 1.0, a contact of 0.5 (docs/fidelity.md, Pepper). This script replays a
sample of a mug run's grasps of each style on the native backend, with the run's physics options,
once as the scene is and once for each ``--link-friction`` F (``SceneOptions.hand_friction``: every
hand link in contact with the object at ``mu_object * F``), and counts the grasps that still succeed
in the same style. A run made with ``nsmbs run --hand-friction F`` searches at that friction from
the start.

    python experiments/styles_friction.py runs/camp/multi_robot/pepper-mug-nsmbs [--link-friction 0.5]
        [--per-style 100] [--seed 0] [--threads N] [--out DIR]

Writes ``styles_friction.json`` and ``styles_friction.md`` into ``--out`` (default: the run folder).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def replay(ev, genomes, style):
    """(successes, successes in ``style``, styles of the successes) of ``genomes`` on ``ev``."""
    import numpy as np
    out = ev(genomes)
    succ, st = np.asarray(out.success), np.asarray(out.style)
    return int(succ.sum()), int((succ & (st == style)).sum()), np.bincount(st[succ], minlength=5).tolist()


def main(argv=None):
    from nsmbs_jax.errors import InputError
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", help="a run directory of a mug scene with a repertoire")
    p.add_argument("--link-friction", type=float, nargs="+", default=[0.5],
                   help="hand link coefficients to replay with (default 0.5, Bullet's default)")
    p.add_argument("--per-style", type=int, default=100, help="grasps drawn per style (default 100)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--out", default=None, help="folder for the tables (default: the run folder)")
    a = p.parse_args(argv)
    try:
        if a.per_style <= 0:
            raise InputError(f"--per-style must be positive, got {a.per_style}")
        if any(f <= 0 for f in a.link_friction):
            raise InputError(f"--link-friction must be positive, got {a.link_friction}")
        return run(a)
    except InputError as exc:
        print(f"styles_friction: {exc}", file=sys.stderr)
        return 2


def run(a):
    import dataclasses

    import numpy as np
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.outcome import STYLES
    from nsmbs_jax.runs.folder import run_config, run_repertoire, scene_options
    from nsmbs_jax.scenes.compose import FINGER, HAND
    cfg = run_config(a.run_dir)
    rep = run_repertoire(a.run_dir)
    options = scene_options(cfg)

    def evaluator(opts):  # the run's scene and physics on the native backend
        return make_evaluator(cfg["robot"], cfg["object"], "native", threads=a.threads,
                              interpolation=cfg.get("interpolation", "cubic"), options=opts)
    ev = evaluator(options)
    if not ev.scene.obj.has_parts:
        raise InputError(f"{a.run_dir} is a {cfg['object']} run: styles are read on the mug only")
    rng = np.random.default_rng(a.seed)
    drawn = {}
    for s, name in enumerate(STYLES):
        idx = np.flatnonzero(rep["style"] == s)
        if s and idx.size:
            drawn[name] = (s, np.sort(rng.choice(idx, min(a.per_style, idx.size), replace=False)))
    if not drawn:
        raise InputError(f"{a.run_dir}'s repertoire holds no styled grasp")
    hand = (ev.scene.geom_class & (HAND | FINGER)) != 0
    rows = []
    for f in [None] + list(a.link_friction):
        e = ev if f is None else evaluator(dataclasses.replace(options, hand_friction=f))
        label = "as built" if f is None else f"link {f:g}"
        contact = float(e.scene.model.geom_friction[hand, 0].max())
        for name, (s, idx) in drawn.items():
            succ, same, styles = replay(e, rep["genome"][idx], s)
            rows.append({"friction": label, "contact_friction": round(contact, 4), "style": name, "n": int(idx.size),
                         "success": succ, "same_style": same, "styles": dict(zip(STYLES, styles))})
            print(f"{label} (contact {contact:g}): {name} {succ}/{idx.size} succeed, {same} in the same style", flush=True)
    out = a.out or a.run_dir
    os.makedirs(out, exist_ok=True)
    res = {"run_dir": a.run_dir, "robot": cfg["robot"], "object": cfg["object"], "backend_found_on": cfg.get("backend"),
           "replayed_on": "native", "per_style": a.per_style, "seed": a.seed, "rows": rows}
    with open(os.path.join(out, "styles_friction.json"), "w") as fh:
        json.dump(res, fh, indent=1)
    lines = [f"{cfg['robot']} + {cfg['object']}: grasps of each style replayed (native backend) at the hand friction "
             f"as built and at other link coefficients; a contact's friction is mu_object x link.", "",
             "| hand | contact friction | style | grasps | succeed | same style |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['friction']} | {r['contact_friction']:g} | {r['style']} | {r['n']} | "
                     f"{100 * r['success'] / r['n']:.0f} % | {100 * r['same_style'] / r['n']:.0f} % |")
    with open(os.path.join(out, "styles_friction.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {out}/styles_friction.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
