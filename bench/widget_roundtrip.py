"""A slider move as JupyterLab sends it: kernel protocol round trip of each live panel.

This script plays the front end. It starts a Jupyter kernel, displays a panel
(``widgets.pd_panel()``, ``notch_panel()``, ``plr_panel()``), then moves one slider by sending
the ``comm_msg`` update a browser sends, and times until the kernel publishes the Image
widget's new PNG (``comm_msg`` with the image buffer). That is the whole kernel side of a
slider move (message decode, re-simulation, figure update, PNG, message encode); only the
browser's drawing of the PNG is left out. Prints ``widget_*_roundtrip_ms`` (median of 8 moves
after one warm-up, every value printed) and ``*_panel_build_s``.
Targets (issue #16): PD and notch <= 100 ms, PLR <= 150 ms.
"""

from __future__ import annotations

import statistics
import time

from jupyter_client.manager import start_new_kernel

PANELS = {  # panel -> (slider, values moved through)
    "pd": ("kp", [0.08 + 0.01 * i for i in range(9)]),
    "notch": ("Kv", [0.006 + 0.001 * i for i in range(9)]),
    "plr": ("u11", [0.015 + 0.0015 * i for i in range(9)]),
}


def _until(kc, pred, timeout=120.0):
    while True:
        m = kc.get_iopub_msg(timeout=timeout)
        if pred(m):
            return m


def roundtrip(name: str) -> tuple[float, list[float]]:
    """Build panel `name` in a fresh kernel; return (build s, round trips in s)."""
    param, values = PANELS[name]
    km, kc = start_new_kernel(kernel_name="python3")
    try:
        t0 = time.perf_counter()
        msg_id = kc.execute(f"from ndclab.course import widgets\ndisplay(widgets.{name}_panel())")
        models = {}

        def opened_and_idle(m):
            if m["msg_type"] == "comm_open":
                models[m["content"]["comm_id"]] = m["content"]["data"].get("state", {})
            return (m["msg_type"] == "status" and m["content"]["execution_state"] == "idle"
                    and m["parent_header"].get("msg_id") == msg_id)

        _until(kc, opened_and_idle)
        build = time.perf_counter() - t0
        slider = next(c for c, s in models.items() if s.get("description") == param)
        image = next(c for c, s in models.items() if s.get("_model_name") == "ImageModel")
        times = []
        for v in values:
            t1 = time.perf_counter()
            kc.shell_channel.send(kc.session.msg("comm_msg", {"comm_id": slider, "data": {
                "method": "update", "state": {"value": v}, "buffer_paths": []}}))
            reply = _until(kc, lambda m: m["msg_type"] == "comm_msg"
                           and m["content"]["comm_id"] == image
                           and m["content"]["data"].get("method") == "update")
            times.append(time.perf_counter() - t1)
            assert bytes(reply["buffers"][0])[:4] == b"\x89PNG"
        return build, times[1:]  # the first move is the warm-up
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def main() -> None:
    for name in PANELS:
        build, times = roundtrip(name)
        ms = [1e3 * t for t in times]
        print(f"widget_{name}_roundtrip_ms={statistics.median(ms):.1f}  "
              f"# {', '.join(f'{t:.0f}' for t in ms)}")
        print(f"{name}_panel_build_s={build:.2f}")
    print("targets: widget_pd_roundtrip_ms<=100 widget_notch_roundtrip_ms<=100 "
          "widget_plr_roundtrip_ms<=150")


if __name__ == "__main__":
    main()
