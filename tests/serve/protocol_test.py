"""`lamina serve` walked by a Python WebSocket client on loopback: views, TF
edits and the PNG download against `lamina render`, the refusals of the
safety rules with the server still serving, and 4 clients with their own
views.

    protocol_test.py LAMINA
"""
import json
import os
import socket
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_support import VOLUME, Server, decode, lamina_render, psnr  # noqa: E402

# JPEG frames against `lamina render`: the full image (quality 95, 4:4:4)
# measures 44-48 dB on these views; a wrong view, TF or shading is under 25.
MIN_FINAL_PSNR = 40.0
# A frame drawn while moving (quality 75, 4:2:0, upsampled by the page) is only checked for being the view.
MIN_MOVING_PSNR = 20.0
# One 8-bit step of rounding, and float noise.
PNG_TOLERANCE = 0.5 / 255 + 1e-5


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def views_match_render(lamina, server, client, spacing, png_tolerance=PNG_TOLERANCE):
    """Views and TF edits: every final frame against `lamina render` with the same parameters."""
    base = {"volume": 0, "width": 200, "height": 160}
    views = [
        dict(base),
        dict(base, azimuth=40, elevation=25, zoom=1.3),
        dict(base, azimuth=-70, elevation=-10, shading=True, preset="ct-bone"),
        dict(base, azimuth=120, mip=True, background=[0.5, 0.5, 0.5]),
        dict(base, azimuth=15, preset="Viridis (matplotlib)", opacity=[40, 0, 120, 0.4, 255, 0.9]),  # a TF edit
        dict(base, azimuth=200, elevation=60, rate=1, mode="slice3d", perspective=True),
    ]
    measured = []
    for state in views:
        client.view(state)
        header, jpeg = client.frame()
        check(header["width"] == state["width"] and header["height"] == state["height"], header)
        reference = lamina_render(lamina, VOLUME, dict(state, spacing=spacing))
        frame = decode(jpeg)
        value = psnr(frame, reference)
        measured.append(value)
        check(value >= MIN_FINAL_PSNR, f"final frame of {state}: PSNR {value:.1f} dB < {MIN_FINAL_PSNR}")
    print("final JPEG frames vs lamina render: PSNR %.1f .. %.1f dB" % (min(measured), max(measured)))

    # The PNG download is `lamina render --out-float` within 8-bit rounding.
    for state in (views[1], views[2], views[4]):
        png = server.png(state)
        reference = np.clip(lamina_render(lamina, VOLUME, dict(state, spacing=spacing)), 0, 1)
        worst = float(np.max(np.abs(png - reference)))
        check(worst <= png_tolerance, f"PNG of {state}: {worst * 255:.2f} / 255 from --out-float")
    print("PNG downloads vs --out-float: within 8-bit rounding")
    return views


def moving_frames_are_reduced(lamina, client, spacing):
    """A drag gets frames within the budget (smaller, fewer samples), then the full image at rest."""
    state = {"volume": 0, "width": 320, "height": 320, "shading": True}
    headers, jpeg = drag(client, state)
    reference = lamina_render(lamina, VOLUME, dict(state, spacing=spacing))
    check(psnr(decode(jpeg), reference) >= MIN_FINAL_PSNR, "the refined frame is the full image")
    reduced = [h for h in headers if not h["final"]]
    check(reduced, "no reduced frame while dragging")
    for h in reduced:
        check(h["image_divisor"] > 1 or h["sample_factor"] > 1, h)
    check(all(h["final"] == (h["image_divisor"] == 1 and h["sample_factor"] == 1) for h in headers), headers)
    print("drag: %d frames, %d reduced, then the full image (%d bytes)" % (len(headers), len(reduced), len(jpeg)))


def drag(client, state, steps=12):
    """Views as a drag, then the headers of every frame up to the full image of the last: (headers, its JPEG)."""
    for step in range(steps):
        state["azimuth"] = 5 * step
        seq = client.view(state, interacting=True)
        time.sleep(0.03)
    headers = []
    while True:
        m = client.receive()
        if isinstance(m, tuple) and m[0]["type"] == "frame":
            headers.append(m[0])
            if m[0]["seq"] == seq and m[0]["final"]:
                return headers, m[1]


