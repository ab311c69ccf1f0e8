"""CSV files of tether readings and of position estimates (``marsupial localize``).

Input columns (header required, any order): ``stamp,length,elevation,azimuth,qx,qy,qz,qw`` and
optionally ``tension`` (an empty tension field means "not measured"). ``stamp`` is kept as text
(copied to the output); every other field must parse as a float. Units: s, m, rad, rad,
quaternion (x, y, z, w), N. Output columns: ``stamp,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,
cov_zz,status`` (m, m^2, status words, ``ok`` when fine).
"""

from __future__ import annotations

import csv
import io
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tether_localizer.estimate import Estimate
from tether_localizer.status import status_word

log = logging.getLogger(__name__)

REQUIRED_COLUMNS: tuple[str, ...] = ("stamp", "length", "elevation", "azimuth", "qx", "qy", "qz", "qw")
OPTIONAL_COLUMNS: tuple[str, ...] = ("tension",)
OUTPUT_COLUMNS: tuple[str, ...] = ("stamp", "x", "y", "z", "cov_xx", "cov_xy", "cov_xz",
                                   "cov_yy", "cov_yz", "cov_zz", "status")


class CsvFormatError(ValueError):
    """A malformed readings file; ``line`` is 1-based (the header is line 1), ``column`` the
    column name (or None when the whole line is wrong)."""

    def __init__(self, path: str, line: int, column: str | None, message: str):
        self.path, self.line, self.column = path, line, column
        where = f"{path}: line {line}" + (f", column '{column}'" if column else "")
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True)
class ReadingsTable:
    """Readings parsed from a CSV file (arrays (N,), ``quat`` (N, 4), ``tension`` None when the
    file has no tension column). ``stamp`` keeps the original text of each stamp."""

    stamp: list[str]
    length: np.ndarray
    elevation: np.ndarray
    azimuth: np.ndarray
    quat: np.ndarray
    tension: np.ndarray | None


def read_readings(path: str | Path) -> ReadingsTable:
    """Parse a readings CSV.

    Raises:
        CsvFormatError: missing/duplicate header columns, a row with the wrong number of fields,
            an empty required field or a field that is not a number (naming line and column).
        OSError: the file cannot be read.
    """
    name = str(path)
    data = Path(path).read_bytes()
    try:
        text = data.decode("utf-8-sig")  # a leading BOM (as spreadsheets write) is not a column
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        byte_col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise CsvFormatError(name, line, None,
                             f"not UTF-8 text: byte 0x{data[exc.start]:02x} at character {byte_col}") from None
    with io.StringIO(text, newline="") as fh:
        reader = csv.reader(fh)
        header = None
        for row in reader:
            if row and any(f.strip() for f in row):
                header = [f.strip() for f in row]
                break
        if header is None:
            raise CsvFormatError(name, max(reader.line_num, 1), None,
                                 "empty file: expected a header with columns " + ",".join(REQUIRED_COLUMNS))
        header_line = reader.line_num
        dup = sorted({h for h in header if header.count(h) > 1})
        if dup:
            raise CsvFormatError(name, header_line, dup[0], "duplicate column in header")
        missing = [c for c in REQUIRED_COLUMNS if c not in header]
        if missing:
            raise CsvFormatError(name, header_line, missing[0],
                                 f"missing required column (header is {','.join(header)})")
        extra = [h for h in header if h not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
        if extra:
            log.warning("%s: ignoring unknown columns %s", name, ",".join(extra))
        has_tension = "tension" in header
        used = list(REQUIRED_COLUMNS) + (["tension"] if has_tension else [])
        index = {c: header.index(c) for c in used}
        nfields = len(header)
        stamps: list[str] = []
        values: list[list[float]] = []
        for row in reader:
            line = reader.line_num
            if not row or not any(f.strip() for f in row):
                continue
            if len(row) != nfields:
                raise CsvFormatError(name, line, None,
                                     f"expected {nfields} fields like the header, found {len(row)}")
            vals = []
            for col in used:
                text = row[index[col]].strip()
                if text == "":
                    if col == "tension":
                        vals.append(math.nan)
                        continue
                    raise CsvFormatError(name, line, col, "empty field")
                try:
                    vals.append(float(text))
                except ValueError:
                    raise CsvFormatError(name, line, col, f"not a number: {text!r}") from None
            stamps.append(row[index["stamp"]].strip())
            values.append(vals)
    arr = np.array(values, dtype=float).reshape(len(values), len(used))
    return ReadingsTable(stamp=stamps, length=arr[:, 1], elevation=arr[:, 2], azimuth=arr[:, 3],
                         quat=np.ascontiguousarray(arr[:, 4:8]),
                         tension=arr[:, 8].copy() if has_tension else None)


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.12g}"


def write_estimates(path: str | Path, stamps: list[str], est: Estimate) -> None:
    """Write estimates (array form, N readings) as CSV with :data:`OUTPUT_COLUMNS`."""
    pos = np.asarray(est.position).reshape(-1, 3)
    cov = np.asarray(est.covariance).reshape(-1, 3, 3)
    codes = np.asarray(est.status).reshape(-1)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(OUTPUT_COLUMNS)
        for i, stamp in enumerate(stamps):
            p, c = pos[i], cov[i]
            w.writerow([stamp, _fmt(p[0]), _fmt(p[1]), _fmt(p[2]), _fmt(c[0, 0]), _fmt(c[0, 1]),
                        _fmt(c[0, 2]), _fmt(c[1, 1]), _fmt(c[1, 2]), _fmt(c[2, 2]),
                        status_word(int(codes[i]))])


def write_readings(path: str | Path, stamps, length, elevation, azimuth, quat, tension=None) -> None:
    """Write readings in the input format (used to make example files and tests)."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(REQUIRED_COLUMNS + (OPTIONAL_COLUMNS if tension is not None else ()))
        for i, stamp in enumerate(stamps):
            row = [stamp, repr(float(length[i])), repr(float(elevation[i])), repr(float(azimuth[i]))]
            row += [repr(float(v)) for v in quat[i]]
            if tension is not None:
                t = float(tension[i])
                row.append("" if math.isnan(t) else repr(t))
            w.writerow(row)
