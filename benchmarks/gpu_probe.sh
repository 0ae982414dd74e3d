#!/usr/bin/env bash
# GPU measurements for benchmarks/RESULTS.md, run on the device machine from the repo root:
#   bash benchmarks/gpu_probe.sh MODE        (writes JSON rows and logs to $OUT, or ./gpu_out)
# Needs the py3.12 wheels of mujoco-core / mujoco-mjx / trimesh / yourdfpy in .whm/ (or all of
# .whl/), installed into /tmp/site on the first call. The warp backend also needs warp-lang, whose
# wheel (149 MB) is over one call's 64 MiB: it travels as an xz'd tar of its package (without its
# CPU compiler, tests and examples) cut in two, .wpa/part00 with the wheels in a first call (kept in
# /tmp/wp) and .wpb/part01 in the next call on the same warm machine. How to make them:
# benchmarks/README.md, "Running the GPU rows".
#
# MODE  mjx   MJX-JAX: physics at $BATCHES for each pair in $SOLVERS, then the 10-seed search
#       warp  MuJoCo Warp: the 10-seed search for each pair in $WSOLVERS (first: it compiles the
#             CUDA kernels), then physics at $WBATCHES with raw MuJoCo Warp alongside
#       wphys only the warp physics part
#       wgraph the warp rollout ($STEPS steps) at $WBATCHES (default 512) alone, once per MJX graph mode
#             in $WGRAPHS (NSMBS_WARP_GRAPH; "default" is MJX's WARP mode), each row with warp_graphs_max,
#             the most CUDA graphs one FFI call cached (32, the cache's limit, means it kept recapturing);
#             then the default mode with raw MuJoCo Warp interleaved, then the fastest mode at
#             $WBEST_BATCHES with raw alongside
#       split  where a generation's time goes (benchmarks/search_split.py): 10 seeds, every part, with a
#             Perfetto trace of one generation in $OUT/trace
#       cli   `nsmbs run --backend warp` end to end, once per seed count in $CLI_SEEDS with the matching
#             generation count in $CLI_GENS (default chunk, checkpoints, records); each run's timing.jsonl,
#             summary.json and config.json in $OUT/cli_<seeds>/
#       chunks the 100-seed generation at each chunk size in $CHUNKS (5000 children: one chunk, or two)
#       stages where a raw MuJoCo Warp step's time goes (benchmarks/warp_stages.py): one graph per stage and
#             per option variant at $SBATCHES (default 512 4096), kernels a stage launches, contact counts
#       unroll the warp rollout's scan unrolled (NSMBS_WARP_UNROLL) at each k in $UNROLLS: the rollout
#             alone at 500 worlds (search_split.py --only rollout, whole episodes), then the 10-seed
#             generation at the fastest k and at 1 (not with UNROLL_SEARCH=0)
#       cputhreads the native backend's C rollouts at $CTHREADS threads on the host's CPU
#             (benchmarks/native_threads.py): plain vs sensor model, fresh vs reused outputs, thread pool,
#             per-episode raw; $CVARIANTS picks some of them
#       mjxbudget MJX-JAX's rollout with the robot's contact budget against none (benchmarks/mjx_budget.py),
#             at each solver pair in $MSOLVERS (default 20 10 6 6),
#             alternating in one process, at $MBATCHES (default 4096 16384), episodes cut to $STEPS (200)
#       repeat whether a GPU run repeats: `nsmbs run --backend warp --seeds 10` for $RGENS generations (default
#             30) twice alike for each NSMBS_WARP_DETERMINISTIC in $RDETS (default none), then with
#             NSMBS_WARP_UNROLL=$RUNROLL (default 0: not run; it unrolls only the step scan); each pair's metrics.jsonl and last
#             checkpoint compared (same bits, or the first generation whose records differ) in $OUT/repeat.txt
#             ($RBACKEND picks another backend, e.g. native to try the mode on the CPU)
#       episode the whole-episode rollout (NSMBS_WARP_ROLLOUT=episode) against the scan of steps ($ROLLOUTS,
#             one process each): the 10-seed rollout and generation, then physics at $WBATCHES with raw
#       detcost what MuJoCo Warp's determinism costs (NSMBS_WARP_DETERMINISTIC in $DETS, default none all
#             none all, one process each): the 10-seed generation, then physics at $WBATCHES with raw
#       sweep the 10-seed, 1000-generation nsmbs run, resumed call after call (each stops it after $SWEEP_TIMEOUT s)
#       late  a late generation at each solver pair in $LSOLVERS: the sweep's folder (.swp/sweep.tgz) resumed
#             for $LGENS generations per pair, one process each, timing lines in $OUT/late.jsonl
#       gsteps the episode rollout's steps a graph (NSMBS_WARP_GRAPH_STEPS in $GSTEPS): the 500 episodes alone
#       streams the episode rollout's worlds in NSMBS_WARP_STREAMS parts, a CUDA stream each (k in $WSTREAMS;
#             on an H200 every k > 1 was slower):
#             the 500 episodes alone and the 10-seed generation, one process each; then physics at
#             $WBATCHES with raw MuJoCo Warp in as many parts, for each k in $WSPHYS
#       boxbox MuJoCo Warp's box-box collider (NSMBS_WARP_BOX_BOX in $BOXBOX, default gjk primitive): the
#             10-seed rollout and generation, the sweep's folder resumed (late), physics at $WBATCHES with raw
#       campaign experiments/campaign.py for a device window, in /tmp/campaign: the first call starts each
#             ';'-separated line of $CAMPAIGNS (campaign.py run arguments, e.g. "--experiments objects --cells
#             baxter-pin-nsmbs --backend warp; --experiments objects --cells baxter-sphere-nsmbs --backend
#             native --threads 14") as a background campaign of $GM minutes (default 24; a native line runs
#             with JAX_PLATFORMS=cpu on the host's cores); every call prints their status each 45 s until
#             $END s (default 540) or none runs, and once none runs packs the run folders (newest checkpoint,
#             15 MiB parts, campaign.py pack) and the logs into $OUT/parts. Parts carried in .cmp/ (the
#             earlier window's) are unpacked first, so the campaigns continue
#       setup only the installs (and keeping .wpa's part for the next call)
# Each part has its own timeout (env *_TIMEOUT) so that a call ends inside the device's 600 s.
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
# MuJoCo Warp's compiled CUDA kernels: kept in $OUT/warp_kernels.tar.xz after a warp mode, and
# restored from .wpk/ (carry it in the second call) to skip the first compile on a fresh machine
export WARP_CACHE_PATH=/tmp/wpcache
if [ -f .wpk/warp_kernels.tar.xz ] && [ ! -d /tmp/wpcache ]; then mkdir -p /tmp/wpcache && tar -xJf .wpk/warp_kernels.tar.xz -C /tmp/wpcache; fi
keep_kernels() { [ -d /tmp/wpcache ] && tar -cf - -C /tmp/wpcache . | xz -6 -T4 > "$OUT/warp_kernels.tar.xz"; ls -la "$OUT/warp_kernels.tar.xz" 2>/dev/null; }
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee -a "$OUT/gpu.txt"
python3 -c "import jax, mujoco; print('jax', jax.__version__, 'mujoco', mujoco.__version__, jax.devices())" | tee -a "$OUT/gpu.txt"
solver_args() { local a=($1) r="" i; for ((i = 0; i < ${#a[@]}; i += 2)); do r="$r --solver ${a[i]} ${a[i+1]}"; done; echo "$r"; }
quiet() { grep -v -i "warning\|^Module\|linesearch\|iterations limit" | tee -a "$OUT/bench.log" | tail -${1:-4}; }
B="python3 benchmarks/throughput.py --scenes kuka_iiwa14/cube --repeats ${REPEATS:-2}"
# each value k of $2 for the variable $1, one process each: search_split.py's 10-seed parts $3, rows to $OUT/$4
per_value() {
  local k
  for k in $2; do
    env "$1=$k" timeout ${PV_TIMEOUT:-240} python3 benchmarks/search_split.py --backend warp \
      --seeds 10 --repeats ${REPEATS:-3} --only $3 2>&1 | grep '^{\|rror' | tee -a "$OUT/$4"
  done
}
wphys() {
  timeout ${WPHYS_TIMEOUT:-240} $B --backends warp --batches ${WBATCHES:-512 4096 16384} $(solver_args "${WSOLVERS:-20 10 6 6}") \
    --json "$OUT/warp_physics.json" 2>&1 | quiet 8
}
case "${1:-mjx}" in
  mjx)
    timeout ${PHYS_TIMEOUT:-300} $B --backends mjx --batches ${BATCHES:-16384} $(solver_args "${SOLVERS:-20 10 6 6}") \
      --json "$OUT/mjx_physics.json" 2>&1 | quiet 6
    timeout ${SEARCH_TIMEOUT:-200} $B --backends mjx --batches --search 10 --search-seeds 10 --solver 20 10 \
      --json "$OUT/mjx_search.json" 2>&1 | quiet 4
    ;;
  warp)
    timeout ${WSEARCH_TIMEOUT:-300} $B --backends warp --batches --search 10 --search-seeds 10 $(solver_args "${WSOLVERS:-20 10 6 6}") \
      --json "$OUT/warp_search.json" 2>&1 | quiet 6
    wphys
    keep_kernels
    ;;
  wphys)
    wphys
    ;;
  wgraph)
    export NSMBS_WARP_ROLLOUT=step  # a diagnostic of the step scan (MJX's per-step FFI calls)
    # episodes cut to $STEPS steps (the rollout alone, as bench --steps does): a mode that recaptures
    # costs ~18 ms a step, so whole episodes would not fit one call
    S="--steps ${STEPS:-400}"
    for g in ${WGRAPHS:-default WARP_STAGED WARP_STAGED_EX JAX}; do
      if [ "$g" = default ]; then unset NSMBS_WARP_GRAPH; else export NSMBS_WARP_GRAPH=$g; fi
      timeout ${WGRAPH_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512} --solver 20 10 $S --no-raw \
        --json "$OUT/warp_graph_$g.json" 2>&1 | quiet 3
      [ "$g" = default ] && keep_kernels
    done
    # MJX's default mode again, now with raw MuJoCo Warp interleaved in the process (as bench does)
    unset NSMBS_WARP_GRAPH
    timeout ${WGRAPH_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512} --solver 20 10 $S \
      --json "$OUT/warp_graph_default_raw.json" 2>&1 | quiet 3
    # the fastest mode at larger batches, with raw alongside
    best=$(python3 -c "
import glob, json
r = [(x['steps_per_s'], f.split('warp_graph_')[1][:-5]) for f in glob.glob('$OUT/warp_graph_*.json')
     if not f.endswith('_raw.json') for x in json.load(open(f))]
print(max(r)[1] if r else 'default')")
    echo "fastest graph mode at ${WBATCHES:-512}: $best" | tee -a "$OUT/bench.log"
    if [ "$best" = default ]; then unset NSMBS_WARP_GRAPH; else export NSMBS_WARP_GRAPH=$best; fi
    timeout ${WBEST_TIMEOUT:-200} $B --backends warp --batches ${WBEST_BATCHES:-4096 16384} --solver 20 10 $S \
      --json "$OUT/warp_best_$best.json" 2>&1 | quiet 4
    unset NSMBS_WARP_GRAPH
    ;;
  split)
    SP="python3 benchmarks/search_split.py --backend warp"
    timeout ${SPLIT_TIMEOUT:-240} $SP --seeds 10 --repeats 3 --scan 3 --trace "$OUT/trace" 2>&1 | grep '^{\|rror' | tee -a "$OUT/split.jsonl"
    ;;
  cli)
    G=(${CLI_GENS:-30 20}); i=0
    for s in ${CLI_SEEDS:-10 100}; do
      rm -rf /tmp/run; mkdir -p "$OUT/cli_$s"
      ( time timeout ${RUN_TIMEOUT:-200} python3 -m nsmbs_jax.cli run --robot kuka_iiwa14 --object cube --backend warp \
          --seeds $s --generations ${G[$i]} --out /tmp/run --quiet ) 2>&1 | grep -v -i "warning" | tail -8 | tee "$OUT/cli_$s/run.log"
      cp /tmp/run/timing.jsonl /tmp/run/summary.json /tmp/run/config.json "$OUT/cli_$s/" 2>/dev/null
      i=$((i + 1))
    done
    ;;
  chunks)
    for c in ${CHUNKS:-5000 4096 2500}; do
      timeout ${CHUNK_TIMEOUT:-120} python3 benchmarks/search_split.py --backend warp --seeds ${CSEEDS:-100} --chunk $c \
        --repeats 2 --scan 2 --only generation scan 2>&1 | grep '^{\|rror' | tee -a "$OUT/chunks.jsonl"
    done
    ;;
  stages)
    timeout ${STAGES_TIMEOUT:-400} python3 benchmarks/warp_stages.py --batches ${SBATCHES:-512 4096} --replays ${REPLAYS:-200} \
      --rounds ${ROUNDS:-3} ${SONLY:+--only $SONLY} 2>&1 | grep '^{\|rror' | tee -a "$OUT/stages.jsonl"
    keep_kernels
    ;;
  unroll)
    export NSMBS_WARP_ROLLOUT=step  # a diagnostic of the step scan (MJX's per-step FFI calls)
    # split_at K FILE ARGS...: the 10-seed search_split.py at unroll K, its rows appended to $OUT/FILE
    split_at() { NSMBS_WARP_UNROLL=$1 timeout ${UNROLL_TIMEOUT:-100} python3 benchmarks/search_split.py --backend warp \
      --seeds 10 --repeats ${REPEATS:-3} "${@:3}" 2>&1 | grep '^{\|rror' | tee -a "$OUT/$2"; }
    for u in ${UNROLLS:-1 4 2 8}; do split_at $u unroll.jsonl --only rollout; done
    best=$(python3 -c "
import json
r = [json.loads(l) for l in open('$OUT/unroll.jsonl') if l.startswith('{')]
print(min(r, key=lambda x: x['rollout_s'])['warp_unroll'] if r else 1)")
    echo "fastest unroll: $best" | tee -a "$OUT/bench.log"
    [ "${UNROLL_SEARCH:-1}" = 0 ] && exit 0
    for u in $(echo "$best 1" | tr ' ' '\n' | sort -u); do split_at $u unroll_search.jsonl --scan 3 --only generation scan; done
    ;;
  cputhreads)
    JAX_PLATFORMS=cpu timeout ${CT_TIMEOUT:-400} python3 benchmarks/native_threads.py kuka_iiwa14/cube --batch ${CBATCH:-64} \
      --threads ${CTHREADS:-1 2 4 8} --repeats ${REPEATS:-5} ${CVARIANTS:+--variants $CVARIANTS} --json "$OUT/cputhreads.json" 2>&1 | grep -v -i warning | tee -a "$OUT/cputhreads.md"
    ;;
  mjxbudget)
    timeout ${MB_TIMEOUT:-500} python3 benchmarks/mjx_budget.py --scenes ${MSCENES:-kuka_iiwa14/cube} --batches ${MBATCHES:-4096 16384} \
      $(solver_args "${MSOLVERS:-20 10 6 6}") \
      --steps ${STEPS:-200} --repeats ${REPEATS:-3} --json "$OUT/mjx_budget.json" 2>&1 | quiet 14
    ;;
  repeat)
    # for each NSMBS_WARP_DETERMINISTIC value in $RDETS (default none): two alike runs, a_<det> and b_<det>;
    # then, if RUNROLL is set (not 0), one run at unroll $RUNROLL (u_<first det>) compared with a_<first det>
    R="python3 -m nsmbs_jax.cli run --robot kuka_iiwa14 --object cube --backend ${RBACKEND:-warp} --seeds 10 --generations ${RGENS:-30} --quiet"
    RDETS=${RDETS:-none}; first=${RDETS%% *}; runs=""
    for det in $RDETS; do runs="$runs a_$det:$det:1 b_$det:$det:1"; done
    [ "${RUNROLL:-0}" != 0 ] && runs="$runs u_$first:$first:${RUNROLL:-0}"  # unrolls only the step scan
    for r in $runs; do
      IFS=: read -r name det un <<< "$r"; rm -rf /tmp/rep_$name
      NSMBS_WARP_DETERMINISTIC=$det NSMBS_WARP_UNROLL=$un timeout ${RUN_TIMEOUT:-150} $R --out /tmp/rep_$name 2>&1 | grep -v -i warning | tail -2
      mkdir -p "$OUT/repeat_$name" && cp /tmp/rep_$name/metrics.jsonl /tmp/rep_$name/timing.jsonl "$OUT/repeat_$name/" 2>/dev/null
    done
    echo "${RGENS:-30} generations, rollout ${NSMBS_WARP_ROLLOUT:-episode}" | tee -a "$OUT/repeat.txt"
    RDETS=$RDETS RUNROLL=${RUNROLL:-0} python3 - <<'PY' 2>&1 | tee -a "$OUT/repeat.txt"
