"""Reading ECP Executive data exports: the header, its units, the rows (streamed), the time base.

The public entry point is :func:`ndclab.rig.run.read_ecp_export`; this module does the work and
returns the fields of a :class:`~ndclab.rig.run.Run`.

What the ECP manual says about exported data (instructor's supplement, ch. 6i; the OCR text of
the course's manual seed was searched for "Export", "Raw Data", "Sample Period", "Encoder",
"Control Effort", "Commanded Position"):

- it never describes the export file: "Export", "Raw Data" and "Sample Period" do not occur;
- positions are in the Executive's User Units (Setup menu): Counts, used throughout ch. 6,
  "Other options are Degrees or Radians", with "1 revolution = 2 pi radians = 360 degrees =
  16,000 encoder counts";
- data are acquired every N servo cycles: "Setup to acquire Encoder 1, Commanded Position, and
  Control Effort every 1 servo cycle" (§6.8i);
- its plots label the axes "Time (seconds)", "Cmd Position (counts)", "Enc 1 Position (counts)"
  and, in degrees, "Enc 1 Position (deg)".

Assumed from public exports of the same Executive (ECP Model 210 lab data): one line of column
names separated by two or more spaces (`` Sample   Time     Commanded Pos   Encoder 1 Pos
Control Effort``), a blank line, the rows inside MATLAB brackets (``[    0    0.000 ... 0.0000;``
... ``0.0000]``), no units in the header, the time in seconds printed with 3 decimals, i.e.
rounded to 1 ms. Also assumed: lines before the column names (a title, settings) may occur and
are kept in ``meta["preamble"]``; a name's unit, when present, follows it in brackets or
parentheses; a time without a unit is in seconds, positions counts, efforts volts.

Rounded times: the Executive samples every N servo cycles of Ts = 0.884 ms, so the data period
is N x 0.884 ms, and times printed to 1 ms repeat (N = 1) or alternate (N = 10: 9, 8, 9 ms
steps). When the printed times are not evenly spaced, the period is recovered as the one
multiple of the servo period that fits every printed time to within its resolution, and the
times are rebuilt as t0 + k x N x Ts (k from the Sample column, else the row).
"""

from __future__ import annotations

import difflib
import itertools
import math
import os
import re
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ndclab.rig.signals import SIGNAL_ALIASES
from ndclab.rig.units import COUNTS_PER_REV

__all__ = ["SERVO_TS", "parse_numbers", "read"]

#: The rig's (and the Model 205's) servo period, s: ``ndclab.rig.Rig().Ts``.
SERVO_TS = 0.000884

_ECP_COLUMNS = (
    ("sample", r"sample(?:\s*(?:no\.?|number|#))?"),
    ("time", r"time"),
    ("reference", r"(?:commanded|command|cmd\.?)(?:\s*(?:position|pos\.?))?|reference"),
    ("enc", r"(?:encoder|enc\.?)\s*#?\s*(?P<encno>[123])(?:\s*(?:position|pos\.?))?"),
    ("control", r"control\s*effort|control|effort"),
    ("disturbance", r"disturbance(?:\s*(?:effort|voltage|input))?"),
)
_ECP_TOKEN = re.compile("|".join(rf"\b(?P<{k}>{p})(?![\w])" for k, p in _ECP_COLUMNS))
_UNIT = re.compile(r"\[([^\]]*)\]|\(([^)]*)\)")
_COMMENT_CHARS = (";", "%", "#", "//")
#: in data lines: MATLAB brackets, commas, DOS end-of-file and NUL padding are blanks, and
#: every comment character becomes ";" (numpy's loadtxt parses one comment character in C)
_NOT_DATA = str.maketrans({c: " " for c in "[],\x1a\x00"} | {c: ";" for c in "%#/"})
_BLOCK_LINES = 16384
_EOL = "\r\n"

