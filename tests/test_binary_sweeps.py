"""sweep --format npz and parquet: the same numbers as the CSV files (to 1e-12 relative: the CSV
has 14 significant digits), a million pulls in bounded memory, and a clear exit without pyarrow."""

import json
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot.cli import app

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
TWO = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12}\n"
    "cables:\n  - {name: left, start_hole: 0, phi: 0}\n  - {name: right, start_hole: 2, phi: 30}\n"
)
PULLS = ["--start", "0", "--stop", "20", "--num", "2001"]
FEW = ["--start", "0", "--stop", "10", "--num", "21"]  # several cables: solved one step at a time


def run(work, *args):
    r = CliRunner().invoke(app, [str(a) for a in args], catch_exceptions=False)
    return r.exit_code, r.output


def csv_table(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def same(a, b):
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), rtol=1e-12, atol=0)


@pytest.mark.parametrize("text,cable,pulls", [(MIXED, None, PULLS), (TWO, "left", FEW)])
def test_npz_and_parquet_hold_the_csv_numbers(tmp_path, monkeypatch, text, cable, pulls):
    import pyarrow.parquet as pq

    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.yaml").write_text(text)
    chosen = ["--cable", cable] if cable else []
    for fmt in ("csv", "npz", "parquet"):
        code, out = run(tmp_path, "sweep", "r.yaml", *pulls, *chosen, "--format", fmt, "-o", fmt)
        assert code == 0, out
    tip_names, tip = csv_table(tmp_path / "csv" / "tip.csv")
    names, profiles = csv_table(tmp_path / "csv" / "profiles.csv")
    assert sorted(p.name for p in (tmp_path / "npz").iterdir()) == ["run.json", "sweep.npz"]

    z = np.load(tmp_path / "npz" / "sweep.npz")
    n1 = 10
    rows = profiles.reshape(len(tip), n1, -1)
    same(z["pull_mm"], tip[:, 0])
    same(z["tip_mm"], tip[:, 1:4])
    same(z["deflection_mm"], tip[:, 4])
    same(z["tip_bend_deg"], tip[:, 5])
    assert z["physical"].dtype == bool and np.array_equal(z["physical"], tip[:, 6] == 1)
    same(z["points_mm"], rows[:, :, 2:5])
    same(z["normals"], rows[:, :, -3:])
    cables = [c[: -len("_x_mm")] for c in names if c.endswith("_x_mm") and c != "x_mm"]
    assert sorted(k for k in z.files if k.startswith("holes_mm/")) == sorted(f"holes_mm/{c}" for c in cables)
    for i, c in enumerate(cables):
        same(z[f"holes_mm/{c}"], rows[:, :, 5 + 3 * i : 8 + 3 * i])
    metadata = json.loads(str(z["metadata"]))
    assert metadata["command"] == "sweep" and metadata["options"]["fmt"] == "npz"

    for name, (header, table) in (("tip", (tip_names, tip)), ("profiles", (names, profiles))):
        frame = pq.read_table(tmp_path / "parquet" / f"{name}.parquet")
        assert frame.column_names == header
        for i, column in enumerate(header):
            values = frame.column(column).to_numpy()
            if column in ("disk", "physical"):
                assert values.dtype == np.int64 and np.array_equal(values, table[:, i])
            else:
                same(values, table[:, i])


def test_parquet_without_pyarrow_is_one_line_naming_the_extra(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.yaml").write_text(MIXED)
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if not installed: find_spec gives None
    code, out = run(tmp_path, "sweep", "r.yaml", *PULLS, "--format", "parquet", "-o", "p")
    assert code == 2
    assert out.strip().splitlines() == [
        "error: option --format: --format parquet needs pyarrow, which is not installed: "
        "pip install 'cablebot[parquet]'"
    ]
    assert not (tmp_path / "p").exists()


def test_shapes_to_dataframe_holds_to_numpys_arrays_by_rows(tmp_path):
    import cablebot

    (tmp_path / "two.yaml").write_text(TWO)
    shapes = cablebot.load(tmp_path / "two.yaml").sweep({"left": np.linspace(0, 10, 7), "right": 0.0})
    arrays, frame = shapes.to_numpy(), shapes.to_dataframe()
    assert list(frame.columns[:5]) == ["shape", "disk", "x_mm", "y_mm", "z_mm"]
    assert list(frame["shape"]) == [k for k in range(7) for _ in range(10)]
    assert list(frame["disk"]) == list(range(10)) * 7
    np.testing.assert_array_equal(frame[["x_mm", "y_mm", "z_mm"]].to_numpy(), arrays["points_mm"].reshape(-1, 3))
    np.testing.assert_array_equal(
        frame[["normal_x", "normal_y", "normal_z"]].to_numpy(), arrays["normals"].reshape(-1, 3)
    )
    for name in ("left", "right"):
        columns = [f"{name}_{axis}_mm" for axis in "xyz"]
        np.testing.assert_array_equal(frame[columns].to_numpy(), arrays[f"holes_mm/{name}"].reshape(-1, 3))


@pytest.mark.slow
def test_a_million_pull_npz_sweep_stays_within_1_gib(tmp_path):
    (tmp_path / "r.yaml").write_text(MIXED)
    cablebot = [sys.executable, "-m", "cablebot", "sweep", "r.yaml", "--start", "0", "--stop", "20"]
    command = [*cablebot, "--num", "1000001", "--format", "npz", "-o", "big"]
    peak = subprocess.run(  # a parent of its own: RUSAGE_CHILDREN is then the sweep's alone
        [
            sys.executable,
            "-c",
            "import resource, subprocess, sys\n"
            "subprocess.run(sys.argv[1:], check=True, capture_output=True)\n"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)",
            *command,
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
    )
    assert int(peak.stdout) * 1024 < 2**30, peak.stdout
    z = np.load(tmp_path / "big" / "sweep.npz")
    pulls = z["pull_mm"]
    assert pulls.shape == (1_000_001,) and pulls[0] == 0 and pulls[-1] == 20
    assert z["tip_mm"].shape == (1_000_001, 3) and np.all(np.isfinite(z["tip_mm"]))
    assert sorted(p.name for p in (tmp_path / "big").iterdir()) == ["run.json", "sweep.npz"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big", "r.yaml"]
