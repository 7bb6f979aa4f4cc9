"""The Run result type (one data acquisition of the rig or a real Model 205), CSV and ECP import."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ndclab.rig import _ecp_export
from ndclab.rig._ecp_export import check_path, parse_numbers
from ndclab.rig.signals import SIGNAL_ALIASES, SIGNAL_LABELS
from ndclab.rig.style import styled
from ndclab.rig.trajectory import Trajectory
from ndclab.validate import real_array

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["Abort", "Run", "read_ecp_export", "CSV_MAGIC", "CSV_COLUMNS"]

CSV_MAGIC = "# ndclab run v1"
CSV_COLUMNS = (
    "t_s", "reference_counts", "enc1_counts", "enc2_counts", "enc3_counts",
    "control_V", "disturbance_V",
)


@dataclass(frozen=True)
class Abort:
    """Why a run was stopped early, like the Executive's "Abort Control" dialog.

    Attributes
    ----------
    limit : str
        Which safety limit tripped, e.g. ``"encoder"``, ``"velocity"``, ``"control_effort"``.
    time_s : float
        Time of the abort (s).
    value : float
        Measured value that exceeded the limit (units of the limit).
    threshold : float
        The limit itself.
    disk : int or None
        Disk (1-3) concerned, or None when the limit is not about one disk.
    message : str
        Short human-readable reason. ``str(abort)`` prefixes it with ``"Abort Control: "`` and
        appends time, limit, value and threshold, unless it already starts with
        ``"Abort Control:"``, in which case it is shown as it is.

    Examples
    --------
    >>> from ndclab.rig.run import Abort
    >>> print(Abort("encoder", 1.25, 16500.0, 16000.0, 1, "Encoder #1 limit"))
    Abort Control: Encoder #1 limit at t = 1.25 s (encoder, disk 1: value 16500, limit 16000)
    """

    limit: str
    time_s: float
    value: float
    threshold: float
    disk: int | None
    message: str

    def __str__(self) -> str:
        if self.message.startswith("Abort Control:"):  # already a complete line
            return self.message
        where = f"{self.limit}, disk {self.disk}" if self.disk is not None else self.limit
        return (
            f"Abort Control: {self.message} at t = {self.time_s:.6g} s "
            f"({where}: value {self.value:.6g}, limit {self.threshold:.6g})"
        )


def _float_array(name: str, value: Any, ndim: int) -> np.ndarray:
    arr = np.array(real_array(value, name))  # a copy: never aliases the caller's array
    if arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Run:
    """Time series of one run (virtual rig or measured), with metadata.

    Arrays are copied and made read-only. Positions are encoder counts, voltages DAC volts.
    Runs compare by identity (``==`` on arrays is ambiguous); compare fields with numpy.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times (s), strictly increasing.
    reference : ndarray, shape (n,)
        Commanded position (counts).
    encoders : ndarray, shape (3, n)
        Encoder 1-3 positions (counts); rows of unused encoders are zero.
    control_v : ndarray, shape (n,)
        Control effort (V).
    disturbance_v : ndarray, shape (n,)
        Disturbance drive input (V).
    abort : Abort or None
        Why the run stopped early, or None if it ran to the end.
    meta : Mapping
        Free-form metadata: ``Ts``, ``sample_every``, ``config``, ``unit``, ``controller``,
        ``trajectory`` (a :class:`~ndclab.rig.trajectory.Trajectory`), ``imperfections``, ...

    Examples
    --------
    >>> import numpy as np
    >>> from ndclab.rig.run import Run
    >>> t = np.arange(4) * 0.01
    >>> run = Run(t, np.ones(4), np.zeros((3, 4)), np.zeros(4), np.zeros(4))
    >>> run.n, round(run.fs_hz, 6), run.aborted
    (4, 100.0, False)
    """

    t: np.ndarray
    reference: np.ndarray
    encoders: np.ndarray
    control_v: np.ndarray
    disturbance_v: np.ndarray
    abort: Abort | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = _float_array("t", self.t, 1)
        n = t.shape[0]
        if n == 0:
            raise ValueError("t must have at least one sample")
        if n > 1 and not np.all(np.diff(t) > 0):
            raise ValueError("t must be strictly increasing")
        object.__setattr__(self, "t", t)
        for name in ("reference", "control_v", "disturbance_v"):
            arr = _float_array(name, getattr(self, name), 1)
            if arr.shape != (n,):
                raise ValueError(f"{name} has shape {arr.shape}, expected {(n,)} like t")
            object.__setattr__(self, name, arr)
        enc = _float_array("encoders", self.encoders, 2)
        if enc.shape != (3, n):
            raise ValueError(f"encoders has shape {enc.shape}, expected {(3, n)}")
        object.__setattr__(self, "encoders", enc)
        if self.abort is not None and not isinstance(self.abort, Abort):
            raise TypeError(f"abort={self.abort!r} must be an Abort or None")
        if not isinstance(self.meta, Mapping):
            raise TypeError(f"meta={self.meta!r} must be a Mapping")
        object.__setattr__(self, "meta", dict(self.meta))

    @classmethod
    def _trusted(cls, **fields: Any) -> Run:
        """Build a Run from arrays the caller owns and has already checked (the rig's kernel).

        The arrays are made read-only in place instead of being copied and re-validated;
        the caller must not keep or write to them.
        """
        run = object.__new__(cls)
        for name in ("t", "reference", "encoders", "control_v", "disturbance_v"):
            arr = np.ascontiguousarray(fields[name], dtype=float)
            arr.setflags(write=False)
            object.__setattr__(run, name, arr)
        object.__setattr__(run, "abort", fields.get("abort"))
        object.__setattr__(run, "meta", dict(fields.get("meta", {})))
        return run

    @property
    def aborted(self) -> bool:
        """True if a safety limit stopped the run."""
        return self.abort is not None

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])

    @property
    def fs_hz(self) -> float:
        """Data sampling rate (Hz), from the median sample spacing."""
        if self.n < 2:
            raise ValueError(f"fs_hz needs at least 2 samples, run has n={self.n}")
        return float(1.0 / np.median(np.diff(self.t)))

    def enc(self, i: int) -> np.ndarray:
        """Return encoder `i` position (counts), 1-based like the ECP ("Encoder 1 Position").

        Parameters
        ----------
        i : int
            Encoder number: 1, 2 or 3.

        Returns
        -------
        numpy.ndarray
            Row ``i - 1`` of `encoders`, shape ``(n,)`` (a read-only view).
        """
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise TypeError(f"encoder index i={i!r} must be an int")
        if not 1 <= i <= 3:
            raise ValueError(f"encoder index i={i!r} must be 1, 2 or 3")
        return self.encoders[int(i) - 1]

    def signal(self, name: str) -> np.ndarray:
        """Signal by name: ``reference``, ``enc1``..``enc3``, ``control``, ``disturbance``.

        Parameters
        ----------
        name : str
            A signal name or alias of `SIGNAL_ALIASES` (case and spaces are ignored), e.g.
            ``"enc2"``, ``"Encoder 2"``, ``"control_v"``.

        Returns
        -------
        numpy.ndarray
            The signal, shape ``(n,)`` (read-only): counts for positions, volts for
            ``control`` and ``disturbance``.
        """
        if not isinstance(name, str):
            raise TypeError(f"signal={name!r} must be a signal name (a str)")
        key = SIGNAL_ALIASES.get(name.lower().replace(" ", ""), None)
        if key is None:
            raise ValueError(f"signal={name!r} is unknown; use one of {sorted(SIGNAL_LABELS)}")
        if key.startswith("enc"):
            return self.enc(int(key[3]))
        return getattr(self, {"control": "control_v", "disturbance": "disturbance_v"}.get(key, key))

    @styled
    def plot(
        self,
        ax: Axes | None = None,
        signals: Sequence[str] = ("reference", "enc1"),
        *,
        xaxis: str = "time",
        scale: str = "linear",
        remove_dc_bias: bool = False,
        freq_hz: np.ndarray | None = None,
    ) -> Axes:
        """Plot `signals` against time or sweep frequency, like the ECP Executive; return `ax`.

        ``xaxis="frequency"`` uses the instantaneous frequency of ``meta["trajectory"]`` (a
        sweep) or `freq_hz`; ``scale="db"`` plots ``20 log10 |signal|`` against log frequency.
        See :func:`ndclab.rig.plots.plot_time` and :func:`ndclab.rig.plots.plot_sweep`.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None creates a new figure.
        signals : sequence of str
            Signal names or aliases (a single name as a str also works).
        xaxis : str
            ``"time"`` or ``"frequency"``.
        scale : str
            ``"linear"``, or ``"db"`` (only with ``xaxis="frequency"``).
        remove_dc_bias : bool
            Subtract each signal's mean, like the Executive's "Remove DC Bias".
        freq_hz : numpy.ndarray or None
            With ``xaxis="frequency"``, the frequency (Hz) of each sample, shape ``(n,)``;
            None derives it from ``meta["trajectory"]``.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from ndclab.rig import plots

        if xaxis == "time":
            if scale != "linear":
                raise ValueError(f"{scale=} needs xaxis='frequency'")
            return plots.plot_time(self, signals, ax=ax, remove_dc_bias=remove_dc_bias)
        if xaxis == "frequency":
            return plots.plot_sweep(self, signals, ax=ax, scale=scale,
                                    remove_dc_bias=remove_dc_bias, freq_hz=freq_hz)
        raise ValueError(f"{xaxis=} must be 'time' or 'frequency'")

    def to_csv(self, path: str | Path) -> Path:
        """Write the run to `path` as CSV with a versioned header; return the path.

        Line 1 is ``# ndclab run v1``, then ``# meta: {json}``, ``# abort: {json or null}``,
        then the column header ``t_s,reference_counts,...`` and full-precision rows.
        Non-JSON metadata values (other than Trajectory, dataclasses and numpy values) are
        stored as their ``repr`` string.

        Parameters
        ----------
        path : str or Path
            File to write (overwritten if it exists).

        Returns
        -------
        Path
            `path` as a `pathlib.Path`.
        """
        path = check_path(path)
        abort = None if self.abort is None else dataclasses.asdict(self.abort)
        data = np.column_stack(
            [self.t, self.reference, *self.encoders, self.control_v, self.disturbance_v]
        )
        header = "\n".join([
            CSV_MAGIC,
            "# meta: " + json.dumps({str(k): v for k, v in self.meta.items()},
                                    default=_json_default, sort_keys=True),
            "# abort: " + json.dumps(abort),
            ",".join(CSV_COLUMNS),
        ])
        with path.open("w", encoding="utf-8", newline="\n") as fh:
            fh.write(header + "\n")
            np.savetxt(fh, data, fmt="%.17g", delimiter=",")
        return path

    @classmethod
    def from_csv(cls, path: str | Path) -> Run:
        """Read a run written by :meth:`to_csv`.

        Parameters
        ----------
        path : str or Path
            File written by `to_csv`.

        Returns
        -------
        Run
            The run, with its abort and metadata (a stored Trajectory is rebuilt; values
            stored as ``repr`` strings stay strings).

        Examples
        --------
        >>> import numpy as np, tempfile, pathlib
        >>> from ndclab.rig.run import Run
        >>> from ndclab.rig.trajectory import step
        >>> t = np.arange(3) * 0.5
        >>> run = Run(t, [1.0, 1, 0], np.zeros((3, 3)), np.zeros(3), np.zeros(3),
        ...           meta={"trajectory": step(1.0, dwell_s=1.0)})
        >>> p = run.to_csv(pathlib.Path(tempfile.mkdtemp()) / "r.csv")
        >>> Run.from_csv(p).meta["trajectory"] == run.meta["trajectory"]
        True
        """
        path = check_path(path)
        lines = path.read_text(encoding="utf-8").splitlines()
        if len(lines) < 4 or lines[0].strip() != CSV_MAGIC:
            first = lines[0] if lines else ""
            raise ValueError(f"{str(path)!r} is not an ndclab run file: line 1 is {first!r}")
        meta = _parse_header_json(lines[1], "# meta:", path, 2)
        abort = _parse_header_json(lines[2], "# abort:", path, 3)
        if lines[3].strip() != ",".join(CSV_COLUMNS):
            raise ValueError(f"{str(path)!r} line 4: unexpected columns {lines[3]!r}")
        rows = []
        for k, line in enumerate(lines[4:], start=5):
            rows.append(parse_numbers(line.split(","), len(CSV_COLUMNS), path, k, line))
        if not rows:
            raise ValueError(f"{str(path)!r} has no data rows")
        d = np.array(rows).T
        return cls(
            d[0], d[1], d[2:5], d[5], d[6],
            abort=None if abort is None else Abort(**abort),
            meta=_restore_meta(meta),
        )


def _json_default(obj: Any) -> Any:
    if isinstance(obj, Trajectory):
        return {"__trajectory__": obj.to_dict()}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Mapping):
        return dict(obj)
    if isinstance(obj, set | frozenset | tuple):
        return list(obj)
    return repr(obj)