#: spellings a misnamed column is compared with (a close match is refused, not ignored)
_CANONICAL = (
    "sample", "time", "commanded position", "commanded pos", "cmd pos", "control effort",
    "disturbance", *(f"{w} {i} {p}" for w in ("encoder", "enc") for i in (1, 2, 3)
                     for p in ("position", "pos")),
)
_LABELS = {
    "sample": "Sample", "time": "Time", "reference": "Commanded Position",
    "enc1": "Encoder 1 Position", "enc2": "Encoder 2 Position", "enc3": "Encoder 3 Position",
    "control": "Control Effort", "disturbance": "Disturbance",
}
_DEG, _RAD = COUNTS_PER_REV / 360.0, COUNTS_PER_REV / (2.0 * math.pi)
_POSITION_UNITS = {"counts": 1.0, "count": 1.0, "cts": 1.0, "deg": _DEG, "degs": _DEG,
                   "degree": _DEG, "degrees": _DEG, "°": _DEG, "rad": _RAD, "rads": _RAD,
                   "radian": _RAD, "radians": _RAD}
_VOLT_UNITS = {"v": 1.0, "volt": 1.0, "volts": 1.0}
_UNITS = {
    "time": {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
             "ms": 1e-3, "msec": 1e-3, "millisecond": 1e-3, "milliseconds": 1e-3},
    "reference": _POSITION_UNITS, "enc1": _POSITION_UNITS, "enc2": _POSITION_UNITS,
    "enc3": _POSITION_UNITS, "control": _VOLT_UNITS, "disturbance": _VOLT_UNITS,
}
_SIGNALS = ("reference", "enc1", "enc2", "enc3", "control", "disturbance")


def all_numbers(fields: list[str]) -> bool:
    """Return True if every field parses as a float."""
    try:
        [float(f) for f in fields]
    except ValueError:
        return False
    return True


def parse_numbers(fields: list[str], ncol: int, path: Path, lineno: int, line: str) -> list[float]:
    """Parse the `ncol` finite floats of a data line (a ValueError names the file and line)."""
    if len(fields) != ncol:
        raise ValueError(
            f"{str(path)!r} line {lineno}: expected {ncol} columns, got {len(fields)}: {line!r}"
        )
    try:
        values = [float(f) for f in fields]
    except ValueError:
        raise ValueError(f"{str(path)!r} line {lineno}: non-numeric value in {line!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{str(path)!r} line {lineno}: NaN or inf in {line!r}")
    return values


def _key(m: re.Match[str]) -> str:
    return f"enc{m.group('encno')}" if m.lastgroup == "enc" else str(m.lastgroup)


def _unit_of(text: str) -> str | None:
    units = [(a or b).strip() for a, b in _UNIT.findall(text)]
    return units[-1] if units else None


def header_columns(header: str, ncol: int) -> list[tuple[str, str, str | None]]:
    """Return (key, name, unit) of each column of `header`; an unknown one has key ``?name``.

    Names separated by tabs, commas or 2+ spaces are matched one by one; otherwise the known
    names are found in the single-space-separated text. A unit in brackets or parentheses
    belongs to the name before it.
    """
    fields = [f.strip() for f in re.split(r"\t|,|\s{2,}", header.strip()) if f.strip()]
    if len(fields) == ncol:
        out = []
        for f in fields:
            bare = " ".join(_UNIT.sub(" ", f).lower().split())
            m = _ECP_TOKEN.fullmatch(bare)
            out.append((_key(m) if m else "?" + bare, f, _unit_of(f)))
        return out
    clean = _UNIT.sub(lambda u: " " * len(u.group()), header.lower())
    spans: list[list[Any]] = []  # [start, end, key, name, unit]

    def gap(a: int, b: int) -> None:
        if clean[a:b].strip():
            spans.append([a, b, "?" + " ".join(clean[a:b].split()), header[a:b].strip(), None])

    pos = 0
    for m in _ECP_TOKEN.finditer(clean):
        gap(pos, m.start())
        spans.append([m.start(), m.end(), _key(m), header[m.start():m.end()], None])
        pos = m.end()
    gap(pos, len(clean))
    for u in _UNIT.finditer(header):
        owner = [s for s in spans if s[0] <= u.start()] or spans[:1]
        if owner:
            owner[-1][4] = (u.group(1) or u.group(2) or "").strip()
            owner[-1][3] = f"{owner[-1][3]} {u.group()}"
    return [(k, name, unit) for _, _, k, name, unit in spans]


