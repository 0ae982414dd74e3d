"""Throughput benchmark (see ``nsmbs_jax/bench.py``; also ``nsmbs bench``)."""
import sys

from nsmbs_jax.bench import main

if __name__ == "__main__":
    sys.exit(main())
