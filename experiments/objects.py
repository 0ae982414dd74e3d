"""Paper §V-C: NSMBS with Baxter on the five objects (1000 generations, 10 seeds).

Reproduces: sample efficiency per generation per object (Fig. 7) and runs with a grasp (7/10 to 10/10).
"""
from common import execute, parse

if __name__ == "__main__":
    args = parse(__doc__.splitlines()[0], generations=1000, seeds=10)
    execute("objects", args, [("baxter", o, "nsmbs") for o in ("cube", "sphere", "mug", "pin", "gamepad")])
