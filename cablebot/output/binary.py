"""A sweep's results in binary formats: ``sweep.npz`` (numpy) and ``tip.parquet`` with
``profiles.parquet`` (pyarrow, the optional extra ``cablebot[parquet]``).

Both take the rows of a sweep chunk by chunk, as ``tables.SweepTables`` does, so that memory
stays bounded by a chunk whatever the number of pulls. Their numbers are the doubles themselves,
not 14-digit text: no formatting (about half a CSV sweep's time), and a file about half the size.

sweep.npz is a zip of .npy arrays, as ``numpy.savez`` writes it, one per quantity: ``pull_mm``
(P,), ``points_mm`` and ``normals`` (P, n+1, 3), ``holes_mm/NAME`` (P, n+1, 3), ``tip_mm`` (P, 3),
``deflection_mm``, ``tip_bend_deg`` and each extra column (P,), each flag (P,) bool, each label
(P,) text, and ``metadata``, the run's run.json as one JSON string. An array's rows are appended
to a file of its own in the set's temporary folder while the pulls are solved; at the end each is
copied, block by block, into the zip behind its .npy header (its length known only then).
"""

from __future__ import annotations

import os
import shutil
import zipfile
from pathlib import Path

import numpy as np

from .tables import TIP_COLUMNS, SweepRows, profiles_columns, profiles_table

#: The optional extra that brings pyarrow, named in the error when it is missing.
PARQUET_EXTRA = "cablebot[parquet]"


class SweepArrays:
    """sweep.npz of a sweep, built chunk by chunk (see the module docstring); ``add`` takes what
    ``SweepTables.add`` takes, ``write(file, metadata)`` writes the npz at the end; ``key`` names
    the first array (``pull_mm``, or ``row``), as in SweepTables."""

    def __init__(self, folder: Path, on_written=None, label_names=(), key: str = "pull_mm") -> None:
        self.folder, self.rows, self.on_written = Path(folder), 0, on_written
        self.key = key
        self._parts: dict[str, tuple] = {}  # key: (open file, dtype, shape of a row)
        self._labels: dict[str, list] = {name: [] for name in label_names}

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        for f, _, _ in self._parts.values():
            f.close()

    def _append(self, key: str, values) -> None:
        values = np.ascontiguousarray(values)
        if key not in self._parts:
            part = self.folder / f".sweep-{len(self._parts)}.part"
            self._parts[key] = (open(part, "wb"), values.dtype, values.shape[1:])
        f, dtype, shape = self._parts[key]
        f.write(values.astype(dtype, copy=False).tobytes())

    def add(self, rows: SweepRows) -> None:
        """Add the arrays of some pulls.

        Parameters
        ----------
        rows : tables.SweepRows
        """
        points = np.asarray(rows.points, float)
        self._append(self.key, np.asarray(rows.pulls_mm, float))
        self._append("points_mm", points + 0.0)
        self._append("normals", np.asarray(rows.normals, float) + 0.0)
        for name, h in rows.holes.items():
            self._append(f"holes_mm/{name}", np.asarray(h, float) + 0.0)
        self._append("tip_mm", points[:, -1] + 0.0)
        self._append("deflection_mm", np.asarray(rows.deflection_mm, float))
        self._append("tip_bend_deg", np.asarray(rows.tip_bend_deg, float))
        for name, v in rows.extra.items():
            self._append(name, np.asarray(v, float))
        for name, v in rows.flags.items():
            self._append(name, np.asarray(v, bool))
        for name, v in rows.labels.items():
            self._labels[name].extend(np.asarray(v).tolist())
        self.rows += len(points)
        if self.on_written is not None:
            self.on_written(self.rows)

    def write(self, file, metadata: str) -> None:
        """Write sweep.npz: every array added, then ``metadata``; the temporary files are removed.

        Parameters
        ----------
        file : binary file object
        metadata : str
            run.json's text.
        """
        with zipfile.ZipFile(file, "w", zipfile.ZIP_STORED, allowZip64=True) as npz:
            for key, (f, dtype, shape) in self._parts.items():
                f.close()
                header = {
                    "descr": np.lib.format.dtype_to_descr(dtype),
                    "fortran_order": False,
                    "shape": (self.rows, *shape),
                }
                with npz.open(key + ".npy", "w", force_zip64=True) as member, open(f.name, "rb") as part:
                    np.lib.format.write_array_header_2_0(member, header)
                    shutil.copyfileobj(part, member, 1 << 20)
                os.remove(f.name)
            for key, values in [*self._labels.items(), ("metadata", metadata)]:
                with npz.open(key + ".npy", "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, np.asarray(values, dtype=str), allow_pickle=False)


def parquet_missing() -> bool:
    """pyarrow is not installed (``--format parquet`` needs it).

    Returns
    -------
    bool
    """
    import importlib.util

    return importlib.util.find_spec("pyarrow") is None


class SweepParquet:
    """tip.parquet and profiles.parquet of a sweep, the columns of tip.csv and profiles.csv (a
    disk and a flag as integers, a label as text), one row group a chunk; ``add`` takes what
    ``SweepTables.add`` takes (``key`` as there). A context manager: leaving it closes the files' footers."""

    def __init__(
        self, tip_file, profiles_file, cable_names, extra_names=(), on_written=None, key: str = "pull_mm"
    ) -> None:
        import pyarrow.parquet as pq

        self._pq = pq
        self.rows, self.on_written = 0, on_written
        self._files = (tip_file, profiles_file)
        self._number_names = [key, *TIP_COLUMNS[1:], *extra_names]  # then the flags and labels, named by add's rows
        self._profiles_names = profiles_columns(cable_names, extra_names, key)
        self._writers: list = [None, None]

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        for w in self._writers:
            if w is not None:
                w.close()

    def _write(self, which: int, columns: dict) -> None:
        import pyarrow as pa

        table = pa.table(columns)
        if self._writers[which] is None:
            self._writers[which] = self._pq.ParquetWriter(self._files[which], table.schema)
        self._writers[which].write_table(table)

    def add(self, rows: SweepRows) -> None:
        """Write the rows of some pulls.

        Parameters
        ----------
        rows : tables.SweepRows
        """
        points = np.asarray(rows.points, float)
        tip = points[:, -1] + 0.0
        values = [rows.pulls_mm, *tip.T, rows.deflection_mm, rows.tip_bend_deg, *rows.extra.values()]
        columns = {name: np.asarray(v, float) + 0.0 for name, v in zip(self._number_names, values, strict=True)}
        columns |= {name: np.asarray(v, bool).astype(np.int64) for name, v in rows.flags.items()}
        columns |= {name: np.asarray(v).astype(str) for name, v in rows.labels.items()}
        self._write(0, columns)
        table = profiles_table(rows.pulls_mm, points, rows.holes, rows.normals, rows.extra)
        profiles = {name: table[:, i] for i, name in enumerate(self._profiles_names)}
        profiles["disk"] = table[:, 1].astype(np.int64)
        self._write(1, profiles)
        self.rows += len(points)
        if self.on_written is not None:
            self.on_written(self.rows)
