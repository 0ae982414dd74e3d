"""Paper §V-B: the seven algorithms on Baxter + mug (2000 generations, 20 seeds).

Reproduces: sample efficiency and coverage per algorithm (Fig. 4), successful-run rate, first
success generation and sample efficiency per generation (Fig. 5).
"""
from common import EXPERIMENTS, execute, parse

if __name__ == "__main__":
    e = EXPERIMENTS["comparison"]
    args = parse(__doc__.splitlines()[0], generations=e["generations"], seeds=e["seeds"])
    execute("comparison", args, e["cells"])
