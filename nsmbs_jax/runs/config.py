"""Run configuration: everything needed to reproduce a run (frozen, JSON/TOML round-trip)."""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

from ..errors import InputError
from ..rollout.warp_options import WarpOptions
from ..search.config import SearchConfig


@dataclass(frozen=True)
class RunConfig:
    """One run: a robot, an object, an algorithm, ``seeds`` seeds run together, ``generations`` long.

    ``seed`` is the first seed; run i uses jax.random.PRNGKey(seed + i).

    ``vary`` sweeps per-run search rates inside the same program: ``{"sigma": [0.01, 0.05],
    "k": [5, 15]}`` makes the runs axis every combination (grid, in key order) x ``seeds``; each
    variant uses the same seeds (common random numbers). Names: ``nsmbs_jax.search.hyper.VARIABLE``.

    ``iterations`` / ``ls_iterations`` cap the constraint solver and its line search (the scene's
    ``SceneOptions``). The reference is 20/10. On a GPU fewer iterations make a step cheaper; 6/6
    keeps 11 of the 14 fixture grasps and 93 % of the outcomes near them, while 2/4 loses 13
    (``benchmarks/solver_fidelity.py``).

    ``gripper_slot`` mounts the gripper's fingers in that slot (robots with finger slots, Baxter 1 to
    4); ``None`` takes the slot the reference used with the object (Baxter: 2 for the mug and the pin,
    3 otherwise). ``config.json`` records the slot that ran.

    ``hand_friction`` gives every hand link one sliding coefficient in place of the robot's reference
    values (``SceneOptions.hand_friction``; ``None``: the robot's), e.g. 0.5 for Pepper, the
    reference's (Bullet's default), where the scene keeps 1.0.

    ``gripper_motors`` is ``"servo"`` or ``"bullet"``: the gripper joints press as the reference's Bullet
    position motors do, far under their caps on Pepper's light fingers (``SceneOptions.gripper_motors``).

    ``sleep`` is MuJoCo's sleeping on the CPU (``SceneOptions.sleep``): an untouched object at rest
    is not simulated, so the native backend runs faster; MJX and Warp run without it either way.

    ``warp`` holds how the warp backend computes (:class:`~nsmbs_jax.rollout.warp_options.WarpOptions`:
    rollout, graph steps, streams, box-box collider, determinism); other backends ignore it. An
    ``NSMBS_WARP_*`` variable set in the process overrides its field, and ``config.json`` records
    both (``warp`` and ``environment``).
    """

    robot: str = "kuka_iiwa14"
    object: str = "cube"
    algo: str = "nsmbs"
    seeds: int = 1
    seed: int = 0
    generations: int = 20
    backend: str | None = None  # None: evaluate.default_backend() (native on the CPU; warp, else mjx, on a GPU)
    threads: int | None = None
    interpolation: str = "cubic"
    iterations: int = 20
    ls_iterations: int = 10
    sleep: bool = True
    gripper_slot: int | None = None
    hand_friction: float | None = None
    gripper_motors: str = "servo"
    checkpoint_every: int = 10
    search: SearchConfig = field(default_factory=SearchConfig)
    vary: dict = field(default_factory=dict)
    warp: WarpOptions = field(default_factory=WarpOptions)

    def __post_init__(self):
        from ..evaluate import BACKENDS
        from ..policy import INTERPOLATIONS
        from ..scenes import get_object, get_robot
        from ..scenes.robots import robot_name
        object.__setattr__(self, "robot", robot_name(self.robot))  # an alias (kuka) becomes the registered name
        get_object(self.object)
        if self.seeds < 1:
            raise InputError(f"seeds must be >= 1, got {self.seeds}")
        if self.generations < 0:
            raise InputError(f"generations must be >= 0, got {self.generations}")
        if self.checkpoint_every < 1:
            raise InputError(f"checkpoint_every must be >= 1, got {self.checkpoint_every}")
        if self.backend is not None and self.backend not in BACKENDS:
            raise InputError(f"unknown backend '{self.backend}' (known: {', '.join(BACKENDS)})")
        if self.threads is not None and self.threads < 1:
            raise InputError(f"threads must be >= 1, got {self.threads}")
        self.scene_options()  # validates the solver caps and the slot's type
        from ..scenes.compose import gripper_slot  # validates the slot; None becomes the slot that runs
        object.__setattr__(self, "gripper_slot", gripper_slot(get_robot(self.robot), get_object(self.object), self.scene_options()))
        if self.interpolation not in INTERPOLATIONS:
            raise InputError(f"unknown interpolation '{self.interpolation}' (known: {', '.join(INTERPOLATIONS)})")
        if not isinstance(self.warp, WarpOptions):
            object.__setattr__(self, "warp", WarpOptions.from_dict(self.warp))
        if self.search.algo != self.algo:
            object.__setattr__(self, "search", dataclasses.replace(self.search, algo=self.algo))
        self._check_vary()

    def _check_vary(self):
        from ..search.hyper import VARIABLE
        if not isinstance(self.vary, dict):
            raise InputError(f"vary must map names to lists of values, got {type(self.vary).__name__}")
        vary = {}
        for n, vs in self.vary.items():
            if n not in VARIABLE:
                raise InputError(f"cannot vary '{n}' within one run (per-run values: {', '.join(VARIABLE)})")
            vs = list(vs) if isinstance(vs, (list, tuple)) else [vs]
            if not vs:
                raise InputError(f"vary.{n} has no values")
            for v in vs:
                dataclasses.replace(self.search, **{n: v})  # SearchConfig validates the value
            vary[n] = vs
        object.__setattr__(self, "vary", vary)

    def variants(self) -> list[dict]:
        """Every combination of the ``vary`` values (``[{}]`` without ``vary``)."""
        import itertools
        names = list(self.vary)
        return [dict(zip(names, vals)) for vals in itertools.product(*(self.vary[n] for n in names))]

    def scene_options(self):
        """The physics options of the run's scene."""
        from ..scenes import SceneOptions
        return SceneOptions(iterations=self.iterations, ls_iterations=self.ls_iterations, sleep=self.sleep,
                            gripper_slot=self.gripper_slot, hand_friction=self.hand_friction,
                            gripper_motors=self.gripper_motors)

    def search_config(self) -> SearchConfig:
        """The static search configuration: ``k`` widened to the largest per-run ``k``."""
        return dataclasses.replace(self.search, k=max([self.search.k] + list(self.vary.get("k", []))))

    @property
    def runs(self) -> int:
        return self.seeds * len(self.variants())

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("search", "warp")}
        d["search"] = self.search.to_dict()
        d["warp"] = self.warp.to_dict()
        d["vary"] = {n: list(v) for n, v in self.vary.items()}
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "RunConfig":
        d = dict(d)
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known - {"versions", "environment", "scene_digest"}
        if unknown:
            raise InputError(f"unknown config keys: {', '.join(sorted(unknown))}")
        for k in ("versions", "environment", "scene_digest"):  # what a run folder records beside its config
            d.pop(k, None)
        s = d.pop("search", {}) or {}
        if not isinstance(s, dict):
            raise InputError(f"search must be a table of SearchConfig fields, got {type(s).__name__}")
        sknown = {f.name for f in dataclasses.fields(SearchConfig)}
        if set(s) - sknown:
            raise InputError(f"unknown search config keys: {', '.join(sorted(set(s) - sknown))}")
        s.setdefault("algo", d.get("algo", "nsmbs"))
        d["warp"] = WarpOptions.from_dict(d.get("warp") or {})
        try:
            return cls(search=SearchConfig(**s), **d)
        except TypeError as exc:
            raise InputError(f"bad config: {exc}") from None

    @classmethod
    def from_stored(cls, d: dict) -> "RunConfig":
        """The config of a run directory's ``config.json``: :meth:`from_dict`, except that a run written
        before ``sleep`` was stored ran without sleeping, so it goes on (and replays) without it."""
        if isinstance(d, dict) and "sleep" not in d:
            d = {**d, "sleep": False}
        return cls.from_dict(d)

    @classmethod
    def from_file(cls, path: str, search: dict | None = None, warp: dict | None = None, **overrides) -> "RunConfig":
        """The config in a TOML or JSON file; ``overrides`` (top-level fields), ``search``
        (:class:`SearchConfig` fields) and ``warp`` (:class:`WarpOptions` fields) that are not ``None``
        replace the file's values."""
        import tomllib
        try:
            with open(path, "rb") as fh:
                d = tomllib.load(fh) if path.endswith(".toml") else json.load(fh)
        except FileNotFoundError:
            raise InputError(f"config file not found: {path}") from None
        except Exception as exc:
            raise InputError(f"malformed config file {path}: {exc}") from None
        if not isinstance(d, dict):
            raise InputError(f"malformed config file {path}: expected a table of RunConfig fields")
        d.update({k: v for k, v in overrides.items() if v is not None})
        search = {k: v for k, v in (search or {}).items() if v is not None}
        if search and isinstance(d.get("search") or {}, dict):  # (a malformed one is from_dict's error)
            d["search"] = {**(d.get("search") or {}), **search}
        warp = {k: v for k, v in (warp or {}).items() if v is not None}
        if warp and isinstance(d.get("warp") or {}, dict):
            d["warp"] = {**(d.get("warp") or {}), **warp}
        return cls.from_dict(d)
