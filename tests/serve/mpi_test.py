"""`mpirun -np 2 lamina-mpi serve` walked by the protocol test's client: the
final frames of its views (every rank drawing its box, IceT compositing to
rank 0) against single-process `lamina render`, the PNG download against
`--out-float`, a drag reduced by the budget then refined, the same refusals
(token, paths, malformed, oversized and random messages, the rate limit) in
the MPI mode, a mode the ranks cannot composite refused with the server still
serving, a drag drawn from each rank's part of the coarse level (its last
moving frame against single-process `lamina serve`'s of the same view and
rung) and refined to the full image, a rank that cannot read its volume reported without the server's
folders, and a clean stop: SIGTERM to rank 0 ends every rank and mpirun with
status 0 (bounded by timeouts, so a hung rank fails the test instead of hanging it).

    mpi_test.py LAMINA LAMINA_MPI MPIEXEC
"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from protocol_test import (MIN_FINAL_PSNR, PNG_TOLERANCE, check, drag, moving_frames_are_reduced,  # noqa: E402
                           refusals, views_match_render)
from serve_support import VOLUME, Server, decode, lamina_render, psnr  # noqa: E402

RANKS = 2
# Each rank ends its rays on its own opacity (early termination), which moves
# a pixel by up to 1/4096 from one process's image (docs/distributed.md).
MPI_PNG_TOLERANCE = PNG_TOLERANCE + 1 / 4096
STOP_SECONDS = 60
# The last moving frame (the coarse level, 1/8 of the image, JPEG q75) of the
# ranks against one process's: a rank's coarse part without its ghost voxels,
# or drawn where it does not belong, leaves seams far below this.
MIN_COARSE_PSNR = 30.0


def rank_processes(mpirun_pid):
    """{rank: pid} of the processes mpirun started (their environment names their rank)."""
    ranks = {}
    children = subprocess.run(["pgrep", "-P", str(mpirun_pid)], capture_output=True, text=True).stdout.split()
    for pid in children:
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                env = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v)
        except OSError:
            continue
        if b"OMPI_COMM_WORLD_RANK" in env:
            ranks[int(env[b"OMPI_COMM_WORLD_RANK"])] = int(pid)
    return ranks


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie has ended; only its parent has not reaped it yet.
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split(")")[-1].split()[0] != "Z"


def refuses_other_modes(client):
    client.view({"volume": 0, "width": 64, "height": 64, "mode": "splat"})
    text = client.error()
    check("slice3d" in text, text)
    client.view({"volume": 0, "width": 64, "height": 64, "azimuth": 10})
    client.frame()
    print("splat refused with an error frame; the ranks still serve")


def a_rank_that_fails(server, copy):
    """Volume 1 is deleted once rank 0 has loaded it: rank 1, reading it for its first view, fails. The client
    gets an error frame naming the rank and the file, never the server's folder, and every rank goes on serving."""
    client = server.client()  # its hello tells whether rank 0 has loaded volume 1
    client.wait_loaded(1)
    os.remove(copy)
    client.view({"volume": 1, "width": 64, "height": 64})
    text = client.error()
    check(text.startswith("rank 1: ") and os.path.basename(copy) in text, text)
    check(os.path.dirname(copy) not in text, f"a folder reached the client: {text}")
    client.view({"volume": 0, "width": 64, "height": 64, "azimuth": 20})
    client.frame()
    client.close()
    print(f"a rank that cannot read its volume: '{text}', the ranks still serving")


