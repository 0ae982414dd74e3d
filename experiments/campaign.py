"""The paper's experiments to their budgets, window after window: whatever is unfinished goes on.

    python experiments/campaign.py run --out runs/campaign --minutes 25 [--experiments comparison ...]
        [--backend warp] [--threads N] [--quick] [--background] [--cells baxter-mug-nsmbs ...]
    python experiments/campaign.py status --out runs/campaign
    python experiments/campaign.py pack --out runs/campaign --parts DIR [--part-mb 16]
    python experiments/campaign.py unpack --parts DIR --out runs/campaign

``run`` goes through the experiments in order (default: multi_robot, comparison, objects; the
conditions and budgets of ``common.EXPERIMENTS``), each a packed sweep into ``OUT/<experiment>``,
and stops starting generations ``--margin`` seconds before ``--minutes`` are up: every run then
stands at a checkpoint and the next ``run`` continues it, exactly (on the CPU the same bytes as an
uninterrupted run). ``--background`` starts it as a process of its own session that outlives the
shell which started it (log and pid in ``OUT/campaign-<experiments>.{log,pid}``), so a short call
can start a window's work and later calls watch it with ``status``. Two campaigns on one host may
share ``OUT`` if their ``--experiments`` or ``--cells`` differ (a GPU one, and a native one on the
host's cores): ``--cells`` keeps only the named conditions (``robot-object-algo``, their run folders'
names), and an experiment gets its report once all of its conditions are complete, by whichever
campaign completes the last.

``pack`` writes the campaign's run folders, each with only its newest checkpoint, as one
``tar.gz`` cut into parts of at most ``--part-mb`` MiB with a manifest of SHA-256 sums; ``unpack``
checks and joins them into ``OUT`` (where a run continues from them). ``status`` prints each run's
generations against its target and whether a background campaign is alive.
"""
from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
import tarfile
import time

from common import EXPERIMENTS, QUICK, configs

MANIFEST = "manifest.json"


def _parser():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="continue the unfinished experiments for a window of --minutes")
    r.add_argument("--out", required=True)
    r.add_argument("--minutes", type=float, default=None, help="the window (default: until every experiment is done)")
    r.add_argument("--margin", type=float, default=60.0, help="seconds before the window's end that no generation starts")
    r.add_argument("--experiments", nargs="+", default=list(EXPERIMENTS), help=f"of {', '.join(EXPERIMENTS)}")
    r.add_argument("--backend", default=None, help="native, mjx or warp (default: the machine's)")
    r.add_argument("--threads", type=int, default=None)
    r.add_argument("--generations", type=int, default=None, help="instead of each experiment's paper budget")
    r.add_argument("--seeds", type=int, default=None, help="instead of each experiment's paper seeds")
    r.add_argument("--quick", action="store_true", help=f"smoke sizes: {QUICK}")
    r.add_argument("--background", action="store_true", help="start as a background process and return")
    r.add_argument("--cells", nargs="+", default=None, metavar="ROBOT-OBJECT-ALGO",
                   help="only these conditions of the experiments (named as their run folders)")
    r.add_argument("--at-most", type=int, default=None, metavar="N",
                   help="run each sweep at most N generations in this call (a window measured in generations)")
    s = sub.add_parser("status", help="each run's generations against its target")
    s.add_argument("--out", required=True)
    k = sub.add_parser("pack", help="the run folders, newest checkpoint only, in parts of at most --part-mb MiB")
    k.add_argument("--out", required=True)
    k.add_argument("--parts", required=True)
    k.add_argument("--part-mb", type=float, default=16.0)
    u = sub.add_parser("unpack", help="check and join parts written by pack into --out")
    u.add_argument("--parts", required=True)
    u.add_argument("--out", required=True)
    return p


def fail(msg):
    print(f"campaign: {msg}", file=sys.stderr)
    sys.exit(2)


def tag(experiments, cells=None):
    return "+".join(experiments) + ("" if not cells else "@" + "+".join(sorted(cells)))


def cell_name(cell):
    return "-".join(cell)


