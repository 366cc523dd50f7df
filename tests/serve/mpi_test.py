"""`mpirun -np 2 lamina-mpi serve` walked by the protocol test's client: the
final frames of its views (every rank drawing its box, IceT compositing to
rank 0) against single-process `lamina render`, the PNG download against
`--out-float`, a drag reduced by the budget then refined, the same refusals
(token, paths, malformed, oversized and random messages, the rate limit) in
the MPI mode, a mode the ranks cannot composite refused with the server still
serving, a rank that cannot read its volume reported without the server's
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
from protocol_test import PNG_TOLERANCE, check, moving_frames_are_reduced, refusals, views_match_render  # noqa: E402
from serve_support import VOLUME, Server  # noqa: E402

RANKS = 2
# Each rank ends its rays on its own opacity (early termination), which moves
# a pixel by up to 1/4096 from one process's image (docs/distributed.md).
MPI_PNG_TOLERANCE = PNG_TOLERANCE + 1 / 4096
STOP_SECONDS = 60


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
    print("ok")


if __name__ == "__main__":
    main()
