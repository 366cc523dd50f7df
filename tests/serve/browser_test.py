"""`lamina serve`'s page in Debian's headless Chromium, driven over the
DevTools protocol: it opens the page with the URL the server printed, drags
the view, edits the transfer function, and each time its screenshot of the
view matches the server's PNG of the view state in the page's URL; reopening
that URL reproduces the image.

    browser_test.py LAMINA
(LAMINA_SERVE_SCREENSHOT=PATH also writes a screenshot of the whole page.)
"""
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.parse

import websocket

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_support import VOLUME, Server, decode, psnr  # noqa: E402

# The page shows the server's final JPEG (quality 95, 4:4:4) pixel for pixel:
# against the PNG of the same view it measures above 40 dB; another view is under 25.
MIN_PSNR = 38.0
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--force-device-scale-factor=1", "--window-size=1000,640", "--remote-debugging-port=0",
                  "--remote-allow-origins=*"]


class DevTools:
    """One DevTools WebSocket (the browser's or a page's)."""

    def __init__(self, url):
        self.ws = websocket.create_connection(url, timeout=60, suppress_origin=True)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise AssertionError(f"{method}: {m['error']}")
                return m["result"]

    def close(self):
        self.ws.close()


class Browser:
    def __init__(self):
        self.folder = tempfile.TemporaryDirectory(ignore_cleanup_errors=True)
        self.process = subprocess.Popen(["/usr/bin/chromium", *CHROMIUM_FLAGS, "--user-data-dir=" + self.folder.name,
                                         "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        active = os.path.join(self.folder.name, "DevToolsActivePort")
        deadline = time.time() + 60
        while not os.path.exists(active) or len(open(active).read().split()) < 2:
            if time.time() > deadline or self.process.poll() is not None:
                self.stop()
                raise RuntimeError("chromium did not start")
            time.sleep(0.1)
        port, path = open(active).read().split()[:2]
        self.port = int(port)
        self.browser = DevTools(f"ws://127.0.0.1:{port}{path}")

    def open(self, url):
        target = self.browser.call("Target.createTarget", url=url)["targetId"]
        return Page(DevTools(f"ws://127.0.0.1:{self.port}/devtools/page/{target}"))

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        # Chromium's helpers may still be writing the profile: a second try after they end.
        self.folder.cleanup()
        if os.path.exists(self.folder.name):
            time.sleep(1)
            shutil.rmtree(self.folder.name, ignore_errors=True)


class Page:
    def __init__(self, tools):
        self.tools = tools

    def evaluate(self, expression):
        result = self.tools.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise AssertionError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_final(self, timeout=90):
        """Until the page shows the full image of the view it last sent."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            s = self.evaluate("window.laminaStatus ? JSON.stringify(window.laminaStatus) : ''")
            if s:
                status = json.loads(s)
                if status["final"] and status["seq"] > 0:
                    return status
            time.sleep(0.1)
        raise AssertionError("the page never showed a final frame: " + str(s))

    def state(self):
        fragment = urllib.parse.parse_qs(self.evaluate("location.hash").lstrip("#"))
        return json.loads(fragment["state"][0])

    def box(self, element):
        return json.loads(self.evaluate(f"JSON.stringify(document.getElementById('{element}').getBoundingClientRect())"))

    def screenshot(self, element=None):
        params = {"format": "png"}
        if element:
            r = self.box(element)
            params["clip"] = {"x": r["x"], "y": r["y"], "width": r["width"], "height": r["height"], "scale": 1}
        return base64.b64decode(self.tools.call("Page.captureScreenshot", **params)["data"])

    def drag(self, element, dx, dy, steps=10, button="left"):
        r = self.box(element)
        x, y = r["x"] + r["width"] / 2, r["y"] + r["height"] / 2
        mask = {"left": 1, "right": 2}[button]
        self.tools.call("Input.dispatchMouseEvent", type="mousePressed", x=x, y=y, button=button, buttons=mask,
                        clickCount=1)
        for k in range(1, steps + 1):
            self.tools.call("Input.dispatchMouseEvent", type="mouseMoved", x=x + dx * k / steps, y=y + dy * k / steps,
                            button=button, buttons=mask)
            time.sleep(0.03)
        self.tools.call("Input.dispatchMouseEvent", type="mouseReleased", x=x + dx, y=y + dy, button=button,
                        buttons=0, clickCount=1)

    def click(self, element, fx, fy):
        r = self.box(element)
        x, y = r["x"] + r["width"] * fx, r["y"] + r["height"] * fy
        for kind in ("mousePressed", "mouseReleased"):
            self.tools.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", buttons=1, clickCount=1)

    def close(self):
        self.tools.close()


def matches_server(server, page, what):
    status = page.wait_final()
    state = page.state()
    shown = decode(page.screenshot("view"))
    expected = server.png(state)
    assert shown.shape == expected.shape, (what, shown.shape, expected.shape, state)
    value = psnr(shown, expected)
    print(f"{what}: the page's view vs the server's PNG: PSNR {value:.1f} dB ({status['width']}x{status['height']})")
    assert value >= MIN_PSNR, (what, value, state)
    return state, shown


def main():
    lamina = sys.argv[1]
    with Server(lamina, [VOLUME]) as server:
        browser = Browser()
        try:
            page = browser.open(server.url)
            first, _ = matches_server(server, page, "opened")
            page.drag("view", 120, 40)
            dragged, _ = matches_server(server, page, "dragged")
            assert abs(dragged["azimuth"] - first["azimuth"]) > 10, (first, dragged)
            assert dragged["elevation"] != first["elevation"], dragged
            page.drag("view", 30, -20, button="right")
            panned, _ = matches_server(server, page, "panned")
            assert panned["pan"] != dragged["pan"], panned
            page.click("tf", 0.5, 0.2)  # a new opacity point
            edited, shown = matches_server(server, page, "TF edited")
            assert len(edited["opacity"]) >= 2, edited
            page.evaluate("document.getElementById('shading').click()")
            shaded, shown = matches_server(server, page, "shading on")
            assert shaded["shading"], shaded
            url = page.evaluate("location.href")
            if os.environ.get("LAMINA_SERVE_SCREENSHOT"):
                with open(os.environ["LAMINA_SERVE_SCREENSHOT"], "wb") as f:
                    f.write(page.screenshot())
            page.close()

            reopened = browser.open(url)
            state, again = matches_server(server, reopened, "reopened")
            assert state == shaded, (state, shaded)
            value = psnr(again, shown)
            print(f"reopened URL vs before: PSNR {value:.1f} dB")
            assert value >= 50, value
            reopened.close()
        finally:
            browser.stop()
        assert server.alive()
    print("ok")


if __name__ == "__main__":
    main()