def _json_restore(obj: Any) -> Any:
    if isinstance(obj, dict):
        if set(obj) == {"__trajectory__"}:
            return Trajectory(**obj["__trajectory__"])
        return {k: _json_restore(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_json_restore(v) for v in obj]
    return obj


def _restore_meta(meta: dict) -> dict:
    """JSON metadata back to Python: trajectories rebuilt, the rig's weights as tuples."""
    out = _json_restore(meta)
    if isinstance(out.get("weights"), list):
        out["weights"] = tuple(tuple(w) for w in out["weights"])
    return out


def _parse_header_json(line: str, prefix: str, path: Path, lineno: int) -> Any:
    if not line.startswith(prefix):
        raise ValueError(f"{str(path)!r} line {lineno}: expected {prefix!r}, got {line!r}")
    try:
        return json.loads(line[len(prefix):])
    except json.JSONDecodeError as exc:
        raise ValueError(f"{str(path)!r} line {lineno}: bad JSON ({exc}): {line!r}") from None


# --- ECP Executive export (read by ndclab.rig._ecp_export) -------------------------------------


def read_ecp_export(
    path: str | Path, *, Ts: float | None = None, servo_Ts: float | None = None,
    sample_every: int | None = None, require: str | Sequence[str] | None = None,
) -> Run:
    """Read a column text file exported by the ECP Executive into a :class:`Run`.

    The layout of an Executive export: a header line naming the columns, separated by two or
    more spaces (or tabs, commas), e.g. ``Sample   Time   Commanded Pos   Encoder 1 Pos
    Control Effort``; a blank line; the rows, whitespace- (or comma-) separated, inside MATLAB
    brackets (``[ 0 0.000 0 0 0.0000;`` ... ``]``). Lines before the header line are kept in
    ``meta["preamble"]``; lines starting with ``;``, ``%``, ``#`` or ``//`` and blank lines
    are skipped, as are a UTF-8 byte-order mark, CRLF line ends and a DOS end-of-file mark.
    Names are matched case-insensitively (``Encoder 1 Position``, ``Enc 1 Pos``, ``Cmd Pos``,
    ``Disturbance``...); a name this reader does not know is kept as ``"?name"`` in
    ``meta["columns"]`` and ignored, unless it is close to a known name (a misspelling), which
    is refused. Missing encoders (and a missing commanded position, control effort or
    disturbance) become zero rows, listed in ``meta["missing"]``.

    Units follow a name in brackets or parentheses and are converted: time ``s`` or ``ms``;
    positions ``counts``, ``deg`` or ``rad`` (the Executive's User Units; 16,000 counts per
    revolution); efforts ``V``. Other units are refused by name. Without a unit, times are
    seconds, positions counts and efforts volts.

    Times printed to 1 ms (the Executive's 3 decimals) are not the sample times: at 0.884 ms
    servo cycles they repeat (every cycle) or alternate (9 and 8 ms every 10 cycles). When the
    printed times are not evenly spaced, the sample period is the one multiple ``N x servo_Ts``
    that fits every printed time to within its resolution (``meta["sample_every"] = N``), and
    the times are rebuilt as ``t0 + k N servo_Ts`` (k from the Sample column, else the row).
    If no multiple fits, the period is estimated from the times with a warning. The file is
    read in blocks, so a file of a million rows needs little more memory than the Run.

    Parameters
    ----------
    path : str or Path
        File to read.
    Ts : float, optional
        Data sampling period (s). With a Time column, the times are rebuilt with it (each
        printed time must fit to within its resolution); without one, ``t = Sample * Ts``.
    servo_Ts : float, optional
        The servo period (s) of the unit that recorded the file; default 0.000884, the rig's
        ``Rig().Ts``.
    sample_every : int, optional
        The Executive's "sample every N servo cycles" setting; sets ``Ts = N * servo_Ts``.
        Give `Ts` or `sample_every`, not both.
    require : str or sequence of str, optional
        Signals the file must hold (``"enc1"``, ``"enc2"``, ``"enc3"``, ``"reference"``,
        ``"control"``, ``"disturbance"`` or their aliases); a missing one is an error naming it
        and the columns found. Default: at least one encoder column.

    Returns
    -------
    Run
        With ``meta``: ``source``, ``Ts`` (the data period), ``columns`` (keys),
        ``header`` (the names as written), ``units``, ``missing``, ``preamble``,
        ``time_source`` (``"file"``, ``"Ts"``, ``"servo_Ts x sample_every"`` or
        ``"estimated"``), ``time_resolution_s``, and ``sample_every`` when it was recovered.

    Examples
    --------
    >>> from pathlib import Path
    >>> import ndclab.rig.run as r
    >>> p = Path(r.__file__).parents[2] / "data" / "ecp_step_pd_underdamped.txt"
    >>> run = r.read_ecp_export(p)
    >>> run.n, round(run.fs_hz, 1), run.meta["missing"]
    (453, 226.2, ['enc2', 'enc3', 'disturbance'])
    """
    return Run._trusted(**_ecp_export.read(path, Ts=Ts, servo_Ts=servo_Ts,
                                           sample_every=sample_every, require=require))
