"""Work cut into chunks fixed by the work alone, each with a seed spawned from the run's seed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Chunk", "chunk_seeds", "split"]


@dataclass(frozen=True)
class Chunk:
    """Items ``start`` to ``stop`` (excluded) of the work, the ``index``-th chunk, with its seed.

    Attributes
    ----------
    index, start, stop : int
    seed : numpy.random.SeedSequence or None
        Spawned from the run's seed: the chunk's random draws are its own, the same in any worker.
    """

    index: int
    start: int
    stop: int
    seed: np.random.SeedSequence | None = None

    @property
    def size(self) -> int:
        """How many items the chunk holds."""
        return self.stop - self.start

    def rng(self) -> np.random.Generator:
        """The chunk's own random generator (from its seed).

        Returns
        -------
        numpy.random.Generator
        """
        if self.seed is None:
            raise ValueError("this chunk has no seed")
        return np.random.default_rng(self.seed)


def chunk_seeds(seed: int, count: int) -> list[np.random.SeedSequence]:
    """``count`` independent seeds spawned from ``seed`` (numpy's SeedSequence.spawn).

    Parameters
    ----------
    seed : int
    count : int

    Returns
    -------
    list of numpy.random.SeedSequence
    """
    return list(np.random.SeedSequence(seed).spawn(count))


def split(total: int, size: int, seed: int | None = None) -> list[Chunk]:
    """``total`` items in chunks of ``size`` (the last one shorter), seeded from ``seed`` if given.

    Parameters
    ----------
    total : int
    size : int
        Items a chunk, >= 1: a constant of the work, never the number of workers.
    seed : int, optional

    Returns
    -------
    list of Chunk
    """
    if size < 1:
        raise ValueError("a chunk holds at least one item")
    starts = list(range(0, total, size))
    seeds: list = chunk_seeds(seed, len(starts)) if seed is not None else [None] * len(starts)
    return [Chunk(i, s, min(s + size, total), seeds[i]) for i, s in enumerate(starts)]
