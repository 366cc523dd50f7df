#!/usr/bin/python3
"""lamina serve's interaction figures (docs/serve.md): event-to-frame latency
p50/p95 while dragging, frames per second, bytes per frame, and the time
from the last event to the full-quality frame at rest, per view size; and
lamina-viewer's frame time while dragging (scripted, on Xvfb) against the
full frame.

    benchmarks/serve_bench.py LAMINA [VOLUME] [--viewer LAMINA_VIEWER] [--seconds S]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "serve"))
from serve_support import Server  # noqa: E402


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


def drag_and_rest(server, size, seconds, shading):
    """Views at 60 Hz for `seconds` (a drag), then one at rest."""
    client = server.client()
    client.wait_loaded()
    state = {"volume": 0, "width": size, "height": size, "shading": shading, "elevation": 20}
    sent = {}
    latencies, sizes = [], []
    done = threading.Event()

    def receive():
        while not done.is_set():
            m = client.receive()
            if isinstance(m, tuple) and m[0]["type"] == "frame" and not m[0]["final"]:
                latencies.append(time.time() - sent[m[0]["seq"]])
                sizes.append(len(m[1]))

    # Warm: the upload and the budget's first measurements.
    client.view(state)
    client.frame()
    reader = threading.Thread(target=receive)
    reader.start()
    end = time.time() + seconds
    azimuth = 0
    while time.time() < end:
        azimuth += 2
        state["azimuth"] = azimuth
        sent[client.seq + 1] = time.time()
        client.view(state, interacting=True)
        time.sleep(1 / 60)
    done.set()
    reader.join()
    # At rest: the last event to the full image.
    state["azimuth"] = azimuth + 1
    start = time.time()
    client.view(state)
    header, jpeg = client.frame()
    rest = time.time() - start
    client.close()
    return {
        "size": size, "shading": shading, "frames": len(latencies), "fps": len(latencies) / seconds,
        "p50_ms": 1000 * percentile(latencies, 50), "p95_ms": 1000 * percentile(latencies, 95),
        "moving_kib": statistics.mean(sizes) / 1024 if sizes else 0, "final_kib": len(jpeg) / 1024,
        "rest_s": rest,
    }


def viewer_drag(viewer, volume, frames=30):
    """lamina-viewer's scripted drag and its full frame, on a private Xvfb display."""
    display = str(90 + os.getpid() % 50)
    xvfb = subprocess.Popen(["Xvfb", ":" + display, "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1)
        env = dict(os.environ, DISPLAY=":" + display)
        out = {}
        for name, extra in (("drag", ["--drag", "2", "--frames", str(frames)]), ("full", ["--frames", "3"])):
            with tempfile.TemporaryDirectory() as folder:
                args = [viewer, volume, "--shading", "--screenshot", os.path.join(folder, "s.png"), *extra]
                r = subprocess.run(args, env=env, capture_output=True, text=True, timeout=900)
                out[name] = r.stdout.strip().splitlines()[-2:] if r.returncode == 0 else r.stderr.strip()
        return out
    finally:
        xvfb.terminate()
        xvfb.wait()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("lamina")
    parser.add_argument("volume", nargs="?", default=os.path.join(ROOT, "data", "ct_engine_256x256x128_u8.vti"))
    parser.add_argument("--viewer")
    parser.add_argument("--seconds", type=float, default=8)
    args = parser.parse_args()
    with Server(args.lamina, [args.volume]) as server:
        print("size  shading  frames  fps   p50 ms  p95 ms  moving KiB  final KiB  rest s")
        for size in (512, 1024):
            for shading in (False, True):
                r = drag_and_rest(server, size, args.seconds, shading)
                print(f"{r['size']:<5} {str(r['shading']):<8} {r['frames']:<7} {r['fps']:<5.1f} {r['p50_ms']:<7.0f} "
                      f"{r['p95_ms']:<7.0f} {r['moving_kib']:<11.1f} {r['final_kib']:<10.1f} {r['rest_s']:.2f}")
    if args.viewer:
        for name, lines in viewer_drag(args.viewer, args.volume).items():
            print(f"viewer {name}: {lines}")


if __name__ == "__main__":
    main()
