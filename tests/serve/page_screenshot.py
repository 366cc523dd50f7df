"""The page's screenshot for the documentation (docs/images/serve_page.png):
`lamina serve` on the engine, the page opened in headless Chromium with a
view in its URL (shaded, the ct-bone preset), once the full image is shown.

    page_screenshot.py LAMINA OUT.png
"""
import json
import os
import sys
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from browser_test import Browser  # noqa: E402
from serve_support import SOURCE, Server  # noqa: E402

ENGINE = os.path.join(SOURCE, "data", "ct_engine_256x256x128_u8.vti")
STATE = {"volume": 0, "azimuth": 35, "elevation": 25, "zoom": 1.2, "shading": True, "preset": "ct-bone",
         "crosshair": [0.5, 0.45, 0.6]}


def main():
    lamina, out = sys.argv[1:3]
    with Server(lamina, [ENGINE]) as server:
        server.client().wait_loaded()
        browser = Browser()
        try:
            page = browser.open(server.url + "#state=" + urllib.parse.quote(json.dumps(STATE)))
            page.wait_final(timeout=300)
            with open(out, "wb") as f:
                f.write(page.screenshot())
            page.close()
        finally:
            browser.stop()
    print(out)


if __name__ == "__main__":
    main()
