"""A digest of the facts a scene is built from, so a run folder can tell whether a later version of
the package would continue it on the same scene."""
from __future__ import annotations

import dataclasses
import hashlib
import json


def _canonical(x):
    """Plain JSON data for a spec: dataclasses by field, functions by their qualified name."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        omit = getattr(x, "DIGEST_OMITS_DEFAULT", ())  # options added later, left out at their default
        return {f.name: _canonical(getattr(x, f.name)) for f in dataclasses.fields(x)
                if not (f.name in omit and getattr(x, f.name) == f.default)}
    if callable(x):
        return f"{x.__module__}.{x.__qualname__}"
    if isinstance(x, dict):
        return {str(k): _canonical(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    return x


def facts_digest(robot: str, obj: str, options) -> str:
    """16 hex digits of SHA-256 over the robot's :class:`~nsmbs_jax.scenes.robots.RobotSpec`, the
    object's :class:`~nsmbs_jax.scenes.objects.ObjectSpec`, the :class:`SceneOptions` and the bytes of
    the robot's URDF: every fact of a scene that lives in the specs (joint caps, motor gains, gripper,
    frictions, placement, sizes) or in its model file (kinematics, collision shapes, masses).
    The same on every machine; any change to one of those facts changes it."""
    from .objects import get_object
    from .robots import get_robot
    spec = get_robot(robot)
    text = json.dumps(_canonical((spec, get_object(obj), options)), sort_keys=True)
    h = hashlib.sha256(text.encode())
    with open(spec.urdf_path, "rb") as fh:
        h.update(fh.read())
    return h.hexdigest()[:16]