def _check_names(cols: list[tuple[str, str, str | None]], where: str) -> None:
    found = [name for _, name, _ in cols]
    dup = sorted({k for k, _, _ in cols if not k.startswith("?")
                  and sum(c[0] == k for c in cols) > 1})
    if dup:
        raise ValueError(f"{where}: duplicate columns {dup} in header {found}")
    for i, (k, name, _) in enumerate(cols, 1):
        if not k.startswith("?") or re.search(r"vel|acc", k):
            continue  # velocities and accelerations are known columns the Run does not hold
        close = difflib.get_close_matches(k[1:], _CANONICAL, n=1, cutoff=0.8)
        if close:
            raise ValueError(
                f"{where}: column {i} {name!r} is not a name this reader knows, but it is close "
                f"to {close[0]!r}; correct the header (columns found: {found})"
            )


def _scale(cols: list[tuple[str, str, str | None]], where: str) -> dict[str, float]:
    out = {}
    for k, name, unit in cols:
        if k not in _UNITS:
            continue
        if unit is None:
            out[k] = 1.0
            continue
        u = unit.lower().rstrip(".")
        if u not in _UNITS[k]:
            raise ValueError(
                f"{where}: column {name!r} is in unit {unit!r}, which this reader does not "
                f"convert; use one of {sorted(set(_UNITS[k]))}"
            )
        out[k] = _UNITS[k][u]
    return out


def _clean(raw: str) -> str:
    """Strip a line before the data of comment, brackets and padding ("" if nothing is left)."""
    line = raw.strip().strip("\x1a\x00").strip()
    if line.startswith(_COMMENT_CHARS):
        return ""
    return line.strip("[]; \t")


def _data_fields(raw: str) -> list[str]:
    """Split a data line into fields as the fast path reads it (a comment ends the line)."""
    return raw.translate(_NOT_DATA).partition(";")[0].split()


def _slow_rows(lines: list[str], lineno: int, ncol: int, path: Path) -> np.ndarray:
    """Parse `lines` one by one (a failed fast parse): the rows, or the error of the bad line."""
    rows = []
    for k, raw in enumerate(lines, lineno):
        if fields := _data_fields(raw):
            rows.append(parse_numbers(fields, ncol, path, k, raw.rstrip(_EOL)))
    return np.array(rows, dtype=float).reshape(-1, ncol)


def _blocks(fh: Iterable[str], lineno: int, ncol: int, path: Path) -> Iterable[np.ndarray]:
    """Yield the data rows after the first, `_BLOCK_LINES` lines at a time, as (ncol, m)."""
    it = iter(fh)
    while lines := list(itertools.islice(it, _BLOCK_LINES)):
        text = "".join(lines).translate(_NOT_DATA)
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", "loadtxt: input contained no data")
                arr = np.loadtxt(text.splitlines(), dtype=float, comments=";", ndmin=2)
            ok = arr.size == 0 or (arr.shape[1] == ncol and bool(np.isfinite(arr).all()))
        except ValueError:
            ok = False
        if not ok:
            arr = _slow_rows(lines, lineno, ncol, path)
        if arr.size:
            yield arr.T
        lineno += len(lines)


def _gather(row1: list[float], blocks: Iterable[np.ndarray], rows_hint: int) -> np.ndarray:
    """Stack the first row and the (ncol, m) blocks into one (ncol, n) array."""
    buf = np.empty((len(row1), max(rows_hint, 1)))
    buf[:, 0] = row1
    n = 1
    for b in blocks:
        if n + b.shape[1] > buf.shape[1]:
            grown = np.empty((buf.shape[0], max(n + b.shape[1], int(1.5 * buf.shape[1]))))
            grown[:, :n] = buf[:, :n]
            buf = grown
        buf[:, n:n + b.shape[1]] = b
        n += b.shape[1]
    return buf[:, :n] if n > 0.8 * buf.shape[1] else buf[:, :n].copy()


