"""Paper §V-A: NSMBS on the three robots with the mug (1000 generations, 10 seeds).

Reproduces: repertoire sizes (13148 +- 4574 Baxter, 3490 +- 4706 Pepper, 3929 +- 2262 Kuka),
coverage and sample efficiency per robot (Fig. 2), mug grasp-style shares (Fig. 3). Pepper's hand
runs with the reference's link friction and finger motors (``EXPERIMENTS["multi_robot"]["options"]``).
"""
from common import EXPERIMENTS, execute, parse

if __name__ == "__main__":
    e = EXPERIMENTS["multi_robot"]
    args = parse(__doc__.splitlines()[0], generations=e["generations"], seeds=e["seeds"])
    execute("multi_robot", args, e["cells"], e.get("options"))