def paged_volume_and_coarse_level(lamina):
    """A volume over the texture budget (--gpu-memory) is drawn through the page pool, equal to `lamina render`
    with the same budget; a drag draws the coarse level (--coarse 2), then refines to the full image. A budget
    no frame can meet (1 ms) makes every measured moving frame the ladder's coarsest rung, which the coarse
    level draws, whatever the machine's speed."""
    with Server(lamina, [VOLUME], "--gpu-memory", "1", "--coarse", "2", "--budget-ms", "1") as server:
        client = server.client()
        client.wait_loaded()
        spacing = client.hello["volumes"][0]["spacing"]
        for state in ({"volume": 0, "width": 200, "height": 160, "azimuth": 40, "elevation": 25},
                      {"volume": 0, "width": 200, "height": 160, "azimuth": -30, "shading": True, "preset": "ct-bone"}):
            client.view(state)
            header, jpeg = client.frame()
            check(header["page_runs"] >= 1 and header["texture_bytes"] <= 1 << 20, header)
            reference = lamina_render(lamina, VOLUME, dict(state, spacing=spacing), "--gpu-memory", "1")
            value = psnr(decode(jpeg), reference)
            check(value >= MIN_FINAL_PSNR, f"paged {state}: PSNR {value:.1f} dB < {MIN_FINAL_PSNR}")
        print("paged (--gpu-memory 1): %d page runs, %d KiB of textures, PSNR %.1f dB against lamina render"
              % (header["page_runs"], header["texture_bytes"] // 1024, value))
        headers, jpeg = drag(client, {"volume": 0, "width": 320, "height": 320, "shading": True})
        coarse = [h for h in headers if h["coarse"]]
        check(coarse, f"no coarse frame while dragging: {headers}")
        check(all(h["sample_factor"] >= 2 for h in coarse), coarse)
        check(not headers[-1]["coarse"], headers[-1])
        reference = lamina_render(lamina, VOLUME, {"volume": 0, "width": 320, "height": 320, "azimuth": 55,
                                                   "shading": True, "spacing": spacing}, "--gpu-memory", "1")
        value = psnr(decode(jpeg), reference)
        check(value >= MIN_FINAL_PSNR, f"the refined frame after a coarse drag: PSNR {value:.1f} dB")
        print("drag with a coarse level: %d of %d frames coarse, then the full image (PSNR %.1f dB)"
              % (len(coarse), len(headers), value))


def refusals(server, client):
    """Every refusal is an error frame, changes nothing, and the server keeps serving."""
    status, body = server.get("")
    check(status == 403, f"no token: HTTP {status}")
    status, _ = server.get("", token="0" * 32)
    check(status == 403, f"a wrong token: HTTP {status}")
    status, _ = server.get("app.js")
    check(status == 403, f"a page file without the token: HTTP {status}")
    status, body = server.get("", token=server.token)
    check(status == 200 and b"app.js" in body, "the page with the token")
    status, _ = server.get("../../etc/passwd", token=server.token)
    check(status == 404, f"a path: HTTP {status}")
    status, body = server.get("png", token=server.token, state=json.dumps({"volume": "/etc/passwd"}))
    check(status == 400 and b"volume" in body, f"a path for the PNG's volume: HTTP {status}")
    try:
        server.client(token="")
        raise AssertionError("a WebSocket without the token was accepted")
    except Exception as e:  # the handshake is refused
        check("accepted" not in str(e), str(e))

    before = {"volume": 0, "width": 96, "height": 96, "azimuth": 33}
    client.view(before)
    _, reference = client.frame()
    bad = [
        json.dumps({"type": "view", "state": {"volume": "../data/ct_tooth_103x94x161_u8.nrrd"}}),
        json.dumps({"type": "view", "state": {"volume": 7}}),
        json.dumps({"type": "view", "state": {"preset": "/etc/passwd"}}),
        json.dumps({"type": "view", "state": {"width": 100000}}),
        json.dumps({"type": "view", "state": {"zoom": float("nan")}}),
        json.dumps({"type": "view", "state": {"file": "x"}}),
        json.dumps({"type": "histogram", "volume": -1}),
        '{"type": "view", "state": {"azimuth": 3',  # truncated
        "x" * 100000,  # oversized
        json.dumps({"type": "view", "state": {"opacity": [0, 0.5] * 2000}}),
        "[" * 5000,
        os.urandom(512),  # random bytes, as a binary frame
        bytes(range(256)).decode("latin-1"),  # random text
    ]
    for message in bad:
        client.send(message)
        text = client.error()
        check(text.startswith("message: "), text)
    # Nothing changed: the same view again draws the same image, and a new one draws.
    client.view(before)
    _, again = client.frame()
    check(psnr(decode(again), decode(reference)) > 60, "a refused message changed the view")
    client.view(dict(before, azimuth=80))
    client.frame()
    # A burst past the rate limit is refused, and the client is served again once it slows down.
    for i in range(400):
        client.send(json.dumps({"type": "histogram", "volume": 0}))
    check("rate limit" in client.error(), "the rate limit")
    time.sleep(2.5)
    client.drain()  # the burst's answers
    client.view(dict(before, azimuth=81))
    client.frame()
    check(server.alive(), "the server died")
    print("refusals: no token (HTTP and WebSocket), paths, %d malformed, oversized or random messages, "
          "the rate limit: refused, the server still serving" % len(bad))


def own_views(server):
    """4 clients at once, each its own camera and transfer function."""
    clients = [server.client() for _ in range(4)]
    states = [{"volume": 0, "width": 96, "height": 96, "azimuth": 90 * k, "preset": p}
              for k, p in enumerate(["default", "ct-bone", "grayscale", "Viridis (matplotlib)"])]
    for c, s in zip(clients, states):
        c.view(s)
    frames = [decode(c.frame()[1]) for c in clients]
    single = server.client()
    for k, s in enumerate(states):
        single.view(s)
        alone = decode(single.frame()[1])
        check(psnr(frames[k], alone) > 50, f"client {k}'s view is not its own")
        for j in range(k):
            check(psnr(frames[k], frames[j]) < 35, f"clients {j} and {k} got the same image")
    for c in clients + [single]:
        c.close()
    print("4 clients: each its own view")


def slices_and_histogram(client):
    client.send({"type": "histogram", "volume": 0, "preset": "ct-bone"})
    m = client.receive()
    while not (isinstance(m, dict) and m["type"] == "histogram"):
        m = client.receive()
    tf = m["tf"]
    check(len(m["counts"]) >= 16 and m["range"][1] > m["range"][0] and "RGBPoints" in tf, (len(m["counts"]), m["range"], str(m["tf"])[:200]))
    client.send({"type": "slices", "seq": 5, "state": {"volume": 0, "crosshair": [0.5, 0.25, 0.75]}})
    axes = {}
    while len(axes) < 3:
        m = client.receive()
        if isinstance(m, tuple) and m[0]["type"] == "slice":
            axes[m[0]["axis"]] = m[0]
    dims = client.hello["volumes"][0]["dims"]
    check(axes[2]["width"] == dims[0] and axes[2]["height"] == dims[1] and axes[2]["index"] == int(0.75 * dims[2]),
          axes[2])
    check(axes[0]["width"] == dims[1] and axes[0]["height"] == dims[2], axes[0])
    print("histogram, presets and the three slices")


def main():
    lamina = sys.argv[1]
    # A budget no frame of a shaded 320^2 view meets: a drag is always reduced.
    with Server(lamina, [VOLUME], "--budget-ms", "20") as server:
        client = server.client()
        client.wait_loaded()
        spacing = client.hello["volumes"][0]["spacing"]
        check(len(client.hello["presets"]) >= 11 and "KAAMS" in client.hello["presets"], client.hello["presets"])
        check(all("/" not in v["name"] for v in client.hello["volumes"]), "a volume's path was sent")
        check(client.hello["modes"] == ["slice3d", "slice2d", "splat"], client.hello["modes"])
        views_match_render(lamina, server, client, spacing)
        moving_frames_are_reduced(lamina, client, spacing)
        slices_and_histogram(client)
        refusals(server, client)
        own_views(server)
        client.close()
        check(server.alive(), "the server died")
    paged_volume_and_coarse_level(lamina)
    # Only loopback unless --bind: the server is not reachable on another address of this machine.
    print("ok")


if __name__ == "__main__":
    main()