def resolution(x: np.ndarray) -> float:
    """Return the decimal step all of `x` fits (1e-3 for ``0.009``), 0.0 if finer than 1e-9."""
    for d in range(10):
        s = x * 10.0**d
        if np.all(np.abs(s - np.round(s)) <= 1e-6):
            return 10.0**-d
    return 0.0


def _printed_step(field: str) -> float:
    """Return the step of a printed number from its decimals (``"0.000"``: 1e-3; e-form: inf)."""
    if "e" in field.lower():
        return math.inf
    return 10.0 ** -len(field.partition(".")[2])


def _offset(t: np.ndarray, k: np.ndarray, h: float, tol: float) -> float | None:
    """Return t0 with |t - (t0 + k h)| <= tol on every row, or None if there is none.

    Preferred: a whole number of periods (the Executive's Time = Sample x Ts), then the
    printed first time, then the middle of the interval that fits.
    """
    res = t - k * h
    lo, hi = float(res.max()) - tol, float(res.min()) + tol
    if lo > hi:
        return None
    for t0 in (round(float(t[0]) / h) * h, float(t[0])):
        if lo <= t0 <= hi:
            return t0
    return 0.5 * (lo + hi)


def _bad_times(t: np.ndarray, where: str, why: str) -> ValueError:
    """Build the error for times with no period, naming the first row that does not advance."""
    if np.all(np.diff(t) > 0):
        return ValueError(f"{where}: {why}")
    row = int(np.argmin(np.diff(t) > 0)) + 2
    return ValueError(f"{where}: time is not increasing at data row {row} ({why})")


def time_base(
    t_file: np.ndarray | None, sample: np.ndarray | None, *, Ts: float | None,
    servo_Ts: float, printed_step: float, where: str,
) -> tuple[np.ndarray, float | None, dict[str, Any]]:
    """Return the sample times (s), the data period and how they were found (``meta``).

    `printed_step` is the step (s) of the first row's printed time; the resolution of the
    Time column is the finer of it and the step every value fits.
    """
    n = len(t_file) if t_file is not None else len(sample) if sample is not None else 0
    if sample is not None:
        bad_rows = (sample != np.round(sample)) | np.r_[False, np.diff(sample) <= 0]
        if np.any(bad_rows):
            bad = int(np.argmax(bad_rows)) + 1
            raise ValueError(f"{where}: the Sample column must hold increasing whole numbers; "
                             f"data row {bad} has {sample[bad - 1]:g}")
        k = sample - sample[0]
    else:
        k = np.arange(n, dtype=float)
    if t_file is None:
        if Ts is None:
            raise ValueError(f"{where} has no Time column; pass Ts= or sample_every=")
        return (sample if sample is not None else k) * Ts, Ts, {"time_source": "Ts"}
    r = min(resolution(t_file), printed_step)
    info: dict[str, Any] = {"time_resolution_s": r}
    if n == 1:
        return t_file, Ts, info | {"time_source": "file"}
    scale = max(1.0, float(np.abs(t_file).max()))
    tol = r + 1e-9 * scale
    if Ts is not None:
        t0 = _offset(t_file, k, Ts, tol)
        if t0 is None:
            i = int(np.argmax(np.abs(t_file - t_file[0] - k * Ts)))
            raise ValueError(
                f"{where}: Ts={Ts!r} does not fit the Time column: data row {i + 1} is at "
                f"{t_file[i]:.6g} s, not {t_file[0] + k[i] * Ts:.6g} s")
        return t0 + k * Ts, Ts, info | {"time_source": "Ts"}
    h_file = float(t_file[-1] - t_file[0]) / float(k[-1])
    if h_file > 0 and np.allclose(t_file, t_file[0] + k * h_file, rtol=0,
                                  atol=max(1e-6 * r, 1e-12 * scale)):
        return t_file, h_file, info | {"time_source": "file"}  # evenly spaced as printed
    lo = float(np.max((t_file[1:] - t_file[0] - tol) / k[1:]))
    hi = float(np.min((t_file[1:] - t_file[0] + tol) / k[1:]))
    if hi <= 0 or lo > hi or r == 0.0:  # not a rounded even grid: the times as printed
        if not np.all(np.diff(t_file) > 0):
            raise _bad_times(t_file, where, "the times are not evenly spaced to within their "
                             "printed resolution; pass Ts=")
        return t_file, float(np.median(np.diff(t_file))), info | {"time_source": "file"}
    fits: list[int] = []
    for N in range(max(1, math.ceil(lo / servo_Ts)), math.floor(hi / servo_Ts) + 1):
        if _offset(t_file, k, N * servo_Ts, tol) is not None:
            fits.append(N)
            if len(fits) > 1:
                break
    if len(fits) > 1:
        raise _bad_times(t_file, where, f"the times, printed to {r:g} s, fit sample_every = "
                         f"{fits[0]}, {fits[1]}, ... servo cycles of servo_Ts={servo_Ts!r} s; "
                         "pass sample_every= or Ts=")
    if fits:
        h = fits[0] * servo_Ts
        info |= {"time_source": "servo_Ts x sample_every", "sample_every": fits[0]}
    elif lo <= 0:  # no period of one servo cycle or more fits
        raise _bad_times(t_file, where, "the times do not advance by one servo period of "
                         f"servo_Ts={servo_Ts!r} s; pass Ts=")
    else:
        h = 0.5 * (lo + hi)
        warnings.warn(
            f"{where}: the Time column, printed to {r:g} s, is no whole multiple of "
            f"servo_Ts={servo_Ts!r} s; the sample period is estimated from it as {h:.7g} s "
            f"(+/- {0.5 * (hi - lo):.1g} s); pass servo_Ts= or Ts= to set it",
            UserWarning, stacklevel=4)
        info |= {"time_source": "estimated"}
    t0 = _offset(t_file, k, h, tol)
    if t0 is None:
        raise _bad_times(t_file, where, "the Time column is not evenly spaced; pass Ts=")
    return t0 + k * h, h, info | {"servo_Ts": servo_Ts}


