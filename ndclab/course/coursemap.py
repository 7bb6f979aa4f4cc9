"""The map of the course: every lab, its source section and what it builds on."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ndclab import validate
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["LABS", "SEMESTER", "Lab", "course_map_markdown", "course_table", "plot_course_map"]


@dataclass(frozen=True)
class Lab:
    """One lab of the course.

    Attributes
    ----------
    number : int
        Lab number, the ``NN`` of ``labs/NN_topic.ipynb``.
    slug : str
        File stem of the notebook.
    title : str
        Title as it appears in the book.
    source : str
        Section of the source document that is the lab's spec.
    requires : tuple of int
        Labs whose results or skills this lab uses.
    needs : str
        What the lab takes from the labs it requires.
    """

    number: int
    slug: str
    title: str
    source: str
    requires: tuple[int, ...] = ()
    needs: str = ""

    def __post_init__(self):
        validate.integer(self.number, "number", 0)
        for name in ("slug", "title", "source", "needs"):
            validate.text(getattr(self, name), name)
        if not isinstance(self.requires, tuple):
            raise TypeError(f"requires={self.requires!r} must be a tuple of lab numbers")
        for r in self.requires:
            if validate.integer(r, "requires item", 0) >= self.number:
                raise ValueError(f"requires={self.requires!r}: lab {self.number} can build "
                                 "on earlier labs only")

    @property
    def ecp(self) -> bool:
        """True for a lab of the ECP manual (its `source` is the supplement), False for the paper.

        Returns
        -------
        bool
            Whether the lab's spec is the ECP Model 205 supplement.
        """
        return self.source.startswith(_ECP)


_ECP = "ECP Model 205 supplement"
_NDC = "O'Brien & O'Brien 2019"

LABS: tuple[Lab, ...] = (
    Lab(0, "00_virtual_lab_tour", "A tour of the virtual lab", "this package"),
    Lab(1, "01_plant_identification", "Plant identification", f"{_ECP} §6.1i", (0,),
        needs='the rig and its units (00)'),
    Lab(2, "02_rigid_body_pd_pid", "Rigid-body PD and PID control", f"{_ECP} §6.2i", (1,),
        needs='J and khw of the rigid body (01)'),
    Lab(3, "03_disturbance_rejection", "Disturbance rejection", f"{_ECP} §6.3i", (2,),
        needs='PD gains from wn and zeta (02)'),
    Lab(4, "04_collocated_pd", "Collocated PD control", f"{_ECP} §6.4i", (1, 2),
        needs='the Plant #2 model (01); PD as spring and damper (02)'),
    Lab(5, "05_noncollocated_notch", "Noncollocated PD + notch", f"{_ECP} §6.5i", (4,),
        needs='collocated rate feedback and root loci (04)'),
    Lab(6, "06_pole_placement", "Successive loops and pole placement", f"{_ECP} §6.6i", (4,),
        needs='the collocated PD inner loop (04)'),
    Lab(7, "07_lqr", "LQR control", f"{_ECP} §6.7i", (1, 6),
        needs='the Plant #2 state-space model (01); the step-response comparison of 06'),
    Lab(8, "08_practical_effects", "Saturation, sampling, quantization", f"{_ECP} §6.8i",
        (2, 6),
        needs='PD designs (02) and the pole-placement controller (06)'),
    Lab(9, "09_parameter_sensitivity", "Sensitivity to parameter changes", f"{_ECP} §6.9i",
        (5, 6, 7),
        needs='the PD + notch (05), pole-placement (06) and LQR (07) designs'),
    Lab(10, "10_output_disturbance", "Disturbance at the noncollocated disk", f"{_ECP} §6.10i",
        (5, 6, 7),
        needs='the PD + notch (05), pole-placement (06) and LQR (07) designs and their stiffness'),
    Lab(11, "11_nyquist_stable_control", "Nyquist-stable control", f"{_NDC} §2, §6.3–6.4",
        (4,),
        needs='loop shaping, Nyquist plots and margins (04)'),
    Lab(12, "12_actuator_domains", "Imperfect actuators and input domains", f"{_NDC} §3, §6.5",
        (1, 11),
        needs='frequency-response identification (01); the Nyquist-stable loop (11)'),
    Lab(13, "13_gain_decreasing_ndc", "Gain-decreasing NDC and the circle criterion",
        f"{_NDC} §4.1, §5, §6.6", (11, 12),
        needs='the loop C(s) (11) and the input domains and U1 models (12)'),
    Lab(14, "14_plr_and_plrqc", "Parallel loop recovery and quiescent compensation",
        f"{_NDC} §4.2–4.4, §6.7–6.8", (13,),
        needs='the gain-decreasing NDC and the circle criterion (13)'),
    Lab(15, "15_digital_design", "Direct digital design", f"{_ECP} §6.11i 2(a-c)", (2, 6, 8),
        needs='PD and pole-placement designs (02, 06); the sampling limits of 08'),
    Lab(16, "16_observer_lqg", "Observers and LQG", f"{_ECP} §6.11i 6", (7, 8),
        needs='the LQR design (07); encoder quantization as noise (08)'),
    Lab(17, "17_feedforward_tracking", "Feedforward and trajectory tracking",
        f"{_ECP} §6.11i 5(a-b)", (2, 3),
        needs='rigid-body PD/PID (02); tracking under disturbance (03)'),
    Lab(18, "18_modes_and_robustness", "Mode shapes and robustness to the unit spread",
        f"{_ECP} §6.11i 1(a,e,h), 3(a-c)", (1, 7, 9),
        needs='the identified plants (01); the LQR (07); inertia sensitivity (09)'),
)


#: A suggested order for a 14-week semester: (weeks, labs, theme).
SEMESTER: tuple[tuple[str, tuple[int, ...], str], ...] = (
    ("1", (0, 1), "the apparatus, its units and plant identification"),
    ("2-3", (2, 3), "rigid-body PD/PID and disturbance rejection"),
    ("4-5", (4, 5), "flexible plant: collocated PD, then noncollocated PD + notch"),
    ("6-7", (6, 7), "successive loops and pole placement; LQR"),
    ("8", (8,), "implementation: saturation, sampling, quantization"),
    ("9", (9, 10), "robustness to inertia changes and output disturbances"),
    ("10-11", (11, 12), "high-performance (Nyquist-stable) loops and imperfect actuators"),
    ("12-14", (13, 14), "nonlinear dynamic compensation and absolute stability"),
    ("projects", (15, 16, 17, 18),
     "further experiments of §6.11i: digital design, LQG, feedforward, modes and robustness"),
)


def _check_labs(labs: object) -> None:
    if not isinstance(labs, tuple | list) or not all(isinstance(x, Lab) for x in labs):
        raise TypeError(f"labs must be a tuple of Lab, got {type(labs).__name__}")


def course_map_markdown(labs: tuple[Lab, ...] = LABS, image: str | None = None) -> str:
    """Return the book page "Map of the course": dependencies, needs, a semester plan.

    The page holds the table of the labs (what each builds on and needs from earlier labs)
    and the suggested semester, :data:`SEMESTER`.

    Parameters
    ----------
    labs : tuple of Lab
        The labs to list, in order; default :data:`LABS`, the whole course.
    image : str or None
        Path or URL of a dependency figure (e.g. drawn by :func:`plot_course_map`) to show
        above the table; None shows no figure.

    Returns
    -------
    str
        The Markdown page, ending with a newline.
    """
    _check_labs(labs)
    if image is not None:
        validate.text(image, "image")
    lines = ["# Map of the course", "",
             "Each lab lists the labs it builds on and what it takes from them. Labs 01-10 "
             "follow the ECP Model 205 manual; labs 11-14 follow O'Brien & O'Brien (2019) on a "
             "surrogate plant rebuilt from the paper's text; labs 15-18 are the manual's "
             "suggestions for further experiments (§6.11i), for projects or an advanced course.",
             ""]
    if image:
        lines += [f"![Dependencies between the labs]({image})", ""]
    lines += ["| lab | title | source | builds on | needs |", "|---|---|---|---|---|"]
    for lab in labs:
        req = ", ".join(f"{r:02d}" for r in lab.requires) or "-"
        lines.append(f"| [{lab.number:02d}](../labs/{lab.slug}.ipynb) | {lab.title} | "
                     f"{lab.source} | {req} | {lab.needs or '-'} |")
    lines += ["", "## A suggested semester", "", "| weeks | labs | theme |", "|---|---|---|"]
    for weeks, nums, theme in SEMESTER:
        lines.append(f"| {weeks} | {', '.join(f'{n:02d}' for n in nums)} | {theme} |")
    return "\n".join(lines) + "\n"


def course_table(labs: tuple[Lab, ...] = LABS) -> str:
    """Return the course map as a fixed-width text table.

    Parameters
    ----------
    labs : tuple of Lab
        The labs to list, in order; default :data:`LABS`, the whole course.

    Returns
    -------
    str
        Two header lines, then two lines per lab (at most 88 columns): number, title and
        the labs it builds on; below them, its source.

    Examples
    --------
    >>> for line in course_table().splitlines()[4:6]:
    ...     print(line)
    01   Plant identification                                00
         ECP Model 205 supplement §6.1i
    """
    _check_labs(labs)
    rows = [f"{'Lab':<5}{'Title':<52}Builds on", f"{'':<5}Source"]
    for lab in labs:
        req = ", ".join(f"{r:02d}" for r in lab.requires) or "-"
        rows += [f"{lab.number:02d}   {lab.title:<52}{req}", f"{'':<5}{lab.source}"]
    return "\n".join(rows)


@styled
def plot_course_map(labs: tuple[Lab, ...] = LABS, ax: Axes | None = None) -> Axes:
    """Draw the labs as a dependency graph on ``ax`` and return the Axes.

    ECP labs run along the top row and the NDC labs along the bottom row; an arrow goes from
    a lab to every lab that builds on it.

    Parameters
    ----------
    labs : tuple of Lab
        The labs to list, in order; default :data:`LABS`, the whole course.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on a new 10 x 3.6 inch figure.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    _check_labs(labs)
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(10, 3.6))
    # the tour (Lab 00, this package's own) sits between the manual's row and the paper's
    pos = {lab.number: (lab.number, 1.0 if lab.ecp else 0.0 if lab.number else 0.5)
           for lab in labs}
    for lab in labs:
        for req in lab.requires:
            if req not in pos:
                continue
            (x0, y0), (x1, y1) = pos[req], pos[lab.number]
            # within a row the arrow arcs away from the other row (above the ECP row, below
            # the NDC row), higher the longer it is; across rows it is nearly straight
            # (arc3: apex height = rad x half the chord; about 0.2 in + 0.05 in per lab between)
            span = abs(x1 - x0)
            rad = 0.1 if y0 != y1 else (-1.0 if y1 else 1.0) * min(1.0, (0.9 + 0.2 * span) / span)
            ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                        arrowprops={"arrowstyle": "->", "color": "0.55", "lw": 0.8,
                                    "shrinkA": 10, "shrinkB": 10,
                                    "connectionstyle": f"arc3,rad={rad:.2f}"})
    for lab in labs:
        x, y = pos[lab.number]
        color = {1.0: "tab:blue", 0.0: "tab:red"}.get(y, "0.45")
        ax.plot(x, y, "o", ms=20, color=color, alpha=0.9)
        ax.text(x, y, f"{lab.number:02d}", ha="center", va="center", color="white",
                fontweight="bold")
    ax.set_xlim(-0.8, max(pos) + 0.8)
    ax.set_ylim(-0.8, 2.3)
    ax.set_yticks([0, 1], ["NDC paper", "ECP manual"])
    ax.set_xticks([])
    ax.set_title("Labs and what they build on")
    for side in ("top", "right", "bottom"):
        ax.spines[side].set_visible(False)
    return ax
