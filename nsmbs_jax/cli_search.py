"""Sub-commands of ``nsmbs`` that evaluate genomes, run searches and report on them."""
from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from .errors import InputError
from .jsonfile import write_json


def _cmd_evaluate(args):
    from .evaluate import make_evaluator
    from .outcome import COMPONENTS, STYLES

    if not os.path.isfile(args.genomes):
        raise InputError(f"genome file not found: {args.genomes}")
    try:
        g = np.load(args.genomes)
    except Exception as exc:
        raise InputError(f"cannot read {args.genomes} as a .npy array: {str(exc).splitlines()[0]}") from None
    if g.ndim == 1:
        g = g[None]
    from .scenes import SceneOptions
    ev = make_evaluator(args.robot, args.object, args.backend, threads=args.threads,
                        options=SceneOptions(gripper_slot=args.gripper_slot))
    out = ev(g)
    d = {k: np.asarray(v).tolist() for k, v in vars(out).items()}
    for i in range(g.shape[0]):
        el = ",".join(c for c, m in zip(COMPONENTS, d["masks"][i]) if m) or "-"
        print(f"{i:4d} success={int(d['success'][i])} valid={int(d['valid'][i])} style={STYLES[d['style'][i]]:7s} "
              f"eligible={el:11s} t_touch={d['t_touch'][i]} t_grasp={d['t_grasp'][i]} energy={d['energy'][i]:.1f}")
    if args.json:
        d.update(robot=args.robot, object=args.object, backend=ev.backend, styles=list(STYLES), component_names=list(COMPONENTS))
        write_json(args.json, d, indent=None)


def _run_config(args):
    from .rollout.warp_options import FIELD_HELP
    from .runs import RunConfig
    from .search import SearchConfig

    over = dict(robot=args.robot, object=args.object, algo=args.algo, seeds=args.seeds, seed=args.seed,
                generations=args.generations, backend=args.backend, threads=args.threads,
                checkpoint_every=args.checkpoint_every, gripper_slot=args.gripper_slot, interpolation=args.interpolation,
                hand_friction=args.hand_friction, gripper_motors=args.gripper_motors)
    if args.solver:
        over.update(iterations=args.solver[0], ls_iterations=args.solver[1])
    if args.no_sleep:
        over["sleep"] = False
    if args.vary:
        over["vary"] = _parse_vary(args.vary)
    from .search.config import FIELD_HELP as SEARCH_HELP
    s = {k: getattr(args, k) for k in SEARCH_HELP if getattr(args, k) is not None}
    w = {k: getattr(args, "warp_" + k) for k in FIELD_HELP if getattr(args, "warp_" + k) is not None}
    if args.config:
        return RunConfig.from_file(args.config, search=s, warp=w, **over)
    over = {k: v for k, v in over.items() if v is not None}
    algo = over.get("algo", "nsmbs")
    return RunConfig(search=SearchConfig(algo=algo, **s), warp=w, **over)


def _parse_vary(items):
    """``["sigma=0.01,0.05", "k=5,15"]`` -> ``{"sigma": [0.01, 0.05], "k": [5, 15]}``."""
    from .errors import InputError
    out = {}
    for it in items:
        name, _, vals = it.partition("=")
        try:
            out[name.strip()] = [int(v) if name.strip() == "k" else float(v) for v in vals.split(",") if v.strip()]
        except ValueError:
            raise InputError(f"--vary {it}: expected NAME=V1,V2,... with numbers") from None
    return out


def _last_timing(out):
    """The last line of the run directory's timing.jsonl (this call's), or None."""
    try:
        with open(os.path.join(out, "timing.jsonl")) as fh:
            return json.loads(fh.read().splitlines()[-1])
    except (OSError, IndexError, ValueError):
        return None