import json, os, jax, numpy as np
from nsmbs_jax.runs import checkpoint
def first_diff(x, y):
    a, b = (open(f"/tmp/rep_{d}/metrics.jsonl").read().splitlines() for d in (x, y))
    gens = [json.loads(u)["generation"] for u, v in zip(a, b) if u != v]
    ca, cb = (checkpoint.load(f"/tmp/rep_{d}/checkpoints", checkpoint.available(f"/tmp/rep_{d}/checkpoints")[-1]) for d in (x, y))
    same = all(np.array_equal(u, v) for u, v in zip(jax.tree.leaves(ca), jax.tree.leaves(cb)))
    return f"runs {x} and {y}: " + ("the same records and last checkpoint, bit for bit" if same and not gens and len(a) == len(b)
                                     else f"differ (first differing record at generation {min(gens) if gens else '-'}; last checkpoint {'same' if same else 'differs'})")
dets = os.environ["RDETS"].split()
for det in dets:
    try:
        print(first_diff(f"a_{det}", f"b_{det}"), f"(alike, NSMBS_WARP_DETERMINISTIC={det})")
    except Exception as e:
        print(f"a_{det} / b_{det}: {type(e).__name__}: {e}")
if os.environ["RUNROLL"] != "0":
    try:
        print(first_diff(f"a_{dets[0]}", f"u_{dets[0]}"), f"(unroll 1 and {os.environ['RUNROLL']})")
    except Exception as e:
        print(f"u: {type(e).__name__}: {e}")