def coarse_drag(lamina, launcher):
    """With --coarse 2 and a budget no frame meets (1 ms: every measured frame of a changed view is the ladder's
    coarsest rung, a coarse one), a drag under mpirun draws each rank's part of the coarse level, then refines to
    the full image: the rest frame is single-process `lamina render`'s within the bounds of one process; the first
    frame of the next view (the coarsest rung) is single-process `lamina serve`'s of the same view and rung."""
    state = {"volume": 0, "width": 320, "height": 320, "shading": True}
    runs = []
    for command in (launcher, None):
        with Server(lamina, [VOLUME], "--coarse", "2", "--budget-ms", "1", launcher=command) as server:
            client = server.client()
            client.wait_loaded()
            spacing = client.hello["volumes"][0]["spacing"]
            headers, jpeg = drag(client, dict(state))
            client.view(dict(state, azimuth=30, elevation=15))
            runs.append((headers, jpeg, client.frame(final=False)))
            client.close()
    (headers, jpeg, (moved, moved_jpeg)), (_, _, (single, single_jpeg)) = runs
    coarse = [h for h in headers if h["coarse"]]
    check(coarse, f"no coarse frame while dragging under mpirun: {headers}")
    check(all(h["sample_factor"] >= 2 and not h["final"] for h in coarse), coarse)
    check(not headers[-1]["coarse"] and headers[-1]["final"], headers[-1])
    # Drawn from rank 0's part of the coarse level (1/8 of the voxels), not from its full-resolution box.
    check(all(0 < h["texture_bytes"] < headers[-1]["texture_bytes"] / 3 for h in coarse),
          [(h["texture_bytes"], headers[-1]["texture_bytes"]) for h in coarse])
    reference = lamina_render(lamina, VOLUME, dict(state, azimuth=55, spacing=spacing))
    value = psnr(decode(jpeg), reference)
    check(value >= MIN_FINAL_PSNR, f"the refined frame after a coarse drag under mpirun: PSNR {value:.1f} dB")
    rung = ("image_divisor", "sample_factor", "coarse")
    check(moved["coarse"] and all(moved[k] == single[k] for k in rung), f"{moved} against one process's {single}")
    coarse_value = psnr(decode(moved_jpeg), decode(single_jpeg))
    check(coarse_value >= MIN_COARSE_PSNR, f"a coarse frame under mpirun against one process's: {coarse_value:.1f} dB")
    print("drag under mpirun: %d of %d frames from the coarse level (against one process's: PSNR %.1f dB), "
          "then the full image (PSNR %.1f dB)" % (len(coarse), len(headers), coarse_value, value))


def stops_cleanly(server):
    ranks = rank_processes(server.process.pid)
    check(sorted(ranks) == list(range(RANKS)), f"mpirun's ranks: {ranks}")
    os.kill(ranks[0], signal.SIGTERM)
    try:
        code = server.process.wait(STOP_SECONDS)
    except subprocess.TimeoutExpired:
        hung = [r for r, pid in ranks.items() if alive(pid)]
        server.process.kill()
        for pid in ranks.values():
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        raise AssertionError(f"ranks {hung} still running {STOP_SECONDS} s after SIGTERM to rank 0")
    stderr = server.process.stderr.read()
    check(code == 0, f"mpirun exited {code}: {stderr}")
    check("stopped (SIGTERM)" in stderr, stderr)
    deadline = time.time() + 10
    while any(alive(pid) for pid in ranks.values()) and time.time() < deadline:
        time.sleep(0.1)
    check(not any(alive(pid) for pid in ranks.values()), "a rank outlived mpirun")
    print(f"SIGTERM to rank 0: all {RANKS} ranks and mpirun exited 0")


def main():
    lamina, lamina_mpi, mpiexec = sys.argv[1:4]
    os.environ.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    launcher = [mpiexec, "-q", "--oversubscribe", "--bind-to", "none", "-np", str(RANKS), lamina_mpi, "serve"]
    # A budget no frame of a shaded 320^2 view meets: a drag is always reduced.
    folder = tempfile.TemporaryDirectory()
    copy = os.path.join(folder.name, "deleted_" + os.path.basename(VOLUME))
    shutil.copyfile(VOLUME, copy)
    with folder, Server(lamina, [VOLUME, copy], "--budget-ms", "20", launcher=launcher) as server:
        check(server.url.startswith("http://127.0.0.1:"), server.url)
        client = server.client()
        client.wait_loaded()
        spacing = client.hello["volumes"][0]["spacing"]
        check(client.hello["modes"] == ["slice3d"], client.hello["modes"])
        views_match_render(lamina, server, client, spacing, MPI_PNG_TOLERANCE)
        moving_frames_are_reduced(lamina, client, spacing)
        refusals(server, client)
        refuses_other_modes(client)
        a_rank_that_fails(server, copy)
        client.close()
        stops_cleanly(server)
    coarse_drag(lamina, launcher)
    print("ok")


if __name__ == "__main__":
    main()