def _print_summary(s, out):
    a = s["aggregate"]
    fs = a["first_success_generation"]["mean"]
    print(f"{s['algo']} {s['robot']}/{s['object']} {s['generations']} generations x {len(s['seeds'])} seeds ({s['backend']}): "
          f"repertoire {a['successes']['mean']:.1f} +- {a['successes']['std']:.1f}, "
          f"coverage {100 * a['coverage']['mean']:.1f} %, sample efficiency {100 * a['sample_efficiency']['mean']:.2f} %, "
          f"successful runs {100 * a['successful_run_rate']:.0f} %, first success gen {('%.0f' % fs) if fs is not None else '-'}"
          f"  -> {out}")
    tm = _last_timing(out)
    if tm and tm["to_generation"] > tm["from_generation"]:
        steady = tm["steady_s_per_generation"]
        print(f"  generations {tm['from_generation']}..{tm['to_generation']}: {tm['search_s']:.1f} s"
              f" ({tm['evaluations_per_s'] or 0:,.0f} evaluations/s"
              + (f", {steady:.2f} s a generation after the first chunk" if steady else "")
              + f"), start-up {tm['startup_s']:.1f} s on {tm['device']}")
    for v in s.get("variants", []):
        a = v["aggregate"]
        vals = " ".join(f"{n}={x:g}" for n, x in v["values"].items())
        print(f"  {vals}: repertoire {a['successes']['mean']:.1f}, coverage {100 * a['coverage']['mean']:.1f} %, "
              f"successful runs {100 * a['successful_run_rate']:.0f} %")


def _cmd_run(args):
    from .runs import run

    cfg = _run_config(args)
    out = args.out or os.path.join("runs", f"{cfg.robot}-{cfg.object}-{cfg.algo}")
    s = run(cfg, out, overwrite=args.overwrite, progress=not args.quiet)
    _print_summary(s, out)


def _cmd_resume(args):
    from .runs import run

    s = run(None, args.dir, resume=True, generations=args.generations, progress=not args.quiet)
    _print_summary(s, args.dir)


def _cmd_report(args):
    from .report.figures import report

    paths = report(args.dirs, args.output)
    for p in paths:
        print(f"wrote {p}")
    paper = os.path.join(args.output, "paper.md")
    if os.path.exists(paper):
        with open(paper) as fh:
            print("\nBeside the paper's numbers (SPEC §8):\n" + fh.read(), end="")
    with open(os.path.join(args.output, "stats.md")) as fh:
        print("\n" + fh.read(), end="")


def _cmd_replay(args):
    from .report.replay import replay

    if args.dir is None and args.genome is None:
        raise InputError("give a run directory (with --index) or --genome G.npy --robot R --object O")
    out = replay(args.output, run_dir=args.dir, index=args.index, genome_file=args.genome, robot=args.robot,
                 obj=args.object, fps=args.fps)
    print(f"wrote {out}")


def _cmd_robustness(args):
    import dataclasses

    from .robustness import FIELD_HELP, PRESETS, robustness
    changes = {k: getattr(args, k) for k in FIELD_HELP if getattr(args, k) is not None}
    p = dataclasses.replace(PRESETS[args.preset], **changes)
    r = robustness(args.dir, trials=args.trials, seed=args.seed, sample=args.sample, perturbation=p,
                   preset=args.preset, threads=args.threads, backend=args.backend, batch=args.batch)
    styles = ", ".join(f"{k} {v:.2f}" for k, v in r["by_style"].items())
    print(f"{r['robot']}/{r['object']}: {r['entries']} entries x {r['trials']} trials, mean robustness {r['mean']:.3f}, "
          f"{100 * r['share_at_least_0_8']:.1f} % at 0.8 or more" + (f" (by style: {styles})" if styles else "")
          + f"; {r['seconds']:.1f} s, {r['episodes_per_s']:.3g} episodes/s -> {args.dir}/robustness.npz")


def _cmd_export(args):
    from .report.replay import export

    shapes = export(args.dir, args.output, stride=args.stride, min_robustness=args.min_robustness)
    print(f"wrote {args.output}: " + ", ".join(f"{k}{list(v)}" for k, v in shapes.items()))


def _cmd_clauses(args):
    from .report.clauses import format_table, population_clauses

    res = population_clauses(args.dir, args.generation, args.threads)
    print(format_table(res))
    if args.json:
        write_json(args.json, res)


BACKEND_HELP = ("backend: native (C rollouts on CPU threads), mjx (MJX, JAX) or warp (MJX, MuJoCo Warp); default: native on the CPU; "
                "on a GPU warp if warp-lang is installed, else mjx")
from .scenes.objects import OBJECTS  # noqa: E402
from .scenes.robots import ROBOT_ALIASES, ROBOTS  # noqa: E402
from .search import ALGORITHMS  # noqa: E402

ROBOT_HELP = f"robot: {', '.join(ROBOTS)} (aliases {', '.join(ROBOT_ALIASES)})"
OBJECT_HELP = f"object: {', '.join(OBJECTS)}"
GRIPPER_SLOT_HELP = ("finger mounting slot of a gripper that has several (Baxter: 1 to 4, 9.5 mm apart); "
                     "default: the slot the reference used with the object (Baxter: 2 for mug and pin, else 3)")


