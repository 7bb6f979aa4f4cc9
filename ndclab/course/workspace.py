"""A student's work folder: the unit's identified plant, saved by Lab 01 and used by the labs after.

On the real apparatus a student designs from the model they identified; here Lab 01 saves the
identified Plants #1-#3 of the student's unit (:func:`save_identified`), and Labs 02-10 design
from them (:func:`design_plant`). Only a work folder is ever written: the folder named by the
environment variable ``NDCLAB_WORK``, or the current folder if it holds the marker file
``.ndclab-work`` (``make lab`` writes it). The instructor notebooks in ``labs/`` have neither,
so they never write a file and always design from the manual's models.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

from ndclab import validate
from ndclab.course import _checks
from ndclab.rig.ecp205 import PlantParams, manual_plant

__all__ = ["MARKER", "IDENTIFIED_FILE", "design_plant", "identified_path", "save_identified",
           "work_dir"]

MARKER = ".ndclab-work"
IDENTIFIED_FILE = "identified_unit{unit}.json"


def work_dir() -> Path | None:
    """Return the student's work folder, or None outside one (e.g. the instructor's ``labs/``).

    Returns
    -------
    pathlib.Path or None
        ``$NDCLAB_WORK`` if set, else the current folder if it holds ``.ndclab-work``.
    """
    env = os.environ.get("NDCLAB_WORK")
    if env:
        return Path(env)
    cwd = Path.cwd()
    return cwd if (cwd / MARKER).is_file() else None


def identified_path(unit: int | None, folder: Path | None = None) -> Path | None:
    """Path of the identified-model file of `unit` in the work folder (None outside one).

    Parameters
    ----------
    unit : int or None
        The student's unit (None: the manual's apparatus).
    folder : pathlib.Path, optional
        The work folder; default :func:`work_dir`.

    Returns
    -------
    pathlib.Path or None
        ``<folder>/identified_unit<unit>.json``.
    """
    _check_unit(unit)
    folder = work_dir() if folder is None else _checks.path(folder, "folder")
    return None if folder is None else folder / IDENTIFIED_FILE.format(unit=unit)


def _check_unit(unit: object) -> int | None:
    if unit is not None and (isinstance(unit, bool) or not isinstance(unit, int)):
        raise TypeError(f"unit={unit!r} must be an int or None")
    if unit is not None and unit < 0:
        raise ValueError(f"{unit=} must be a non-negative int or None")
    return unit


def _check_folder(folder: object) -> None:
    if folder is not None and not Path(_checks.path(folder, "folder")).is_dir():
        raise FileNotFoundError(f"folder={str(folder)!r} is not a folder")


def save_identified(plants: dict[int, PlantParams], *, unit: int | None,
                    folder: Path | None = None) -> Path | None:
    """Save the identified Plants of `unit` for the later labs (only in a work folder).

    Parameters
    ----------
    plants : dict
        ``{config: PlantParams}`` for the plants identified (1, 2 and/or 3).
    unit : int or None
        The unit they were identified on.
    folder : pathlib.Path, optional
        The work folder; default :func:`work_dir`.

    Returns
    -------
    pathlib.Path or None
        The file written, or None outside a work folder (nothing is written).

    Raises
    ------
    TypeError
        If a value is not a PlantParams or `unit` is not an int or None.
    ValueError
        If a key is not the config of its PlantParams.
    """
    unit = _check_unit(unit)
    _check_folder(folder)
    if not isinstance(plants, dict):
        raise TypeError(f"plants={plants!r} must be a dict {{config: PlantParams}}")
    if not plants:
        raise ValueError("plants={} must hold at least one identified plant")
    for config, p in plants.items():
        if not isinstance(p, PlantParams):
            raise TypeError(f"plants[{config!r}]={p!r} must be a PlantParams")
        if p.config != config:
            raise ValueError(f"plants[{config!r}] is a Plant #{p.config}")
    path = identified_path(unit, folder)
    if path is None:
        return None
    data = {"unit": unit,
            "plants": {str(c): dataclasses.asdict(p) for c, p in sorted(plants.items())}}
    path.write_text(json.dumps(data, indent=1) + "\n")
    return path


def design_plant(config: int, *, unit: int | None, inertia: str = "nominal",
                 folder: Path | None = None, verbose: bool = True) -> PlantParams:
    """Return the plant a lab designs from: the unit's identified model, else the manual's.

    In a work folder with Lab 01's saved model of `unit` for Plant #`config`, that model
    (at the nominal payload; ``inertia`` other than "nominal" uses the manual's scaling of
    the weights). Otherwise the manual's model, with a printed note in a work folder.

    Parameters
    ----------
    config : int
        Plant number 1, 2 or 3.
    unit : int or None
        The student's unit.
    inertia : str
        ``"nominal"``, ``"half"`` or ``"double"`` (§6.9i).
    folder : pathlib.Path, optional
        The work folder; default :func:`work_dir`.
    verbose : bool
        Print which model is used when in a work folder.

    Returns
    -------
    PlantParams
        The design model.

    Examples
    --------
    >>> design_plant(2, unit=None, folder=None) == manual_plant(2)  # outside a work folder
    True
    """
    unit = _check_unit(unit)
    _check_folder(folder)
    validate.flag(verbose, "verbose")
    manual = manual_plant(config, inertia)
    path = identified_path(unit, folder)
    if path is None:
        return manual
    if not path.is_file():
        if verbose:
            print(f"No identified model of unit {unit} in {path.parent} (run Lab 01 first): "
                  f"designing from the manual's Plant #{config}.")
        return manual
    data = json.loads(path.read_text())
    saved = data.get("plants", {}).get(str(config))
    if data.get("unit") != unit or saved is None:
        if verbose:
            print(f"{path.name} has no Plant #{config} of unit {unit}: designing from the "
                  "manual's model.")
        return manual
    p = PlantParams(**saved)
    if inertia != "nominal":  # the payload change of the manual, on the identified disks
        nominal = manual_plant(config)
        p = dataclasses.replace(p, J1=p.J1 + manual.J1 - nominal.J1,
                                J2=p.J2 + manual.J2 - nominal.J2,
                                J3=p.J3 + manual.J3 - nominal.J3)
    if verbose:
        print(f"Designing from your identified Plant #{config} (unit {unit}, {path.name}).")
    return p
