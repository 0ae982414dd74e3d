"""The search: state pytrees, operators, novelty, selection, archive, one module per algorithm."""
from .algorithms import ALGORITHMS
from .config import SearchConfig
from .loop import Search, make_search

__all__ = ["ALGORITHMS", "SearchConfig", "Search", "make_search"]
