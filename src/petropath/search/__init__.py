"""The compiled search core: the best-first kernel, its search spec, heuristics and distance fields."""

from petropath.search.field import distance_field, field_path

__all__ = ["distance_field", "field_path"]