def run(a):
    unknown = [e for e in a.experiments if e not in EXPERIMENTS]
    if unknown:
        fail(f"unknown experiment {', '.join(unknown)} (known: {', '.join(EXPERIMENTS)})")
    if a.minutes is not None and a.minutes <= 0:
        fail(f"--minutes must be positive, got {a.minutes}")
    if a.cells:
        known = {cell_name(c) for e in a.experiments for c in EXPERIMENTS[e]["cells"]}
        wrong = [c for c in a.cells if c not in known]
        if wrong:
            fail(f"no condition {', '.join(wrong)} in {', '.join(a.experiments)} (its conditions: {', '.join(sorted(known))})")
    os.makedirs(a.out, exist_ok=True)
    name = os.path.join(a.out, f"campaign-{tag(a.experiments, a.cells)}")
    if a.background:
        if _alive(name + ".pid"):
            fail(f"a campaign of {tag(a.experiments, a.cells)} is already running in {a.out} (pid file {name}.pid)")
        argv = [sys.executable, os.path.abspath(__file__)] + [x for x in sys.argv[1:] if x != "--background"]
        with open(name + ".log", "ab") as log:
            proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True, cwd=os.getcwd())
        with open(name + ".pid", "w") as fh:
            fh.write(str(proc.pid))
        print(f"campaign: started pid {proc.pid}; log {name}.log")
        return 0
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.runs import sweep
    deadline = None if a.minutes is None else time.time() + 60 * a.minutes - a.margin
    t0 = time.time()
    for e in a.experiments:
        spec = EXPERIMENTS[e]
        cells = [c for c in spec["cells"] if not a.cells or cell_name(c) in a.cells]
        if not cells:
            continue
        args = argparse.Namespace(quick=a.quick, generations=a.generations or spec["generations"],
                                  seeds=a.seeds or spec["seeds"], backend=a.backend, threads=a.threads)
        if deadline is not None and time.time() >= deadline:
            print(f"campaign: window over before {e}", flush=True)
            break
        print(f"campaign: {e} ({spec['section']}), {len(cells)} of its {len(spec['cells'])} conditions", flush=True)
        try:
            summaries = sweep(configs(args, cells, spec.get("options")), os.path.join(a.out, e), deadline=deadline,
                              at_most=a.at_most)
        except InputError as exc:
            fail(str(exc))
        complete = sum(s is not None and s["complete"] for s in summaries)
        print(f"campaign: {e}: {complete} of {len(summaries)} conditions complete, {time.time() - t0:.0f} s so far",
              flush=True)
        finished = {d for x, d, *_, done in progress(a.out) if x == e and done}
        if all(cell_name(c) in finished for c in spec["cells"]):
            _report(os.path.join(a.out, e), spec["cells"])
    status(argparse.Namespace(out=a.out))
    return 0


def _report(folder, cells):
    """The experiment's figures, table and tests between conditions in ``folder/report``."""
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.report.figures import report
    try:
        report([os.path.join(folder, f"{r}-{o}-{g}") for r, o, g in cells], os.path.join(folder, "report"))
    except InputError as exc:
        print(f"campaign: no report for {folder}: {exc}", flush=True)


def _alive(pid_file):
    try:
        pid = int(open(pid_file).read())
        os.kill(pid, 0)
    except (OSError, ValueError):
        return False
    try:  # a finished child not yet reaped is a zombie, not alive
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return True


def progress(out):
    """[(experiment, run folder, generations done, target, complete)] from each run's files."""
    rows = []
    for e in sorted(os.listdir(out)) if os.path.isdir(out) else []:
        ed = os.path.join(out, e)
        if not os.path.isdir(ed) or e not in EXPERIMENTS:
            continue
        for d in sorted(os.listdir(ed)):
            cfg = os.path.join(ed, d, "config.json")
            if not os.path.isfile(cfg):
                continue
            target = json.load(open(cfg))["generations"]
            done = -1
            mp = os.path.join(ed, d, "metrics.jsonl")
            if os.path.exists(mp):
                with open(mp, "rb") as fh:
                    for line in fh:
                        try:
                            done = max(done, json.loads(line)["generation"])
                        except (ValueError, KeyError):
                            pass
            sp = os.path.join(ed, d, "summary.json")
            if os.path.exists(sp):
                s = json.load(open(sp))
                target = max(target, s["target_generations"])
            rows.append((e, d, done, target, done >= target))
    return rows


