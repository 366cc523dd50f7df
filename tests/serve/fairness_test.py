"""A client that reads slowly does not slow the others: three clients drag
(each sends a view, waits for its frame, sends the next) in rounds that
alternate between alone and with a fourth client that sends views and never
reads (a 4 KiB receive buffer). A server that waited on the slow client would
stall the others to almost no frames; one that drops its frames keeps them at
their rate. The median over the rounds of (rate with) / (rate alone, the
rounds either side) must stay above 0.5: far from a stall, and clear of the
noise of a shared 2-core machine. The benchmark prints the ratio of longer
runs. About 20 s.

    fairness_test.py LAMINA
(--seconds S: each round's length, default 1.5; --rounds N, default 3.)
"""
import json
import os
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_support import VOLUME, Server  # noqa: E402

MIN_RATIO = 0.5


def drag(client, seconds, offset, counts, index):
    """Views one after another for `seconds`, each once its frame came; counts the frames."""
    end = time.time() + seconds
    frames = 0
    azimuth = offset
    while time.time() < end:
        azimuth += 3
        seq = client.view({"volume": 0, "width": 256, "height": 256, "azimuth": azimuth}, interacting=True)
        client.frame(seq, final=False)
        frames += 1
    counts[index] = frames / seconds


def phase(clients, seconds):
    counts = [0.0] * len(clients)
    threads = [threading.Thread(target=drag, args=(c, seconds, 90 * k, counts, k)) for k, c in enumerate(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return sum(counts)


def slow_client(server, stop):
    """Sends a view 30 times a second and reads nothing."""
    c = server.client(sockopt=((socket.SOL_SOCKET, socket.SO_RCVBUF, 4096),))
    k = 0
    while not stop.is_set():
        k += 1
        c.send(json.dumps({"type": "view", "seq": k, "interacting": True,
                           "state": {"volume": 0, "width": 512, "height": 512, "azimuth": k}}))
        time.sleep(1 / 30)
    c.ws.sock.close()


def main():
    lamina = sys.argv[1]
    seconds = float(sys.argv[sys.argv.index("--seconds") + 1]) if "--seconds" in sys.argv else 1.5
    rounds = int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv else 3
    with Server(lamina, [VOLUME]) as server:
        clients = [server.client() for _ in range(3)]
        clients[0].wait_loaded()
        phase(clients, 1.0)  # warm: the texture uploaded, the budgets measured
        alone = [phase(clients, seconds)]
        with_slow = []
        for _ in range(rounds):
            stop = threading.Event()
            slow = threading.Thread(target=slow_client, args=(server, stop))
            slow.start()
            time.sleep(1)  # until the slow client's socket buffers are full and its frames stop
            with_slow.append(phase(clients, seconds))
            stop.set()
            slow.join()
            alone.append(phase(clients, seconds))
        ratios = sorted(w / ((a + b) / 2) for w, a, b in zip(with_slow, alone, alone[1:]))
        ratio = ratios[len(ratios) // 2]
        print("3 dragging clients, frames/s alone: " + ", ".join(f"{a:.1f}" for a in alone)
              + "; with a client that does not read: " + ", ".join(f"{w:.1f}" for w in with_slow)
              + f"; median ratio {ratio:.2f}x")
        for c in clients:
            c.close()
        assert server.alive(), "the server died"
        assert ratio >= MIN_RATIO, f"the slow client slowed the others to {ratio:.2f}x"
    print("ok")


if __name__ == "__main__":
    main()