PY
    ;;
  episode)
    # the whole-episode rollout (NSMBS_WARP_ROLLOUT=episode) against the scan of steps, one process each,
    # in the order of $ROLLOUTS: the 500 episodes alone and the 10-seed generation; then physics at
    # $WBATCHES with raw MuJoCo Warp alongside, episode mode
    for r in ${ROLLOUTS:-episode step episode step}; do
      NSMBS_WARP_ROLLOUT=$r timeout ${EP_TIMEOUT:-120} python3 benchmarks/search_split.py --backend warp \
        --seeds 10 --repeats ${REPEATS:-3} --scan 3 --only rollout generation scan 2>&1 | grep '^{\|rror' | tee -a "$OUT/episode_search.jsonl"
    done
    NSMBS_WARP_ROLLOUT=episode timeout ${WPHYS_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512 16384} --solver 20 10 \
      --json "$OUT/episode_physics.json" 2>&1 | quiet 4
    keep_kernels
    ;;
  detcost)
    # what MuJoCo Warp's determinism (NSMBS_WARP_DETERMINISTIC) costs: the 10-seed generation
    # (search_split.py) and physics at $WBATCHES (ours and raw, both with the same setting), one
    # process per setting in $DETS, in the order given (default: none all none all)
    for det in ${DETS:-none all none all}; do
      NSMBS_WARP_DETERMINISTIC=$det timeout ${DET_TIMEOUT:-100} python3 benchmarks/search_split.py --backend warp \
        --seeds 10 --repeats ${REPEATS:-3} --scan 3 --only generation scan 2>&1 | grep '^{\|rror' | tee -a "$OUT/detcost_search.jsonl"
    done
    for det in $(echo ${DETS:-none all} | tr ' ' '\n' | awk '!s[$0]++'); do
      NSMBS_WARP_DETERMINISTIC=$det timeout ${WPHYS_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512 16384} --solver 20 10 \
        --json "$OUT/detcost_physics_$det.json" 2>&1 | quiet 4
    done
    ;;
  sweep)
    # the 10-seed, 1000-generation sweep through nsmbs run, over as many calls as it takes on one warm
    # machine: the first call starts /tmp/sweep, each call stops it at a chunk's end after
    # $SWEEP_TIMEOUT s (SIGTERM: it checkpoints and writes its timing line), the next call resumes it
    # $OUT/sweep.tgz (the run folder with its latest checkpoint) comes back each call: put it in .swp/ and
    # carry it, and a fresh machine resumes the run from there
    # SWEEP_FRESH=1 ignores .swp (a folder carried into an earlier call stays in a warm machine's tree)
    if [ ! -f /tmp/sweep/config.json ] && [ -f .swp/sweep.tgz ] && [ -z "${SWEEP_FRESH:-}" ]; then
      mkdir -p /tmp/sweep && tar -xzf .swp/sweep.tgz -C /tmp/sweep && echo "resuming the carried .swp/sweep.tgz" | tee -a "$OUT/sweep.log"
    fi
    if [ -f /tmp/sweep/config.json ]; then cmd="python3 -m nsmbs_jax.cli resume /tmp/sweep --quiet"
    else cmd="python3 -m nsmbs_jax.cli run --robot kuka_iiwa14 --object cube --backend ${SWEEP_BACKEND:-warp} --seeds 10 --generations ${SWEEP_GENS:-1000} --out /tmp/sweep --quiet"; fi
    echo "$cmd" | tee -a "$OUT/sweep.log"; env | grep '^NSMBS_' | tee -a "$OUT/sweep.log"
    ( time timeout ${SWEEP_TIMEOUT:-540} $cmd ) 2>&1 | grep -v -i "warning" | tail -6 | tee -a "$OUT/sweep.log"
    cp /tmp/sweep/timing.jsonl /tmp/sweep/config.json "$OUT/" 2>/dev/null; cp /tmp/sweep/summary.json "$OUT/" 2>/dev/null
    last=$(ls /tmp/sweep/checkpoints 2>/dev/null | sort | tail -1)
    (cd /tmp/sweep && tar -czf "$OUT/sweep.tgz" $(ls -A | grep -v '^checkpoints$') ${last:+checkpoints/$last}) && ls -la "$OUT/sweep.tgz"
    python3 - <<'PY' 2>&1 | tee -a "$OUT/sweep.log"