def add_commands(sub):
    s = sub.add_parser("replay", help="render a repertoire entry or any genome headless (.mp4, .gif, .png strip)")
    s.add_argument("dir", nargs="?", help="a run directory (with --index)")
    s.add_argument("--index", type=int, help="row of the run's repertoire to render")
    s.add_argument("--genome", help="a .npy genome [G] or [1, G] to render instead (with --robot and --object)")
    s.add_argument("--robot", help=ROBOT_HELP)
    s.add_argument("--object", help=OBJECT_HELP)
    s.add_argument("--fps", type=int, default=25, help="frames per second of the video (default 25)")
    s.add_argument("-o", "--output", required=True, help="output file: .mp4, .gif, or .png for a strip of 8 frames")
    s.set_defaults(func=_cmd_replay)
    s = sub.add_parser("export", help="successful trajectories of a run as one dataset file (.npz)")
    s.add_argument("dir", help="a run directory")
    s.add_argument("-o", "--output", required=True, help="the dataset file (.npz; schema: docs/run-directory.md)")
    s.add_argument("--stride", type=int, default=10, help="keep every stride-th step")
    s.add_argument("--min-robustness", type=float, default=None, metavar="R",
                   help="keep only entries whose robustness (nsmbs robustness) is at least R, in [0, 1]")
    s.set_defaults(func=_cmd_export)

    from .robustness import FIELD_HELP, PRESETS
    s = sub.add_parser("robustness", help="re-run every repertoire entry under perturbed starts and physics; "
                                          "a score per entry (robustness.npz)")
    s.add_argument("dir", help="a run directory with a repertoire")
    s.add_argument("--trials", type=int, default=32, help="perturbed re-runs per entry (default 32)")
    s.add_argument("--seed", type=int, default=0, help="seed of the perturbations and of --sample (default 0)")
    s.add_argument("--sample", type=int, default=None, metavar="N", help="score N entries drawn at random (default: all)")
    s.add_argument("--preset", choices=sorted(PRESETS), default="reference",
                   help="set of ranges: reference (the authors', default), wide (adds mass, force caps, joint offsets), none")
    for name, text in FIELD_HELP.items():
        s.add_argument("--" + name.replace("_", "-"), type=float, default=None, dest=name, help=text + " (overrides the preset)")
    s.add_argument("--threads", type=int, default=None, help="native threads (default: the run's, else all cores)")
    s.add_argument("--batch", type=int, default=None, metavar="N",
                   help="episodes a call, entries x trials (default: 512 native, 4096 mjx, 16384 warp)")
    s.add_argument("--backend", default=None, help="native (every range), mjx or warp (per-world model fields in one "
                                                    "device program; no mass range); default warp where it is the "
                                                    "machine's backend, else native")
    s.set_defaults(func=_cmd_robustness)

    sub.add_parser("bench", help="throughput benchmark (nsmbs bench --help; results in benchmarks/RESULTS.md)", add_help=False)

    s = sub.add_parser("evaluate", help="evaluate genomes (.npy, [B, G]) on a robot/object scene")
    s.add_argument("--robot", required=True, help=ROBOT_HELP)
    s.add_argument("--object", required=True, help=OBJECT_HELP)
    s.add_argument("--genomes", required=True, help="a .npy file of genomes [B, G] in [-1, 1]")
    s.add_argument("--backend", help=BACKEND_HELP)
    s.add_argument("--threads", type=int, help="native: C threads (default: all cores)")
    s.add_argument("--gripper-slot", type=int, dest="gripper_slot", metavar="SLOT",
                   help=GRIPPER_SLOT_HELP)
    s.add_argument("--json", help="write the full outcome here")
    s.set_defaults(func=_cmd_evaluate)

    s = sub.add_parser("run", help="run a search (NSMBS or a baseline) and write its run directory")
    from .runs import RunConfig
    from .search import SearchConfig
    run_d = {f.name: f.default for f in dataclasses.fields(RunConfig)}
    search_d = {f.name: f.default for f in dataclasses.fields(SearchConfig)}
    s.add_argument("--robot", help=ROBOT_HELP + f" (default {run_d['robot']})")
    s.add_argument("--object", help=OBJECT_HELP + f" (default {run_d['object']})")
    s.add_argument("--algo", help=f"search algorithm: {', '.join(ALGORITHMS)} (default {run_d['algo']})")
    s.add_argument("--seeds", type=int, help=f"independent runs, vmapped in one program (default {run_d['seeds']})")
    s.add_argument("--seed", type=int, help=f"first seed; runs use seed .. seed + seeds - 1 (default {run_d['seed']})")
    s.add_argument("--generations", type=int, help=f"generations after the initial population (default {run_d['generations']})")
    s.add_argument("--backend", help=BACKEND_HELP)
    s.add_argument("--threads", type=int, help="native: C threads (default: all cores)")
    from .search.config import FIELD_HELP as SEARCH_HELP
    for name, text in SEARCH_HELP.items():
        s.add_argument("--" + name.replace("_", "-"), dest=name, type=type(search_d[name]),
                       metavar=name.upper(), help=f"{text} (default {search_d[name]})")
    s.add_argument("--checkpoint-every", type=int, dest="checkpoint_every",
                   help=f"generations between checkpoints (default {run_d['checkpoint_every']})")
    s.add_argument("--solver", nargs=2, type=int, metavar=("ITER", "LS"),
                   help="constraint solver / line-search iteration caps (default 20 10; 6 6 is faster on a GPU and keeps "
                        "11 of the 14 fixture grasps and 93 %% of their neighbours' outcomes: benchmarks/RESULTS.md)")
    s.add_argument("--gripper-slot", type=int, dest="gripper_slot", metavar="SLOT",
                   help=GRIPPER_SLOT_HELP)
    s.add_argument("--hand-friction", type=float, dest="hand_friction", metavar="MU",
                   help="one sliding coefficient for every hand link, so a hand-object contact has mu_object x MU "
                        "(default: the robot's reference values; 0.5 is the reference's Pepper, docs/fidelity.md)")
    s.add_argument("--gripper-motors", choices=("servo", "bullet"), default="servo", dest="gripper_motors",
                   help="servo: each gripper joint a position servo up to its torque cap; bullet: as the reference's "
                        "Bullet position motors press, far under their caps on Pepper's fingers (docs/fidelity.md)")
    from .policy import INTERPOLATIONS
    s.add_argument("--interpolation", choices=INTERPOLATIONS,
                   help="joint targets between the genome's waypoints: cubic, or quadratic-spline (the authors' "
                        f"scipy quadratic through the same knots) (default {run_d['interpolation']})")
    s.add_argument("--no-sleep", action="store_true", dest="no_sleep",
                   help="native: simulate a resting, untouched object at every step (MuJoCo's sleeping off; slower, same outcomes on the fixtures)")
    s.add_argument("--vary", action="append", metavar="NAME=V1,V2",
                   help="sweep a per-run rate (sigma, p_gene, p_crossover, k) in the same program; repeatable (grid)")
    from .rollout.warp_options import CHOICES, FIELD_HELP, WarpOptions
    warp_d = WarpOptions()
    for name, text in FIELD_HELP.items():
        s.add_argument("--warp-" + name.replace("_", "-"), dest="warp_" + name, metavar=name.upper(),
                       choices=CHOICES.get(name), type=type(getattr(warp_d, name)),
                       help=f"warp backend: {text} (default {getattr(warp_d, name)})")
    s.add_argument("--config", help="TOML or JSON file with RunConfig fields (command-line values win)")
    s.add_argument("--out", help="run directory (default runs/<robot>-<object>-<algo>)")
    s.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("resume", help="continue a run directory from its latest good checkpoint")
    s.add_argument("dir", help="a run directory")
    s.add_argument("--generations", type=int, help="new target generation count")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_resume)

    s = sub.add_parser("clauses", help="which clause of the success test a run's population fails, seed by seed")
    s.add_argument("dir", help="a run directory")
    s.add_argument("--generation", type=int, help="checkpoint to read the population from (default: the latest)")
    s.add_argument("--threads", type=int, help="native: C threads (default: all cores)")
    s.add_argument("--json", help="also write the shares here")
    s.set_defaults(func=_cmd_clauses)

    s = sub.add_parser("report", help="figures and tables from one or more run directories")
    s.add_argument("dirs", nargs="+", help="run directories (runs of one config are pooled into one group)")
    s.add_argument("-o", "--output", required=True, help="folder for figures/ and the tables")
    s.set_defaults(func=_cmd_report)
    return sub
