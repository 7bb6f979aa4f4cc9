"""Smoke test of ``make lab`` (run by ``make lab-smoke`` in CI): JupyterLab serves the work folder.

Runs ``make lab`` with a fresh work folder and a fixed token, waits until the server lists the
student notebooks, checks one is a student edition for the unit, then stops the server.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    port = _free_port()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "work"
        cmd = ["make", "-s", "lab", f"WORK={work}", "UNIT=42", f"LAB_PORT={port}",
               "LAB_ARGS=--IdentityProvider.token=smoke"]
        proc = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            url = f"http://127.0.0.1:{port}/api/contents?token=smoke"
            for _ in range(120):
                time.sleep(1)
                try:
                    listing = json.load(urllib.request.urlopen(url, timeout=5))
                    break
                except OSError:
                    if proc.poll() is not None:
                        print(proc.stdout.read())
                        print("make lab exited before serving", file=sys.stderr)
                        return 1
            else:
                print("JupyterLab did not answer within 120 s", file=sys.stderr)
                return 1
            names = sorted(c["name"] for c in listing["content"])
            assert "01_plant_identification.ipynb" in names, names
            nb = json.loads((work / "01_plant_identification.ipynb").read_text())
            assert nb["metadata"]["ndclab"] == {"edition": "student", "unit": 42}
            assert not any(c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code")
            print(f"make lab: JupyterLab served {len(names)} student notebooks for unit 42")
            return 0
        finally:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=30)


if __name__ == "__main__":
    sys.exit(main())