import json
t = [json.loads(l) for l in open("/tmp/sweep/timing.jsonl")]
wall = sum(x["startup_s"] + x["search_s"] for x in t)
gens = sum(sum(n for n, _ in x["chunk_seconds"]) for x in t)
print(f"{len(t)} calls, generations {t[0]['from_generation']} to {t[-1]['to_generation']} ({gens} in chunks), {wall:.1f} s of startup and search together"
      f" ({wall / max(gens, 1):.3f} s a generation; 1000 at that rate: {wall / max(gens, 1) * 1000 / 60:.1f} min)")
g, bins = t[0]["from_generation"], {}
for x in t:
    for n, sec in x["chunk_seconds"]:
        bins.setdefault(g // 100, []).append((n, sec)); g += n
print("s a generation in the chunks, by hundreds of generations:",
      ", ".join(f"{b * 100}+: {sum(s for _, s in v) / sum(n for n, _ in v):.3f}" for b, v in sorted(bins.items())))
PY
    keep_kernels
    ;;
  gsteps)
    # the episode rollout's steps a graph (NSMBS_WARP_GRAPH_STEPS in $GSTEPS, one process each, in that
    # order): the 10-seed generation's 500 episodes alone
    PV_TIMEOUT=${GS_TIMEOUT:-90} per_value NSMBS_WARP_GRAPH_STEPS "${GSTEPS:-8 1 8 1}" rollout gsteps.jsonl
    ;;
  streams)
    # the episode rollout's worlds cut into NSMBS_WARP_STREAMS parts, a CUDA stream each (k in $WSTREAMS,
    # one process each, in that order): the 10-seed generation's 500 episodes alone and one jitted generation
    PV_TIMEOUT=${ST_TIMEOUT:-240} per_value NSMBS_WARP_STREAMS "${WSTREAMS:-1 2 4 8 1 4}" "rollout generation" streams.jsonl
    keep_kernels
    # then physics at $WBATCHES (default 512) for each k in $WSPHYS (default 1 4), raw MuJoCo Warp cut into the
    # same parts alongside: whether the card overlaps MuJoCo Warp's own chains, not only ours
    for k in ${WSPHYS:-1 4}; do
      NSMBS_WARP_STREAMS=$k timeout ${WPHYS_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512} --solver 20 10 \
        --json "$OUT/streams_physics_$k.json" 2>&1 | quiet 3
    done
    ;;
  late)
    # what a late generation costs at each solver pair in $LSOLVERS (default 20 10 6 6 20 10, in that order,
    # one process each): the sweep's run folder (.swp/sweep.tgz, or $LATE_TGZ), unpacked afresh for each
    # pair with its config's solver caps set to the pair, resumed for $LGENS more generations (default 20)
    # from its latest checkpoint; each resumed run's timing line (steady s a generation, chunk seconds)
    # goes to $OUT/late.jsonl. A late population touches the object, so this is where the caps can matter.
    # Without it, a sweep folder left in /tmp/sweep by an earlier `sweep` call on this warm machine
    # (e.g. SWEEP_GENS=300) serves, from its latest checkpoint.
    T=${LATE_TGZ:-.swp/sweep.tgz}
    if [ ! -f "$T" ] && [ -f /tmp/sweep/config.json ]; then
      (cd /tmp/sweep && tar -czf /tmp/sweep_late.tgz $(ls -A | grep -v '^checkpoints$') checkpoints/$(ls checkpoints | sort | tail -1))
      T=/tmp/sweep_late.tgz
    fi
    [ -f "$T" ] || { echo "late: no $T (carry .swp) and no /tmp/sweep"; exit 2; }
    a=(${LSOLVERS:-20 10 6 6 20 10})
    for ((i = 0; i < ${#a[@]}; i += 2)); do
      d=/tmp/late_$i; rm -rf $d; mkdir -p $d && tar -xzf "$T" -C $d
      g=$(python3 - "$d" "${a[i]}" "${a[i+1]}" <<'PY'
import json, os, sys
d, it, ls = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
p = os.path.join(d, "config.json"); c = json.load(open(p))
c["iterations"], c["ls_iterations"] = it, ls
json.dump(c, open(p, "w"), indent=1)
print(max(int(x) for x in os.listdir(os.path.join(d, "checkpoints"))))
PY
)
      timeout ${LATE_TIMEOUT:-150} python3 -m nsmbs_jax.cli resume $d --generations $((g + ${LGENS:-20})) --quiet 2>&1 \
        | grep -v -i "warning" | tail -2
      python3 -c "import json,sys; t=json.loads(open('$d/timing.jsonl').readlines()[-1]); t['solver']='${a[i]}/${a[i+1]}'; t['box_box']='${NSMBS_WARP_BOX_BOX:-primitive}'; print(json.dumps(t))" \
        | tee -a "$OUT/late.jsonl"
    done
    keep_kernels
    ;;
  boxbox)
    # MuJoCo Warp's box-box collider (NSMBS_WARP_BOX_BOX: primitive, the default, is
    # MuJoCo's box-box routine as in C; gjk is MuJoCo Warp's own default), each value of $BOXBOX in that
    # order (default gjk primitive): the 10-seed rollout and generation from the initial population,
    # one process each; the sweep's generation-1000 folder resumed for $LGENS generations (late, 20/10);
    # physics at $WBATCHES (default 512) with raw MuJoCo Warp, which runs the same collider
    PV_TIMEOUT=${BB_TIMEOUT:-150} per_value NSMBS_WARP_BOX_BOX "${BOXBOX:-gjk primitive}" "rollout generation" boxbox.jsonl
    for v in ${BOXBOX:-gjk primitive}; do NSMBS_WARP_BOX_BOX=$v LSOLVERS="20 10" bash "$0" late; done
    for v in ${BOXBOX:-gjk primitive}; do
      NSMBS_WARP_BOX_BOX=$v timeout ${WPHYS_TIMEOUT:-150} $B --backends warp --batches ${WBATCHES:-512} --solver 20 10 \
        --json "$OUT/boxbox_physics_$v.json" 2>&1 | quiet 3
    done
    keep_kernels
    ;;
  campaign)
    C=/tmp/campaign; T0=$(date +%s)
    if [ -d .cmp ] && [ ! -d $C ]; then python3 experiments/campaign.py unpack --parts .cmp --out $C || exit 1; fi
    if ! ls $C/*.pid >/dev/null 2>&1; then
      mkdir -p $C
      IFS=';' read -ra lines <<< "${CAMPAIGNS:?set CAMPAIGNS to campaign.py run arguments, ';' between campaigns}"
      for l in "${lines[@]}"; do
        case "$l" in *"--backend native"*) plat=cpu ;; *) plat=${JAX_PLATFORMS:-} ;; esac
        JAX_PLATFORMS=$plat python3 experiments/campaign.py run --out $C --minutes ${GM:-24} $l --background || exit 1
      done
    fi
    alive() { for f in $C/*.pid; do kill -0 "$(cat "$f")" 2>/dev/null && return 0; done; return 1; }
    while alive && [ $(( $(date +%s) - T0 )) -lt ${END:-540} ]; do
      sleep 45; echo "---- $(( $(date +%s) - T0 )) s"
      python3 experiments/campaign.py status --out $C
      for f in $C/*.log; do tail -c 300 "$f" | tr '\r' '\n' | grep -v -i warning | tail -1 | cut -c1-160; done
      nvidia-smi --query-gpu=utilization.gpu,memory.used --format=csv,noheader
    done
    if ! alive; then
      rm -rf "$OUT/parts" && python3 experiments/campaign.py pack --out $C --parts "$OUT/parts" --part-mb 15
      (cd $C && tar -czf "$OUT/parts/logs.tgz" *.log) && ls -la "$OUT/parts"
    fi
    ;;
  setup)
    ;;
  *)
    echo "unknown mode $1 (mjx, warp, wphys, wgraph, split, cli, chunks, stages, unroll, cputhreads, mjxbudget, repeat, episode, detcost, sweep, late, gsteps, streams, boxbox, campaign, setup)"; exit 2
    ;;
esac