def _positive(name: str, value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}={value!r} must be positive (seconds): a real number")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be positive (seconds)")
    return float(value)


def check_path(path: Any) -> Path:
    """`path` as a Path; TypeError unless it is a str or an os.PathLike."""
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path={path!r} must be a str or a pathlib.Path")
    return Path(path)


def _required(require: str | Sequence[str] | None) -> tuple[str, ...] | None:
    if require is None:
        return None
    if not isinstance(require, str) and not hasattr(require, "__iter__"):
        raise TypeError(f"require={require!r} must be a signal name or a sequence of them")
    names = [require] if isinstance(require, str) else list(require)
    out = []
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"require={require!r}: {name!r} is not a signal name (a str)")
        key = SIGNAL_ALIASES.get(str(name).lower().replace(" ", "").replace("_", ""),
                                 SIGNAL_ALIASES.get(str(name).lower().replace(" ", "")))
        if key is None:
            raise ValueError(f"require={require!r}: {name!r} is not a signal; use names of "
                             f"{list(_SIGNALS)}")
        out.append(key)
    return tuple(out)


def _header(fh: Iterable[str], where: str) -> tuple[list[tuple[int, str]], list[str], int, str]:
    """Read up to the first data row: the non-numeric lines before it, its fields, its line."""
    pre: list[tuple[int, str]] = []
    for lineno, raw in enumerate(fh, 1):
        line = _clean(raw)
        if not line:
            continue
        fields = line.replace(",", " ").split()
        if all_numbers(fields):
            if not pre:
                raise ValueError(f"{where} line {lineno}: data before a header line: "
                                 f"{raw.rstrip(_EOL)!r}")
            return pre, fields, lineno, raw.rstrip(_EOL)
        pre.append((lineno, raw.strip()))
    if not pre:
        raise ValueError(f"{where} has no header line naming the columns")
    raise ValueError(f"{where} has a header but no data rows")


