#!/usr/bin/python3
"""lamina serve's interaction figures, written as docs/bench/serve.md:

- event-to-frame latency p50/p95 while dragging (views at 60 Hz), frames per
  second, bytes per frame moving and final, and the time from the last event
  to the full-quality frame at rest, at 512^2 and 1024^2: on the engine
  (256x256x128) and on a 1024^3 volume drawn through the page pool
  (--gpu-memory), by `lamina serve` and by `mpirun -np 4 lamina-mpi serve`;
- 3 dragging clients beside a 4th that never reads, against the same 3 alone
  (phases of 60 s: alone, beside it, alone), as a ratio of their frame rates;
- lamina-viewer's frame time while dragging a 768^3 shaded volume (scripted, on
  Xvfb), its full frame, and the full frame against `lamina render`.

The 1024^3 and 768^3 volumes are the engine resampled (trilinear) to that
size, written to a temporary folder under /tmp at run time and removed.

    benchmarks/serve_bench.py LAMINA [--mpi LAMINA_MPI] [--viewer LAMINA_VIEWER]
        [--seconds S] [--fair-seconds S] [--skip-large] [--markdown docs/bench/serve.md]
"""
import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "serve"))
from fairness_test import phase, slow_client  # noqa: E402
from serve_support import Server, decode, psnr  # noqa: E402

ENGINE = os.path.join(ROOT, "data", "ct_engine_256x256x128_u8.vti")
# The full frame of a 1024^3 volume on a software rasteriser takes minutes.
FRAME_TIMEOUT = 1800


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


