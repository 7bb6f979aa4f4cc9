"""Latency of one live-panel update, end to end (targets: PD, notch <= 100 ms; PLR <= 150 ms).

What a slider move costs with the panels' display route (the figure's PNG in an
``ipywidgets.Image``): ``widget_*_update_ms`` times the panel's own update callback,
``LivePanel.update``, the function the sliders call. It re-simulates, updates the existing
artists and renders the PNG bytes it puts in the widget (checked equal to the widget's value).
In the same loop, timed the same way:

- ``*_resimulate_ms``: the re-simulation alone (``panel.simulate``, what the update calls);
- ``*_update_old_path_ms``: what every update did before: a new pyplot figure, the static
  figure function (the same simulation), ``tight_layout`` and the PNG of the inline backend
  (``bbox_inches="tight"``), then the figure closed.

One warm-up call each, then the median over ``--updates`` calls (default 20) whose slider
values all differ, also between the contenders (so no design or stability cache hides work),
interleaved so that load on the machine hits them alike. Sending the PNG (30-50 kB) to the
browser is not included. The PLR reference run (paper limits) does not depend on the
sliders and is simulated once (``plr_spectra``); the old path reuses it too.
"""

import argparse
import os
import statistics
import time
from io import BytesIO

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ndclab.course import widgets  # noqa: E402

TARGETS_MS = {"pd": 100, "notch": 100, "plr": 150}


def _drag(panel, n, offset):
    """n slider settings of a drag: each moves one slider (in turn) one step up from its start.

    A step is the slider's own step (in log10 units for a log slider); `offset` (a fraction
    of a step) shifts the whole walk so that contenders never see the same values.
    """
    values = panel.slider_values()
    moves = {name: 0 for name in values}
    out = []
    for i in range(n):
        name = list(values)[i % len(values)]
        moves[name] += 1
        s = panel.sliders[name]
        k = moves[name] + offset
        base = getattr(s, "base", None)  # FloatLogSlider: value = base ** (exponent)
        start = panel.sliders[name].value
        values[name] = start * base ** (k * s.step) if base else start + k * s.step
        out.append(dict(values))
    return out


def _old_path(figure_fn):
    def update(**values):
        fig, axes = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
        figure_fn(**values, axes=axes)
        fig.tight_layout()
        buf = BytesIO()
        fig.savefig(buf, format="png", bbox_inches="tight")
        plt.close(fig)
        return buf.getvalue()
    return update


def _bench(name, n):
    box = getattr(widgets, f"{name}_panel")()
    panel = box.ndclab_panel

    def update(**values):
        png = box.ndclab_update(**values)
        assert png == panel.image.value and png.startswith(b"\x89PNG")

    contenders = {"update": update, "resimulate": panel.simulate,
                  "old_path": _old_path(getattr(widgets, f"{name}_figure"))}
    walks = {c: _drag(panel, n + 1, k / len(contenders)) for k, c in enumerate(contenders)}
    times = {c: [] for c in contenders}
    redraws = 0
    for i in range(n + 1):
        full = panel.full_redraws
        for c, fn in contenders.items():
            t0 = time.perf_counter()
            fn(**walks[c][i])
            if i:  # the first round is the warm-up
                times[c].append(1e3 * (time.perf_counter() - t0))
        redraws += bool(i) and panel.full_redraws > full
    assert plt.get_fignums() == []
    out = {c: statistics.median(t) for c, t in times.items()}
    out["p90"] = statistics.quantiles(times["update"], n=10)[-1]
    out["full_redraw_pct"] = 100 * redraws / n
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--updates", type=int, default=20, help="timed updates per contender")
    n = ap.parse_args().updates
    print(f"cpu_count={os.cpu_count()}")
    print(f"loadavg_1min_before={os.getloadavg()[0]:.2f}")
    print(f"updates={n}")
    for name in ("pd", "notch", "plr"):
        med = _bench(name, n)
        print(f"widget_{name}_update_ms={med['update']:.1f}")
        print(f"widget_{name}_update_p90_ms={med['p90']:.1f}")
        print(f"widget_{name}_full_redraw_pct={med['full_redraw_pct']:.0f}")
        print(f"{name}_resimulate_ms={med['resimulate']:.1f}")
        print(f"{name}_update_old_path_ms={med['old_path']:.1f}")
        print(f"target_{name}_ms={TARGETS_MS[name]}")
    print(f"loadavg_1min_after={os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
