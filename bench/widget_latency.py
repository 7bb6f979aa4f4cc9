"""Latency of one live-panel update (target: re-simulation in 50 ms or less).

Prints the median over 20 updates, after warm-up, of the re-simulation alone and of the
whole update including drawing, for the PD and notch panels, and for the PLR panel (Lab 14:
two 1 s NDC runs on the nonlinear mechanism, their Welch spectra and measured feedback).
"""

import statistics
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ndclab.course import widgets  # noqa: E402


def _median_ms(fn, n=20):
    fn()
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - t0))
        plt.close("all")
    return statistics.median(times)


def main() -> None:
    sim = _median_ms(lambda: widgets.pd_step_and_sweep(0.10, 0.016))
    full = _median_ms(lambda: widgets.pd_figure(0.10, 0.016))
    notch = _median_ms(lambda: widgets.notch_figure(0.01, 10.0, 0.06))
    plr_sim = _median_ms(lambda: widgets.plr_spectra(0.016, 0.012, 0.005, 0.003))
    plr = _median_ms(lambda: widgets.plr_figure(0.016, 0.012, 0.005, 0.003))
    print(f"pd_resimulate_ms={sim:.1f}")
    print(f"pd_update_with_drawing_ms={full:.1f}")
    print(f"notch_update_with_drawing_ms={notch:.1f}")
    print(f"plr_resimulate_ms={plr_sim:.1f}")
    print(f"plr_update_with_drawing_ms={plr:.1f}")
    print("target_ms=50")


if __name__ == "__main__":
    main()