def engine_voxels():
    """The engine's voxels as a (z, y, x) uint8 array, read with VTK."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader
    reader = vtkXMLImageDataReader()
    reader.SetFileName(ENGINE)
    reader.Update()
    image = reader.GetOutput()
    nx, ny, nz = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(nz, ny, nx), image.GetSpacing()


def linear_weights(n_in, n_out):
    """Output sample k at input coordinate k (n_in - 1) / (n_out - 1): its lower neighbour and weight."""
    import numpy as np
    x = np.arange(n_out, dtype=np.float64) * (n_in - 1) / (n_out - 1)
    lower = np.minimum(np.floor(x).astype(np.int64), n_in - 2)
    return lower, (x - lower).astype(np.float32)


def resampled_engine(folder, side):
    """The engine resampled (trilinear, the same box) to side^3 as a raw NRRD in `folder`; its path."""
    import numpy as np
    voxels, spacing = engine_voxels()
    nz, ny, nx = voxels.shape
    path = os.path.join(folder, f"engine_{side}.nrrd")
    new_spacing = [spacing[a] * ((nx, ny, nz)[a] - 1) / (side - 1) for a in range(3)]
    (z0, wz), (y0, wy), (x0, wx) = (linear_weights(n, side) for n in (nz, ny, nx))
    source = voxels.astype(np.float32)
    with open(path, "wb") as f:
        f.write(("NRRD0004\ntype: uint8\ndimension: 3\nsizes: %d %d %d\nspacings: %r %r %r\nencoding: raw\n\n"
                 % (side, side, side, *new_spacing)).encode())
        # One output z-slice at a time, axis by axis: nothing larger than a slice is held.
        for k in range(side):
            plane = (1 - wz[k]) * source[z0[k]] + wz[k] * source[z0[k] + 1]
            rows = (1 - wy)[:, None] * plane[y0] + wy[:, None] * plane[y0 + 1]
            out = (1 - wx)[None, :] * rows[:, x0] + wx[None, :] * rows[:, x0 + 1]
            f.write(np.rint(out).astype(np.uint8).tobytes())
    return path


def drag_and_rest(server, size, seconds, shading):
    """Views at 60 Hz for `seconds` (a drag), then one at rest."""
    client = server.client(timeout=FRAME_TIMEOUT)
    client.wait_loaded(timeout=FRAME_TIMEOUT)
    state = {"volume": 0, "width": size, "height": size, "shading": shading, "elevation": 20}
    sent = {}
    latencies, sizes, coarse = [], [], []
    done = threading.Event()
    rest = {}

    def receive():
        """Frames while moving, until the full frame of the view at rest."""
        while True:
            m = client.receive()
            if not (isinstance(m, tuple) and m[0]["type"] == "frame"):
                continue
            header = m[0]
            if header["seq"] == rest.get("seq") and header["final"]:
                rest["at"], rest["jpeg"] = time.time(), m[1]
                return
            if not done.is_set() and not header["final"]:
                latencies.append(time.time() - sent[header["seq"]])
                sizes.append(len(m[1]))
                coarse.append(header["coarse"])

    # Warm: the upload and the budget's first measurements.
    client.view(state)
    client.frame(timeout=FRAME_TIMEOUT)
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
    # At rest: the last event to the full image.
    state["azimuth"] = azimuth + 1
    rest["seq"] = client.seq + 1
    start = time.time()
    client.view(state)
    reader.join()
    jpeg = rest["jpeg"]
    rest_s = rest["at"] - start
    client.close()
    return {
        "size": size, "shading": shading, "frames": len(latencies), "fps": len(latencies) / seconds,
        "p50_ms": 1000 * percentile(latencies, 50) if latencies else float("nan"),
        "p95_ms": 1000 * percentile(latencies, 95) if latencies else float("nan"),
        "moving_kib": statistics.mean(sizes) / 1024 if sizes else 0, "final_kib": len(jpeg) / 1024,
        "rest_s": rest_s, "coarse_pct": 100 * sum(coarse) / len(coarse) if coarse else 0,
    }


def peak_resident_mib(pid):
    """The peak resident memory of `pid` and, for mpirun, of the ranks it started (the largest), in MiB."""
    pids = [pid] + [int(p) for p in subprocess.run(["pgrep", "-P", str(pid)], capture_output=True,
                                                     text=True).stdout.split()]
    peak = 0
    for p in pids:
        try:
            with open(f"/proc/{p}/status") as f:
                for line in f:
                    if line.startswith("VmHWM:"):
                        peak = max(peak, int(line.split()[1]) // 1024)
        except OSError:
            pass
    return peak


def interaction_rows(launcher, volume, name, processes, sizes, shadings, seconds, flags):
    rows = []
    started = time.time()
    with Server(None, [volume], *flags, timeout=FRAME_TIMEOUT, launcher=launcher) as server:
        loaded = server.client(timeout=FRAME_TIMEOUT)
        loaded.wait_loaded(timeout=FRAME_TIMEOUT)
        loaded.close()
        load_s = time.time() - started
        for size in sizes:
            for shading in shadings:
                r = drag_and_rest(server, size, seconds, shading)
                r.update(volume=name, processes=processes, load_s=load_s,
                         peak_mib=peak_resident_mib(server.process.pid), started=datetime.datetime.now(datetime.timezone.utc).isoformat())
                print(json.dumps(r), flush=True)
                rows.append(r)
    return rows


def slow_reader(lamina, seconds):
    """3 clients dragging alone, beside a 4th that never reads, and alone again."""
    with Server(lamina, [os.path.join(ROOT, "data", "ct_tooth_103x94x161_u8.nrrd")]) as server:
        clients = [server.client() for _ in range(3)]
        clients[0].wait_loaded()
        phase(clients, 2.0)  # warm
        before = phase(clients, seconds)
        stop = threading.Event()
        slow = threading.Thread(target=slow_client, args=(server, stop))
        slow.start()
        time.sleep(1)
        beside = phase(clients, seconds)
        stop.set()
        slow.join()
        after = phase(clients, seconds)
        for c in clients:
            c.close()
    return {"alone_before": before, "beside": beside, "alone_after": after,
            "ratio": beside / ((before + after) / 2), "seconds": seconds}


def viewer_drag(viewer, lamina, volume, frames=20):
    """lamina-viewer's scripted drag and full frame on a private Xvfb display, and the full frame against lamina render."""
    display = str(90 + os.getpid() % 50)
    xvfb = subprocess.Popen(["Xvfb", ":" + display, "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = {}
    try:
        time.sleep(1)
        env = dict(os.environ, DISPLAY=":" + display)
        with tempfile.TemporaryDirectory() as folder:
            for name, extra in (("drag", ["--drag", "2", "--frames", str(frames)]), ("full", ["--frames", "3"])):
                shot = os.path.join(folder, name + ".png")
                args = [viewer, volume, "--shading", "--no-planes", "--screenshot", shot, *extra]
                start = time.time()
                r = subprocess.run(args, env=env, capture_output=True, text=True, timeout=FRAME_TIMEOUT)
                said = [line for line in r.stdout.splitlines() if line.startswith("lamina-viewer:")]
                out[name] = {"lines": said if r.returncode == 0 else [r.stderr.strip()],
                             "seconds": time.time() - start}
            reference = os.path.join(folder, "render.pfm")
            r = subprocess.run([lamina, "render", volume, "--shading", "--width", "720", "--height", "720",
                                "--out", os.path.join(folder, "render.png"), "--out-float", reference],
                               capture_output=True, text=True, timeout=FRAME_TIMEOUT)
            if r.returncode == 0 and os.path.exists(os.path.join(folder, "full.png")):
                from serve_support import read_pfm
                with open(os.path.join(folder, "full.png"), "rb") as f:
                    full = decode(f.read())[:720, :720]
                out["full_vs_render_psnr"] = psnr(full, read_pfm(reference))
            else:
                out["full_vs_render_psnr"] = None
                out["render_error"] = r.stderr.strip()
    finally:
        xvfb.terminate()
        xvfb.wait()
    return out


def markdown(args, rows, fair, viewer, started):
    load = os.getloadavg()
    lines = [
        "# lamina serve: measured",
        "",
        "Generated by `benchmarks/serve_bench.py` (do not edit by hand); "
        f"{started:%Y-%m-%d %H:%M} UTC, {os.cpu_count()} CPUs ({platform.processor() or platform.machine()}), "
        f"Mesa llvmpipe, load average {load[0]:.1f} at the end: a machine shared with other jobs, so absolute "
        "times are several times an idle machine's; compare rows of one run.",
        "",
        "## Dragging and rest",
        "",
        f"A client sends a view every 1/60 s for {args.seconds:g} s (a drag: the interaction budget, 100 ms, picks "
        "each frame's quality), then one view at rest. Latency: from a view's message to its frame's arrival, for "
        "the frames drawn while moving. Rest: from the last view to its full-quality frame (JPEG q95 4:4:4). "
        "1024^3: the engine resampled, 1 GiB, drawn through the page pool (`--gpu-memory` per process below "
        "its size); its coarse level (1/4) draws the budget's coarse rungs, in one process and on the ranks "
        "(each rank its part). coarse: the share of the moving frames drawn from it. The engine (2^23 voxels) "
        "has no coarse level. On a 2-core machine the 4 ranks share 2 cores (`--oversubscribe`).",
        "",
    ]
    peaks = all("peak_mib" in r for r in rows)
    coarse = all("coarse_pct" in r for r in rows)
    lines += [
        "| volume | processes | view | shading | frames/s | latency p50 | p95 |" + (" coarse |" if coarse else "")
        + " KiB/frame moving | KiB final | to full at rest | load |" + (" peak RSS |" if peaks else ""),
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if peaks else "")
        + (" --- |" if coarse else ""),
    ]
    for r in rows:
        lines.append(f"| {r['volume']} | {r['processes']} | {r['size']}^2 | {'on' if r['shading'] else 'off'} | "
                     f"{r['fps']:.1f} | {r['p50_ms']:.0f} ms | {r['p95_ms']:.0f} ms |"
                     + (f" {r['coarse_pct']:.0f}% |" if coarse else "")
                     + f" {r['moving_kib']:.1f} | {r['final_kib']:.0f} | {r['rest_s']:.1f} s | {r['load_s']:.0f} s |"
                     + (f" {r['peak_mib']} MiB |" if peaks else ""))
    lines += ["", "load: from the server's start to the volume loaded (read, histogram, coarse level)."
              + (" Peak RSS: the server's (with 4 ranks: the largest rank's) peak resident memory so far, mapped "
                 "file pages included." if peaks else ""), ""]
    if fair:
        lines += [
            "## A client that does not read",
            "",
            f"3 clients drag (each sends a view, waits for its frame, sends the next) for {fair['seconds']:g} s "
            "alone, then beside a 4th client that sends views 30 times a second and never reads (a 4 KiB receive "
            f"buffer), then alone again (the tooth, 256^2): their frames per second together.",
            "",
            "| alone | beside the slow reader | alone again | ratio |",
            "| --- | --- | --- | --- |",
            f"| {fair['alone_before']:.1f} | {fair['beside']:.1f} | {fair['alone_after']:.1f} | "
            f"{fair['ratio']:.2f}x |",
            "",
        ]
    if viewer:
        drag = viewer.get("drag", {}).get("lines", [])
        full = viewer.get("full", {}).get("lines", [])
        lines += [
            "## lamina-viewer, 768^3 shaded",
            "",
            "The engine resampled to 768^3, `lamina-viewer VOLUME --shading --no-planes --drag 2 --frames 20` "
            "(720x720, the budget 100 ms, the coarse level 1/4 for its coarse rungs) on Xvfb, and the same "
            "without --drag (the full frame, where refinement ends):",
            "",
            "```",
            *drag,
            *full,
            "```",
            "",
        ]
        if viewer.get("full_vs_render_psnr") is not None:
            lines.append(f"The viewer's full frame against `lamina render --shading --width 720 --height 720`: "
                         f"PSNR {viewer['full_vs_render_psnr']:.1f} dB.")
        else:
            lines.append("`lamina render` of the same view failed: " + viewer.get("render_error", ""))
        lines.append("")
    return "\n".join(lines)


def write_from_log(args, started):
    rows, fair, viewer = [], None, None
    with open(args.from_log) as f:
        for line in f:
            if not line.startswith("{"):
                continue
            record = json.loads(line)
            if "size" in record:
                rows.append(record)
            elif "ratio" in record:
                fair = record
            elif "drag" in record:
                viewer = record
                for run in ("drag", "full"):
                    run_lines = viewer.get(run, {}).get("lines", [])
                    viewer[run]["lines"] = [x for x in run_lines if x.startswith("lamina-viewer:")]
    if rows and "started" in rows[0]:
        started = datetime.datetime.fromisoformat(rows[0]["started"])
    elif args.started:
        started = datetime.datetime.fromisoformat(args.started)
    with open(args.markdown, "w") as f:
        f.write(markdown(args, rows, fair, viewer, started))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("lamina")
    parser.add_argument("--mpi", help="lamina-mpi, for the 4-rank rows")
    parser.add_argument("--mpiexec", default=shutil.which("mpirun") or "mpirun")
    parser.add_argument("--ranks", type=int, default=4)
    parser.add_argument("--viewer")
    parser.add_argument("--seconds", type=float, default=6)
    parser.add_argument("--fair-seconds", type=float, default=60)
    parser.add_argument("--skip-large", action="store_true", help="no 1024^3 rows")
    parser.add_argument("--markdown", default=os.path.join(ROOT, "docs", "bench", "serve.md"))
    parser.add_argument("--from-log", help="write the markdown from the JSON lines a run printed, without running")
    parser.add_argument("--started", help="with --from-log: when that run started (ISO 8601, UTC)")
    args = parser.parse_args()
    started = datetime.datetime.now(datetime.timezone.utc)
    if args.from_log:
        write_from_log(args, started)
        return
    os.environ.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    single = [args.lamina, "serve"]
    ranks = ([args.mpiexec, "-q", "--oversubscribe", "--bind-to", "none", "-np", str(args.ranks), args.mpi, "serve"]
             if args.mpi else None)
    rows = []
    rows += interaction_rows(single, ENGINE, "engine 256x256x128", 1, (512, 1024), (False, True), args.seconds, [])
    if ranks:
        rows += interaction_rows(ranks, ENGINE, "engine 256x256x128", args.ranks, (512, 1024), (False, True),
                                 args.seconds, [])
    viewer = None
    with tempfile.TemporaryDirectory(dir="/tmp", prefix="lamina-serve-bench-") as folder:
        if not args.skip_large:
            large = resampled_engine(folder, 1024)
            rows += interaction_rows(single, large, "engine 1024^3", 1, (512, 1024), (False,), args.seconds,
                                     ["--gpu-memory", "512"])
            if ranks:
                rows += interaction_rows(ranks, large, "engine 1024^3", args.ranks, (512, 1024), (False,),
                                         args.seconds, ["--gpu-memory", "128"])
            os.remove(large)
        if args.viewer:
            viewer = viewer_drag(args.viewer, args.lamina, resampled_engine(folder, 768))
            print(json.dumps(viewer), flush=True)
    fair = slow_reader(args.lamina, args.fair_seconds) if args.fair_seconds > 0 else None
    print(json.dumps(fair), flush=True)
    text = markdown(args, rows, fair, viewer, started)
    os.makedirs(os.path.dirname(args.markdown), exist_ok=True)
    with open(args.markdown, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
