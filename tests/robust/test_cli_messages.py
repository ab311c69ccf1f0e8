"""CLI inputs from the issue that gave tracebacks: each is now one message and an exit status."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from marsupial.cli import main


def test_domain_id_range_is_stated_and_checked(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["mission", "run", "short_hover", "--domain-id", "150"])
    assert info.value.code == 2
    assert "--domain-id: must be in 1..101" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["mission", "run", "--help"])
    assert "1..101" in capsys.readouterr().out


@pytest.mark.parametrize("out", ["/dev/null/x", "/proc/nope/x"])
def test_unusable_out_is_a_message(capsys, out) -> None:
    assert main(["mission", "run", "short_hover", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("marsupial mission run: cannot create the output folder") and "Traceback" not in err


def test_out_that_is_a_file(tmp_path: Path, capsys) -> None:
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["mission", "run", "short_hover", "--out", str(f)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_evaluate_on_a_bad_path(tmp_path: Path, capsys) -> None:
    assert main(["mission", "evaluate", str(tmp_path / "nope")]) == 2
    assert "is not a recording" in capsys.readouterr().err
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag.mcap").write_bytes(b"not an mcap file")
    assert main(["mission", "evaluate", str(bag)]) == 1
    assert "cannot evaluate" in capsys.readouterr().err


def test_validate_says_every_problem_in_one_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"name: x\nworld: studio\nduration: 5\nseed: 18446744073709551616\n"
                    b"uav:\n  targets:\n    - {t: 0, position: [0.5, 0.0, 1.0]}\n")
    assert main(["mission", "validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("invalid: ") and "seed: expected a number <= 4294967295" in err and "\n" not in err


@pytest.mark.parametrize("flag, value, message", [
    ("--sigma-elevation", "1e200", "--sigma-elevation: expected a finite number in [1e-09, 6.28319] rad"),
    ("--uav-weight", "0", "--uav-weight: expected a finite number in (0, 100000] N"),
    ("--gravity", "nan", "--gravity: expected a finite number"),
    ("--tether-density", "inf", "--tether-density: expected a finite number"),
])
def test_localize_parameters(tmp_path: Path, capsys, flag, value, message) -> None:
    src = tmp_path / "in.csv"
    src.write_text("stamp,length,elevation,azimuth,qx,qy,qz,qw\n1,2,0.6,0.1,0,0.1,0,0.995\n")
    assert main(["localize", str(src), "-o", str(tmp_path / "o.csv"), flag, value]) == 2
    assert message in capsys.readouterr().err


def test_localize_stamp_is_copied_verbatim(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    src.write_text("stamp,length,elevation,azimuth,qx,qy,qz,qw\n"
                   "2026-12-18T01:00:00Z,2,0.6,0.1,0,0.1,0,0.995\nframe 7,2,0.6,0.1,0,0.1,0,0.995\n")
    assert main(["localize", str(src), "-o", str(tmp_path / "o.csv")]) == 0
    rows = (tmp_path / "o.csv").read_text().splitlines()
    assert rows[1].startswith("2026-12-18T01:00:00Z,") and rows[2].startswith("frame 7,")


def test_localize_big_field_and_wide_header(tmp_path: Path, capsys) -> None:
    src = tmp_path / "in.csv"
    src.write_text("stamp,length,elevation,azimuth,qx,qy,qz,qw\n" + "1," + "9" * 200_000 + ",0.6,0.1,0,0.1,0,0.995\n")
    assert main(["localize", str(src), "-o", str(tmp_path / "o.csv")]) == 1
    assert "a field longer than 131072 characters" in capsys.readouterr().err
    # 40k columns: the duplicate check is linear (was 14.7 s)
    cols = ["stamp", "length", "elevation", "azimuth", "qx", "qy", "qz", "qw"] + [f"c{i}" for i in range(40_000)]
    src.write_text(",".join(cols + ["c7"]) + "\n")
    import time

    t0 = time.perf_counter()
    assert main(["localize", str(src), "-o", str(tmp_path / "o.csv")]) == 1
    assert time.perf_counter() - t0 < 2.0
    assert "column 'c7': duplicate column in header" in capsys.readouterr().err


def test_localize_streams_a_file_in_chunks(tmp_path: Path, monkeypatch) -> None:
    """Chunks of a few rows give the same output as one piece."""
    import tether_localizer.csv_io as cio

    src = tmp_path / "in.csv"
    rows = [f"{i},{1 + 0.01 * i},0.6,0.1,0,0.1,0,0.995,{'' if i % 3 else 0.5}" for i in range(50)]
    src.write_text("stamp,length,elevation,azimuth,qx,qy,qz,qw,tension\n" + "\n".join(rows) + "\n")
    assert main(["localize", str(src), "-o", str(tmp_path / "one.csv")]) == 0
    monkeypatch.setattr(cio, "CHUNK_ROWS", 7)
    monkeypatch.setattr(cio.iter_readings, "__defaults__", (7,))
    assert main(["localize", str(src), "-o", str(tmp_path / "many.csv")]) == 0
    assert (tmp_path / "one.csv").read_text() == (tmp_path / "many.csv").read_text()
    assert len(list(cio.iter_readings(src, chunk_rows=7))) == 8


def test_mission_run_help_in_a_process() -> None:
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "run", "x", "--domain-id", "0"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
