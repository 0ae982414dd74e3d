"""Paper §V-B: the seven algorithms on Baxter + mug (2000 generations, 20 seeds).

Reproduces: sample efficiency and coverage per algorithm (Fig. 4), successful-run rate, first
success generation and sample efficiency per generation (Fig. 5).
"""
from common import execute, parse

ALGOS = ("nsmbs", "nsmbs-no-b2", "nsmbs-no-b3", "ns", "map-elites", "random", "random-ea")

if __name__ == "__main__":
    args = parse(__doc__.splitlines()[0], generations=2000, seeds=20)
    execute("comparison", args, [("baxter", "mug", a) for a in ALGOS])
