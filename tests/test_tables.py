"""CSV tables in bulk (issue 15): the chunked formatting writes exactly what formatting each
cell on its own writes, and a sweep written by a worker process is the same bytes."""

import numpy as np
import pytest

from cablebot.output import SweepTables, csv_text
from cablebot.output.tables import _format


def one_by_one(columns, rows, integer_column=None):
    """The reference: every cell formatted on its own (12 significant digits, zero as 0)."""
    lines = [",".join(columns)]
    for row in rows:
        cells = [_format(v) for v in row]
        if integer_column is not None:
            cells[integer_column] = str(int(row[integer_column]))
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def test_bulk_formatting_is_cell_by_cell_formatting():
    rng = np.random.default_rng(5)
    values = rng.standard_normal((3000, 6)) * 10.0 ** rng.integers(-20, 20, (3000, 6))
    values[:, 0] = np.arange(3000)
    values.flat[::7] = 0.0
    values.flat[1::11] = -0.0
    values.flat[2::13] = np.round(values.flat[2::13], 3)
    values[5] = [5, 1e-5, 123456789012.5, 1e12, -9.99999999999995e-5, 1 / 3]
    columns = [f"c{i}" for i in range(6)]
    assert csv_text(columns, values, 0) == one_by_one(columns, values.tolist(), 0)
    cells = csv_text(columns, values).replace("\n", ",").split(",")
    assert "-0" not in cells and "0" in cells


def sweep_text(folder, parallel, pulls, points, holes, normals, fail_after=None):
    seen = []
    with open(folder / "tip.csv", "w") as tip, open(folder / "profiles.csv", "w") as profiles, \
            SweepTables(tip, profiles, ["cable"], [], ["physical"], parallel=parallel, on_written=seen.append) as t:
        for first in range(0, len(pulls), 700):
            part = slice(first, first + 700)
            t.add(pulls[part], points[part], {"cable": holes[part]}, normals[part], np.zeros(len(pulls[part])),
                  np.ones(len(pulls[part])), flags={"physical": np.ones(len(pulls[part]), bool)})
            if fail_after is not None and first >= fail_after:
                raise KeyboardInterrupt
    return (folder / "tip.csv").read_text(), (folder / "profiles.csv").read_text(), seen


def test_a_worker_process_writes_the_same_bytes_and_stops_on_interrupt(tmp_path):
    rng = np.random.default_rng(1)
    n = 5000
    pulls, points, holes, normals = (np.linspace(0, 20, n), rng.uniform(-180, 180, (n, 10, 3)),
                                     rng.uniform(-180, 180, (n, 10, 3)), rng.uniform(-1, 1, (n, 10, 3)))
    alone = sweep_text(tmp_path, False, pulls, points, holes, normals)
    pooled = sweep_text(tmp_path, True, pulls, points, holes, normals)
    assert pooled[:2] == alone[:2]
    assert pooled[2][-1] == alone[2][-1] == n and pooled[2] == sorted(pooled[2])
    with pytest.raises(KeyboardInterrupt):
        sweep_text(tmp_path, True, pulls, points, holes, normals, fail_after=1400)
    assert not children()  # the writing process was stopped, not left behind


def children():
    import os
    pid = os.getpid()
    return [p for p in os.listdir("/proc") if p.isdigit() and _parent(p) == pid]


def _parent(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[1])
    except OSError:
        return None
