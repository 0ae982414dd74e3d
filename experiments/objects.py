"""Paper §V-C: NSMBS with Baxter on the five objects (1000 generations, 10 seeds).

Reproduces: sample efficiency per generation per object (Fig. 7) and runs with a grasp (7/10 to 10/10).
"""
from common import EXPERIMENTS, execute, parse

if __name__ == "__main__":
    e = EXPERIMENTS["objects"]
    args = parse(__doc__.splitlines()[0], generations=e["generations"], seeds=e["seeds"])
    execute("objects", args, e["cells"])
