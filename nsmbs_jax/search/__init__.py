"""The search: state pytrees, operators, novelty, selection, archive, one module per algorithm."""
from .algorithms import ALGORITHMS
from .config import SearchConfig
from .hyper import Hyper
from .loop import Search, make_search

__all__ = ["ALGORITHMS", "Hyper", "SearchConfig", "Search", "make_search"]
