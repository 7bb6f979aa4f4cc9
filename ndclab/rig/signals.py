"""The signals of a run: their names, the aliases users may write, and axis labels."""

from __future__ import annotations

__all__ = ["SIGNAL_ALIASES", "SIGNAL_LABELS", "signal_label"]

#: Axis label with units of each signal of a :class:`~ndclab.rig.run.Run`.
SIGNAL_LABELS = {
    "reference": "Commanded Position (counts)",
    "enc1": "Encoder 1 Position (counts)",
    "enc2": "Encoder 2 Position (counts)",
    "enc3": "Encoder 3 Position (counts)",
    "control": "Control Effort (V)",
    "disturbance": "Disturbance (V)",
}
#: Accepted spellings of each signal name (lower case, no spaces).
SIGNAL_ALIASES = {k: k for k in SIGNAL_LABELS} | {
    "ref": "reference", "commanded": "reference", "control_v": "control",
    "disturbance_v": "disturbance", "encoder1": "enc1", "encoder2": "enc2", "encoder3": "enc3",
}


def signal_label(name: str) -> str:
    """Axis label with units for a Run signal name, e.g. ``"Encoder 1 Position (counts)"``.

    Parameters
    ----------
    name : str
        A signal name or alias (``"enc2"``, ``"Encoder2"``, ``"control_v"``...).

    Returns
    -------
    str
        The label.

    Examples
    --------
    >>> signal_label("enc2")
    'Encoder 2 Position (counts)'
    """
    key = SIGNAL_ALIASES.get(str(name).lower().replace(" ", ""))
    if key is None:
        raise ValueError(f"signal={name!r} is unknown; use one of {sorted(SIGNAL_LABELS)}")
    return SIGNAL_LABELS[key]
