"""The dense search: few transfers per disc at densities 0.3-0.4 (the ``dense`` planner).

Parts: :mod:`.order` (which disc arrives when, from the dependency structure),
:mod:`.spots` (parking spots chosen lazily in free faces), :mod:`.reach` (walks to many
spots at once), :mod:`.attempt` (one attempt executing an order), :mod:`.bridge` (a
bidirectional arrangement tree finishing a stuck attempt), :mod:`.driver` (forward and
backward attempts, shortening, the best plan).
"""

from rearrange.search.dense.driver import DenseOptions, dense_plan

__all__ = ["DenseOptions", "dense_plan"]