def _check_columns(cols: list[tuple[str, str, str | None]], wanted: tuple[str, ...] | None,
                   has_Ts: bool, where: str) -> None:
    keys = [k for k, _, _ in cols]
    found = [name for _, name, _ in cols]
    for k in wanted or ():
        if k not in keys:
            raise ValueError(f"{where}: column {_LABELS[k]!r} ({k}) is required but is not in "
                             f"the header; columns found: {found}")
    if wanted is None and not any(f"enc{i}" in keys for i in (1, 2, 3)):
        raise ValueError(f"{where}: no Encoder 1-3 Position column; columns found: {found} "
                         "(pass require= to read a file without encoders)")
    if "time" not in keys and not has_Ts:
        raise ValueError(f"{where} has no Time column; pass Ts= or sample_every= "
                         f"(columns found: {found})")


def read(
    path: str | Path, *, Ts: float | None = None, servo_Ts: float | None = None,
    sample_every: int | None = None, require: str | Sequence[str] | None = None,
) -> dict[str, Any]:
    """Fields of a :class:`~ndclab.rig.run.Run` read from an ECP Executive export.

    See :func:`ndclab.rig.run.read_ecp_export` for the parameters and the format.
    """
    Ts = _positive("Ts", Ts)
    servo = _positive("servo_Ts", servo_Ts) or SERVO_TS
    if sample_every is not None:
        if isinstance(sample_every, bool) or not isinstance(sample_every, int | np.integer):
            raise TypeError(f"sample_every={sample_every!r} must be a whole number >= 1 (an int)")
        if sample_every < 1:
            raise ValueError(f"sample_every={sample_every!r} must be a whole number >= 1")
        if Ts is not None:
            raise ValueError(f"pass Ts= or sample_every=, not both ({Ts=}, {sample_every=})")
        Ts = int(sample_every) * servo
    wanted = _required(require)
    path = check_path(path)
    where = repr(str(path))
    with path.open(encoding="utf-8-sig", errors="replace") as fh:
        pre, first, lineno, raw = _header(fh, where)
        head_no, head = pre[-1]
        cols = header_columns(head, len(first))
        keys = [k for k, _, _ in cols]
        if len(cols) != len(first):
            raise ValueError(f"{where} line {head_no}: header names {len(cols)} columns {keys}, "
                             f"but line {lineno} has {len(first)}: {raw!r}")
        _check_names(cols, f"{where} line {head_no}")
        scale = _scale(cols, f"{where} line {head_no}")
        _check_columns(cols, wanted, Ts is not None, where)
        row1 = parse_numbers(first, len(cols), path, lineno, raw)
        step = _printed_step(first[keys.index("time")]) if "time" in keys else math.inf
        # rows of a fixed-width export are about as long as the first (here without its
        # padding, so that the estimate errs high): size the array once
        rows_hint = path.stat().st_size // (len(_clean(raw)) + 1) + 16
        data = _gather(row1, _blocks(fh, lineno + 1, len(cols), path), rows_hint)
    col = {k: data[i] for i, k in enumerate(keys) if not k.startswith("?")}
    for k, s in scale.items():
        if s != 1.0:
            col[k] *= s
    t, data_Ts, info = time_base(col.get("time"), col.get("sample"), Ts=Ts, servo_Ts=servo,
                                 printed_step=step * scale.get("time", 1.0), where=where)
    zero = np.zeros(t.shape[0])
    enc = np.zeros((3, t.shape[0]))
    for i in (1, 2, 3):
        if f"enc{i}" in col:
            enc[i - 1] = col[f"enc{i}"]
    return {
        "t": np.ascontiguousarray(t, dtype=float), "reference": col.get("reference", zero),
        "encoders": enc, "control_v": col.get("control", zero),
        "disturbance_v": col.get("disturbance", zero),
        "meta": {
            "source": str(path), "Ts": data_Ts, "columns": keys,
            "header": [name for _, name, _ in cols],
            "units": {k: u for k, _, u in cols if u is not None},
            "missing": [k for k in _SIGNALS if k not in col], "unit": "measured",
            "preamble": [text for _, text in pre[:-1]], **info,
        },
    }
