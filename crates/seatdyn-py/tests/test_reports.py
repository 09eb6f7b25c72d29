"""Every command's HTML report rendered by headless Chromium (issue 17, class 10): no
console error or uncaught exception, every figure drawn (an inline SVG of real size with
curves in it), and a full-page screenshot kept (SEATDYN_SCREENSHOTS=DIR keeps them
there, to look at). Skipped where Chromium is not installed; `.ci/run` installs it."""

import base64
import json
import math
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest

from helpers import MODELS, REPO, seatdyn_binary, small_pilot_study

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")


def run(*args, cwd):
    out = subprocess.run([str(seatdyn_binary()), "-q", *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert out.returncode == 0, f"{args}: {out.stderr}"


class Browser:
    """Headless Chromium driven over the DevTools protocol (websocket-client)."""

    def __init__(self):
        import websocket

        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.profile = tempfile.mkdtemp(prefix="seatdyn-chromium-")
        self.proc = subprocess.Popen(
            [
                CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                f"--user-data-dir={self.profile}", f"--remote-debugging-port={port}", "--window-size=1280,900",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            pages = []
            for _ in range(400):
                try:
                    with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=1) as r:
                        pages = [p for p in json.load(r) if p["type"] == "page"]
                    if pages:
                        break
                except OSError:
                    pass
                time.sleep(0.05)
            assert pages, "Chromium did not open its DevTools port"
            self.ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=60, suppress_origin=True)
        except BaseException:
            self.proc.kill()
            self.proc.wait()
            shutil.rmtree(self.profile, ignore_errors=True)
            raise
        self.next_id = 0
        self.events = []
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                assert "error" not in msg, msg
                return msg.get("result", {})
            self.events.append(msg)

    def load(self, path):
        self.events.clear()
        self.call("Page.navigate", url=path.resolve().as_uri())
        for _ in range(600):
            if self.call("Runtime.evaluate", expression="document.readyState")["result"]["value"] == "complete":
                break
            time.sleep(0.05)

    def errors(self):
        found = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                found.append(p["exceptionDetails"].get("text", "exception"))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                found.append(" ".join(str(a.get("value", a.get("description"))) for a in p.get("args", [])))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                found.append(p["entry"].get("text", ""))
        return found

    def figures(self):
        js = """JSON.stringify(Array.from(document.querySelectorAll('svg')).map(s => {
            const r = s.getBoundingClientRect();
            return {w: r.width, h: r.height, curves: s.querySelectorAll('path, polyline, circle').length};
        }).concat(Array.from(document.images).map(i => ({w: i.naturalWidth, h: i.naturalHeight, curves: 1}))))"""
        return json.loads(self.call("Runtime.evaluate", expression=js)["result"]["value"])

    def screenshot(self, to):
        size = self.call("Page.getLayoutMetrics")["cssContentSize"]
        clip = {"x": 0, "y": 0, "width": 1280, "height": min(size["height"], 12000), "scale": 1}
        data = self.call("Page.captureScreenshot", format="png", clip=clip, captureBeyondViewport=True)["data"]
        to.write_bytes(base64.b64decode(data))

    def close(self):
        self.ws.close()
        self.proc.terminate()
        self.proc.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """Runs every command that writes an HTML report, on bundled models and small
    records; returns the pages."""
    d = tmp_path_factory.mktemp("reports")
    seat, duffing = MODELS / "suspension-seat.toml", MODELS / "duffing.toml"
    run("simulate", seat, "--duration", "20", "--out", "simulate", cwd=d)
    run("frf", seat, "--input", "base", "--output", "x2", "--out", "frf", cwd=d)
    run("frf", seat, "--input", "base", "--output", "x2", "--method", "sine", "--points", "8", "--out", "frf-sine", cwd=d)
    rec = d / "simulate" / "timeseries.csv"
    run("spectrum", rec, "--channel", "base.a", "--channel", "x2.a", "--nperseg", "1024", "--out", "spectrum", cwd=d)
    run("transmissibility", rec, "--input", "base.a", "--output", "x2.a", "--nperseg", "1024", "--out", "tr", cwd=d)
    # A cushion loop: 20 +- 10 mm at 2 Hz on a stiffening, damped foam (kN).
    lines = ["t,deflection,force"]
    for k in range(2001):
        t = k / 1000.0
        x = 20.0 + 10.0 * math.sin(2 * math.pi * 2.0 * t)
        v = 10.0 * 2 * math.pi * 2.0 * math.cos(2 * math.pi * 2.0 * t)
        lines.append(f"{t!r},{x!r},{0.02 * x + 2e-5 * x**3 + 1e-4 * v!r}")
    (d / "loop.csv").write_text("\n".join(lines) + "\n")
    run("cushion", "loop.csv", "--deflection-unit", "mm", "--force-unit", "kN", "--time", "t", "--frequency", "2",
        "--fit", "poly:1,3", "--out", "cushion", cwd=d)
    run("lyapunov", duffing, "--periods", "40", "--transient", "20", "--out", "lyapunov", cwd=d)
    run("poincare", duffing, "--channel", "mass", "--points", "40", "--transient", "20", "--out", "poincare", cwd=d)
    run("bifurcation", duffing, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--steps", "4",
        "--channel", "mass", "--samples", "16", "--transient", "50", "--out", "bifurcation", cwd=d)
    ex = REPO / "examples" / "identify"
    run("identify", ex / "identify.toml", "--out", "identify", cwd=d)
    run("validate", ex / "identify.toml", "--params", d / "identify" / "best.toml", "--out", "validate", cwd=d)
    run("study", small_pilot_study(d), "--out", "study", cwd=d)
    return {
        "study pilot-cushion-chaos": d / "study" / "report.html",
        "simulate": d / "simulate" / "report.html",
        "frf": d / "frf" / "frf.html",
        "frf-sine": d / "frf-sine" / "frf.html",
        "spectrum": d / "spectrum" / "spectrum.html",
        "transmissibility": d / "tr" / "transmissibility.html",
        "cushion": d / "cushion" / "cushion.html",
        "lyapunov": d / "lyapunov" / "lyapunov.html",
        "poincare": d / "poincare" / "poincare.html",
        "bifurcation": d / "bifurcation" / "bifurcation.html",
        "identify": d / "identify" / "report.html",
        "validate": d / "validate" / "report.html",
    }


def test_every_report_renders_without_errors_and_with_its_figures(reports, tmp_path):
    shots = Path(os.environ.get("SEATDYN_SCREENSHOTS", tmp_path))
    shots.mkdir(parents=True, exist_ok=True)
    browser = Browser()
    try:
        for name, page in reports.items():
            browser.load(page)
            assert browser.errors() == [], f"{name}: console errors"
            figs = browser.figures()
            assert figs, f"{name}: no figure"
            for i, f in enumerate(figs):
                assert f["w"] >= 200 and f["h"] >= 150 and f["curves"] > 0, f"{name}: figure {i + 1} is empty: {f}"
            browser.screenshot(shots / f"{name.replace(' ', '-')}.png")
            assert (shots / f"{name.replace(' ', '-')}.png").stat().st_size > 10_000, name
    finally:
        browser.close()