def status(a):
    rows = progress(a.out)
    if not rows:
        print(f"campaign: no runs in {a.out} yet")
    for e, d, done, target, complete in rows:
        print(f"{e:12s} {d:34s} {max(done, 0):5d} / {target:<5d} {'done' if complete else ''}")
    for f in sorted(os.listdir(a.out)) if os.path.isdir(a.out) else []:
        if f.endswith(".pid"):
            p = os.path.join(a.out, f)
            mine = open(p).read().strip() == str(os.getpid())
            print(f"{f[:-4]}: {'this call, ending' if mine else 'running' if _alive(p) else 'not running'}")
    return 0


def _members(out):
    """(path, arcname) of what travels: every file of the experiments' folders except checkpoints
    older than each run's newest and the background campaigns' pid files."""
    for e in sorted(os.listdir(out)):
        ed = os.path.join(out, e)
        if not os.path.isdir(ed) or e not in EXPERIMENTS:
            continue
        for root, dirs, files in os.walk(ed):
            dirs.sort()
            if os.path.basename(root) == "checkpoints":
                gens = sorted(d for d in dirs if d.isdigit())
                dirs[:] = gens[-1:]
            for f in sorted(files):
                p = os.path.join(root, f)
                yield p, os.path.relpath(p, out)


def pack(a):
    if a.part_mb <= 0:
        fail(f"--part-mb must be positive, got {a.part_mb}")
    if not os.path.isdir(a.out):
        fail(f"{a.out} is not a folder")
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for p, arc in _members(a.out):
            tar.add(p, arcname=arc)
    data = buf.getvalue()
    size = int(a.part_mb * 2**20)
    os.makedirs(a.parts, exist_ok=True)
    parts = []
    for i in range(0, max(len(data), 1), size):
        name = f"campaign.tar.gz.{i // size:03d}"
        chunk = data[i:i + size]
        with open(os.path.join(a.parts, name), "wb") as fh:
            fh.write(chunk)
        parts.append({"name": name, "bytes": len(chunk), "sha256": hashlib.sha256(chunk).hexdigest()})
    manifest = {"parts": parts, "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    with open(os.path.join(a.parts, MANIFEST), "w") as fh:
        json.dump(manifest, fh, indent=1)
    print(f"campaign: {len(data) / 2**20:.2f} MiB in {len(parts)} part(s) of at most {a.part_mb:g} MiB in {a.parts}")
    return 0


def unpack(a):
    try:
        manifest = json.load(open(os.path.join(a.parts, MANIFEST)))
    except FileNotFoundError:
        fail(f"{a.parts} has no {MANIFEST} (write the parts with campaign.py pack)")
    except json.JSONDecodeError as exc:
        fail(f"{a.parts}/{MANIFEST} is corrupt: {exc}")
    chunks = []
    for part in manifest["parts"]:
        try:
            b = open(os.path.join(a.parts, part["name"]), "rb").read()
        except FileNotFoundError:
            fail(f"part {part['name']} is missing from {a.parts}")
        if hashlib.sha256(b).hexdigest() != part["sha256"]:
            fail(f"part {part['name']} does not match its SHA-256 in the manifest (damaged or partly copied)")
        chunks.append(b)
    data = b"".join(chunks)
    if hashlib.sha256(data).hexdigest() != manifest["sha256"]:
        fail("the joined parts do not match the manifest's SHA-256")
    os.makedirs(a.out, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        tar.extractall(a.out, filter="data")
    print(f"campaign: unpacked {len(manifest['parts'])} part(s) into {a.out}")
    return 0


def main(argv=None):
    a = _parser().parse_args(argv)
    return {"run": run, "status": status, "pack": pack, "unpack": unpack}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
