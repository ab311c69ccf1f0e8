"""``marsupial localize`` CSV round trip, malformed files, and ``marsupial bench localizer``."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from marsupial.cli import main
from tether_localizer import estimate
from tether_localizer.csv_io import OUTPUT_COLUMNS, read_readings, write_readings
from tether_localizer.synthetic import readings_from_geometry

HEADER = "stamp,length,elevation,azimuth,qx,qy,qz,qw"


@pytest.fixture()
def good_csv(tmp_path):
    r = readings_from_geometry(np.array([1.0, 1.8, 2.4]), np.array([0.5, 1.2, 2.0]),
                               np.array([0.0, 0.3, -2.0]), np.array([0.5, 0.8, 2.0]))
    tension = r.tension.copy()
    tension[1] = np.nan  # not measured for this reading
    path = tmp_path / "in.csv"
    write_readings(path, ["0.0", "0.1", "0.2"], r.length, r.elevation, r.azimuth, r.quat, tension)
    return path, r


def _read_out(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == OUTPUT_COLUMNS
    return rows[1:]


@pytest.mark.parametrize("method", ["straight", "paper", "catenary"])
def test_localize_good_file(tmp_path, good_csv, method, capsys):
    path, r = good_csv
    out = tmp_path / "out.csv"
    assert main(["localize", "--method", method, str(path), "-o", str(out)]) == 0
    rows = _read_out(out)
    assert [row[0] for row in rows] == ["0.0", "0.1", "0.2"]
    pos = np.array([[float(v) for v in row[1:4]] for row in rows])
    table = read_readings(path)
    est = estimate(method, table.length, table.elevation, table.azimuth, table.quat,
                   tension=table.tension)
    np.testing.assert_allclose(pos, est.position, rtol=1e-10)
    cov = np.array([[float(v) for v in row[4:10]] for row in rows])
    np.testing.assert_allclose(cov[:, 0], est.covariance[:, 0, 0], rtol=1e-10)
    if method == "catenary":
        np.testing.assert_allclose(pos, r.position, atol=1e-9)
    if method == "paper":
        # general-catenary readings whose tether leaves the reel upward: the published model's arc
        # (Eq. 18) is not the length paid out, so the estimates carry the warning
        assert [row[10] for row in rows] == list(est.status_words())
        assert {row[10] for row in rows} <= {"ok", "model_mismatch"}
    else:
        assert all(row[10] == "ok" for row in rows)
    assert "3 readings" in capsys.readouterr().err


def test_localize_without_tension_column_and_with_flags(tmp_path):
    path = tmp_path / "in.csv"
    path.write_text(HEADER + "\n1,2.0,0.5,0.3,0,0,0,1\n2,-1,0.5,0.3,0,0.2,0,0.98\n\n")
    out = tmp_path / "out.csv"
    assert main(["localize", str(path), "-o", str(out), "--uav-weight", "5.5",
                 "--tether-density", "0.01"]) == 0
    rows = _read_out(out)
    assert rows[0][10] == "fallback_straight+slack_tether"
    assert rows[1][10] == "negative_length" and rows[1][1] == "nan"


@pytest.mark.parametrize("content, line, column", [
    (HEADER + "\n1,2.0,0.5,0.3,0,0,0,1\n2,2.0,abc,0.3,0,0,0,1\n", 3, "elevation"),
    (HEADER + ",tension\n1,2.0,0.5,0.3,0,0,0,1,oops\n", 2, "tension"),
    (HEADER + "\n1,2.0,0.5,0.3,0,0,0\n", 2, None),
    (HEADER + "\n1,2.0,,0.3,0,0,0,1\n", 2, "elevation"),
    ("stamp,length,elevation,azimuth,qx,qy,qz\n1,2,3,4,5,6,7\n", 1, "qw"),
    ("", 1, None),
])
def test_localize_malformed_file_names_line_and_column(tmp_path, content, line, column, capsys):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    out = tmp_path / "out.csv"
    assert main(["localize", str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"line {line}" in err
    if column:
        assert f"column '{column}'" in err
    assert not out.exists()


def test_localize_reads_a_spreadsheet_bom_and_names_the_line_of_non_utf8(tmp_path, capsys):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + (HEADER + "\n1,2.0,0.5,0.3,0,0,0,1\n").encode())
    out = tmp_path / "out.csv"
    assert main(["localize", str(bom), "-o", str(out)]) == 0
    assert len(_read_out(out)) == 1
    latin = tmp_path / "latin.csv"
    latin.write_bytes((HEADER + "\n1,2.0,0.5,0.3,0,0,0,1\n2,2.0,0.5,0.3,0,0,0,1\xff\n").encode("latin-1"))
    assert main(["localize", str(latin), "-o", str(tmp_path / "o2.csv")]) == 1
    err = capsys.readouterr().err
    assert "line 3" in err and "not UTF-8" in err


def test_localize_exit_code_in_a_process(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text(HEADER + "\n1,2.0,0.5,x,0,0,0,1\n")
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "localize", str(path), "-o",
                           str(tmp_path / "o.csv")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert "line 2, column 'azimuth'" in proc.stderr
    missing = subprocess.run([sys.executable, "-m", "marsupial.cli", "localize",
                              str(tmp_path / "nope.csv"), "-o", str(tmp_path / "o.csv")],
                             capture_output=True, text=True, timeout=60)
    assert missing.returncode == 1 and "cannot read" in missing.stderr


def test_bench_json_shape():
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "bench", "localizer", "--json",
                           "--batch", "2000", "--repeat", "1", "--single-calls", "200"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(proc.stdout)
    assert set(res) == {"straight", "paper", "catenary"}
    for v in res.values():
        assert set(v) == {"batch_per_s", "single_us"}
        assert v["batch_per_s"] > 0 and v["single_us"] > 0


def test_demo_runs_and_catenary_beats_straight(capsys):
    from tether_localizer.demo import demo_rows, run_demo

    assert run_demo(n=300, seed=1) == 0
    out = capsys.readouterr().out
    for name in ("straight", "paper", "catenary"):
        assert name in out
    rows = {r["name"]: r for r in demo_rows(n=2000, seed=0)}
    assert rows["catenary"]["mean"] < rows["straight"]["mean"]
    assert rows["catenary+reel tension"]["mean"] < rows["straight"]["mean"]
    assert rows["catenary"]["valid"] == 2000


def test_localize_floor_z(tmp_path, capsys):
    """--floor-z: a tether lying on the floor is localized exactly; a floor above the reel is a
    clear error."""
    r = readings_from_geometry(np.array([2.5, 1.5]), np.array([0.4, 1.0]), np.array([0.2, -1.0]),
                               np.array([0.05, 0.8]), floor_z=0.0)
    assert r.grounded[0] and not r.grounded[1]
    path = tmp_path / "in.csv"
    write_readings(path, ["0", "1"], r.length, r.elevation, r.azimuth, r.quat, r.tension)
    out = tmp_path / "out.csv"
    assert main(["localize", str(path), "-o", str(out), "--floor-z", "0"]) == 0
    rows = _read_out(out)
    pos = np.array([[float(v) for v in row[1:4]] for row in rows])
    np.testing.assert_allclose(pos, r.position, atol=1e-9)
    assert "grounded" in rows[0][10] and "grounded" not in rows[1][10]
    assert main(["localize", str(path), "-o", str(out), "--floor-z", "0.3"]) == 2
    assert "--floor-z must be <= 0" in capsys.readouterr().err
