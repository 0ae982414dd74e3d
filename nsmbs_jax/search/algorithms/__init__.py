"""Registered search algorithms (name -> class)."""
from .map_elites import MapElites
from .ns import NS
from .nsmbs import NSMBS, NSMBSNoB2, NSMBSNoB3
from .random_search import RandomEA, RandomSearch

ALGORITHMS = {cls.name: cls for cls in (NSMBS, NSMBSNoB2, NSMBSNoB3, NS, MapElites, RandomSearch, RandomEA)}
