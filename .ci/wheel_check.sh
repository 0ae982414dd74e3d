#!/usr/bin/env bash
# The built wheel on its own: a fresh virtual environment outside the source tree runs the scene and
# evaluation commands from the installed package alone.
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf build dist
python3 -m pip wheel -q --no-deps . -w dist
rm -rf build
W=$(mktemp -d)
python3 -m venv "$W/venv"
"$W/venv/bin/python" -m pip install -q --upgrade pip
"$W/venv/bin/python" -m pip install -q dist/nsmbs_jax-*.whl
cd "$W"
"$W/venv/bin/nsmbs" scenes
"$W/venv/bin/nsmbs" scene baxter cube -o x.xml
"$W/venv/bin/python" -c "import numpy as np; np.save('g.npy', np.random.default_rng(0).uniform(-1, 1, (4, 22)))"
"$W/venv/bin/nsmbs" evaluate --robot baxter --object cube --genomes g.npy --threads 2
echo "wheel check: passed"
