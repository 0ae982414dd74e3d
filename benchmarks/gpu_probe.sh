#!/usr/bin/env bash
# GPU measurements for benchmarks/RESULTS.md, run on the device machine from the repo root:
#   bash benchmarks/gpu_probe.sh            (writes JSON rows to $OUT, or ./gpu_out)
# Needs the py3.12 wheels of mujoco-core / mujoco-mjx / trimesh / yourdfpy in .whm/ (or all of
# .whl/). The warp backend also needs warp-lang, whose wheel (149 MB) is over one call's 64 MiB:
# it travels as an xz'd tar of its package (without its CPU compiler, tests and examples) cut in
# two: .wpa/part00 with the wheels in a first call (any mode), kept in /tmp/wp, and .wpb/part01 in
# the next call on the same warm machine (mode warp-only). How to make them: benchmarks/RESULTS.md,
# GPU section.
set -u
OUT=${OUT:-gpu_out}; mkdir -p "$OUT"
if [ -d .wpa ]; then mkdir -p /tmp/wp && cp .wpa/* /tmp/wp/; fi
if [ ! -d /tmp/site/mujoco ]; then
  W=.whm; [ -d .whm ] || W=.whl
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target /tmp/site $W/*.whl || exit 1
fi
if [ -d .wpb ] && [ ! -d /tmp/site/warp ]; then
  cat /tmp/wp/part00 .wpb/part01 | xz -d | tar -x -C /tmp/site || echo "warp-lang: a part is missing (was the machine given back between the calls?)"
fi
export PYTHONPATH=/tmp/site:$PWD
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
python3 -c "import jax, mujoco; print('jax', jax.__version__, 'mujoco', mujoco.__version__, jax.devices())" | tee -a "$OUT/gpu.txt"
B="python3 benchmarks/throughput.py --scenes kuka_iiwa14/cube --backends mjx --repeats 2"
experiments() {
  # the device host's CPUs run the native backend (MJX at 500 episodes a generation is latency-bound)
  G=${G:-60}; S=${S:-10}; T=${T:-$(( $(nproc) - 2 ))}
  timeout ${EXP_TIMEOUT:-470} python3 experiments/multi_robot.py --backend native --threads $T --generations $G --seeds $S \
    --out /tmp/runs/multi > /tmp/multi.log 2>&1
  tail -c 3000 /tmp/multi.log | tr '\r' '\n' | grep -v -i "warn" | tail -14
  cp /tmp/runs/multi/report/table.md "$OUT/multi_table.md"; cp /tmp/runs/multi/summaries.json "$OUT/multi_summaries.json"
  cp /tmp/runs/multi/report/figures/sample_efficiency_per_generation.png /tmp/runs/multi/report/figures/mug_styles.png "$OUT/"
}
warp() {
  # the search first: its program also compiles MuJoCo Warp's CUDA kernels (NVRTC; in the first
  # measurement a physics sweep run first printed no row in 170 s); the sweep then finds them cached
  W="python3 benchmarks/throughput.py --scenes kuka_iiwa14/cube --backends warp --repeats 2"
  timeout ${WSEARCH_TIMEOUT:-300} $W --batches --search 10 --search-seeds 10 --json "$OUT/warp_search.json" 2>&1 | grep -v -i "warning\|^Module\|linesearch" | tee -a "$OUT/bench.log" | tail -4
  timeout ${WPHYS_TIMEOUT:-200} $W --batches ${WBATCHES:-4096 16384} --json "$OUT/warp_default.json" 2>&1 | grep -v -i "warning\|^Module\|linesearch" | tee -a "$OUT/bench.log" | tail -4
}
case "${1:-all}" in
  gpu|warp-only)
    warp
    ;;&
  both)
    experiments > /tmp/exp.out 2>&1 &
    EXP=$!
    ;;&
  gpu|all|both|physics)
    timeout ${PHYS_TIMEOUT:-180} $B --batches ${BATCHES:-512 4096 16384} --json "$OUT/mjx_default.json" 2>&1 | grep -v Warning | tee -a "$OUT/bench.log" | tail -4
    [ -n "${SOLVER_VARIANTS:-}" ] && timeout 120 $B --batches 512 4096 --solver 2 4 --json "$OUT/mjx_s24.json" 2>&1 | grep -v Warning | tee -a "$OUT/bench.log" | tail -3
    ;;&
  gpu|all|both|search)
    timeout ${SEARCH_TIMEOUT:-190} $B --batches --search 10 --search-seeds 10 --solver 20 10 ${SOLVER_VARIANTS:+--solver 2 4} --json "$OUT/search.json" 2>&1 | grep -v Warning | tee -a "$OUT/bench.log" | tail -4
    ;;&
  experiments)
    experiments
    ;;
  both)
    wait $EXP; cat /tmp/exp.out
    ;;
esac
