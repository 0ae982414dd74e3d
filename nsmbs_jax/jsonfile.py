"""Writing JSON files so that a reader never sees half of one."""
from __future__ import annotations

import json
import os


def write_json(path, obj, indent=1):
    """Write ``obj`` to ``path`` as JSON. The text goes to ``path.tmp`` first and is moved into place
    with ``os.replace``, so a run cut short mid-write leaves the last whole file; if ``obj`` cannot be
    written, the old file stays as it was and no ``.tmp`` is left behind."""
    tmp = f"{path}.tmp"
    try:
        with open(tmp, "w") as fh:
            json.dump(obj, fh, indent=indent)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
