"""CSV files of tether readings and of position estimates (``marsupial localize``).

Input columns (header required, any order): ``stamp,length,elevation,azimuth,qx,qy,qz,qw`` and
optionally ``tension`` (an empty tension field means "not measured"). ``stamp`` is kept as text,
verbatim (copied to the output, never parsed); every other field must parse as a float. Files are
read in chunks (:func:`iter_readings`), so memory stays flat however long the file is. Units: s, m, rad, rad,
quaternion (x, y, z, w), N. Output columns: ``stamp,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,
cov_zz,status`` (m, m^2, status words, ``ok`` when fine).
"""

from __future__ import annotations

import csv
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


#: rows parsed and localized at a time by :func:`iter_readings` (memory stays flat in the file size)
CHUNK_ROWS = 8_192
#: a field longer than this is an error (the csv module's own limit, 128 KiB, said as a message)
MAX_FIELD_CHARS = 131_072
#: a line longer than this [bytes] is an error before it is held in memory
MAX_LINE_BYTES = 16 * MAX_FIELD_CHARS


class _Lines:
    """The file's lines decoded one by one (strict UTF-8, a leading BOM dropped), bounded in
    length, for :mod:`csv`; ``line`` is the 1-based number of the last line read."""

    def __init__(self, fh, name: str) -> None:
        self.fh, self.name, self.line = fh, name, 0

    def __iter__(self):
        return self

    def __next__(self) -> str:
        raw = self.fh.readline(MAX_LINE_BYTES + 1)
        if not raw:
            raise StopIteration
        self.line += 1
        if len(raw) > MAX_LINE_BYTES and not raw.endswith(b"\n"):
            raise CsvFormatError(self.name, self.line, None,
                                 f"line longer than {MAX_LINE_BYTES} bytes")
        if self.line == 1 and raw.startswith(b"\xef\xbb\xbf"):
            raw = raw[3:]   # a leading BOM (as spreadsheets write) is not a column
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise CsvFormatError(self.name, self.line, None,
                                 f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at character "
                                 f"{exc.start + 1}") from None


def _header(reader, lines: _Lines, name: str) -> tuple[list[str], int]:
    for row in reader:
        if row and any(f.strip() for f in row):
            header = [f.strip() for f in row]
            line = lines.line
            seen: set[str] = set()
            for h in header:          # linear: a 40k-column header is checked at once
                if h in seen:
                    raise CsvFormatError(name, line, h, "duplicate column in header")
                seen.add(h)
            return header, line
    raise CsvFormatError(name, max(lines.line, 1), None,
                         "empty file: expected a header with columns " + ",".join(REQUIRED_COLUMNS))


def iter_readings(path: str | Path, chunk_rows: int = CHUNK_ROWS):
    """Parse a readings CSV in chunks of at most ``chunk_rows`` rows (each a
    :class:`ReadingsTable`), reading the file as it goes: memory is flat in the file size.
    ``stamp`` is kept verbatim (text, not parsed).

    Raises:
        CsvFormatError: missing/duplicate header columns, a row with the wrong number of fields,
            an empty required field, a field that is not a number or longer than
            :data:`MAX_FIELD_CHARS`, not UTF-8 (naming line and column), raised when the chunk
            holding the line is read.
        OSError: the file cannot be read.
    """
    name = str(path)
    with open(path, "rb") as fh:
        lines = _Lines(fh, name)
        reader = csv.reader(lines)
        try:
            header, header_line = _header(reader, lines, name)
            missing = [c for c in REQUIRED_COLUMNS if c not in header]
            if missing:
                shown = ",".join(header) if len(header) <= 20 else ",".join(header[:20]) + ",..."
                raise CsvFormatError(name, header_line, missing[0],
                                     f"missing required column (header is {shown})")
            known = set(REQUIRED_COLUMNS + OPTIONAL_COLUMNS)
            extra = [h for h in header if h not in known]
            if extra:
                log.warning("%s: ignoring unknown columns %s", name, ",".join(extra[:20]))
            has_tension = "tension" in header
            numeric = list(REQUIRED_COLUMNS[1:]) + (["tension"] if has_tension else [])
            index = {c: header.index(c) for c in ("stamp", *numeric)}
            nfields = len(header)
            stamps: list[str] = []
            values: list[list[float]] = []
            chunks = 0
            for row in reader:
                line = lines.line
                if not row or not any(f.strip() for f in row):
                    continue
                if len(row) != nfields:
                    raise CsvFormatError(name, line, None,
                                         f"expected {nfields} fields like the header, found {len(row)}")
                vals = []
                for col in numeric:
                    text = row[index[col]].strip()
                    if text == "":
                        if col == "tension":
                            vals.append(math.nan)
                            continue
                        raise CsvFormatError(name, line, col, "empty field")
                    try:
                        vals.append(float(text))
                    except ValueError:
                        shown = text if len(text) <= 40 else text[:40] + "..."
                        raise CsvFormatError(name, line, col, f"not a number: {shown!r}") from None
                stamps.append(row[index["stamp"]])
                values.append(vals)
                if len(values) >= chunk_rows:
                    yield _table(stamps, values, has_tension)
                    chunks += 1
                    stamps, values = [], []
        except csv.Error as exc:
            msg = str(exc)
            if "field larger than field limit" in msg:
                msg = f"a field longer than {MAX_FIELD_CHARS} characters"
            raise CsvFormatError(name, max(lines.line, 1), None, msg) from None
    if values or not chunks:
        yield _table(stamps, values, has_tension)


def _table(stamps: list[str], values: list[list[float]], has_tension: bool) -> ReadingsTable:
    n_cols = len(REQUIRED_COLUMNS) - 1 + (1 if has_tension else 0)
    arr = np.array(values, dtype=float).reshape(len(values), n_cols)
    return ReadingsTable(stamp=stamps, length=arr[:, 0], elevation=arr[:, 1], azimuth=arr[:, 2],
                         quat=np.ascontiguousarray(arr[:, 3:7]),
                         tension=arr[:, 7].copy() if has_tension else None)


def read_readings(path: str | Path) -> ReadingsTable:
    """Parse a whole readings CSV into one table (see :func:`iter_readings`, which streams)."""
    chunks = list(iter_readings(path))
    if len(chunks) == 1:
        return chunks[0]
    tension = None if chunks[0].tension is None else np.concatenate([c.tension for c in chunks])
    return ReadingsTable(stamp=[s for c in chunks for s in c.stamp],
                         length=np.concatenate([c.length for c in chunks]),
                         elevation=np.concatenate([c.elevation for c in chunks]),
                         azimuth=np.concatenate([c.azimuth for c in chunks]),
                         quat=np.concatenate([c.quat for c in chunks]), tension=tension)


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.12g}"


def write_estimates(path: str | Path, stamps: list[str], est: Estimate) -> None:
    """Write estimates (array form, N readings) as CSV with :data:`OUTPUT_COLUMNS`."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(OUTPUT_COLUMNS)
        write_estimate_rows(w, stamps, est)


def write_estimate_rows(writer, stamps: list[str], est: Estimate) -> None:
    """Append the rows of one chunk of estimates to a :func:`csv.writer` (no header)."""
    pos = np.asarray(est.position).reshape(-1, 3)
    cov = np.asarray(est.covariance).reshape(-1, 3, 3)
    codes = np.asarray(est.status).reshape(-1)
    for i, stamp in enumerate(stamps):
        p, c = pos[i], cov[i]
        writer.writerow([stamp, _fmt(p[0]), _fmt(p[1]), _fmt(p[2]), _fmt(c[0, 0]), _fmt(c[0, 1]),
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
