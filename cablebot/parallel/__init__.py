"""Many independent solves at once: work cut into chunks, each with its own seed, run in this
process, in a local pool of processes (``--workers N``) or on a Dask cluster (``--scheduler``).

The chunks are fixed by the work alone (their count, sizes and seeds never depend on how many
workers run them), so a result is the same bytes however it was run. A chunk whose worker is lost
is run again once; a chunk that fails twice is reported (``ChunkError``).
"""

from .run import CLUSTER_EXTRA, ChunkError, cluster_missing, run_chunks
from .split import Chunk, chunk_seeds, split

__all__ = ["CLUSTER_EXTRA", "Chunk", "ChunkError", "chunk_seeds", "cluster_missing", "run_chunks", "split"]
