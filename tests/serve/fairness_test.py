"""A client that reads slowly does not slow the others: three clients drag
(each sends a view, waits for its frame, sends the next) alone, then with a
fourth that sends views and never reads (a 4 KiB receive buffer), then
alone again. The others' frame rate with the slow client must stay within
20% of their rate without it. About 20 s.

    fairness_test.py LAMINA
(--seconds S: each phase's length, default 4; the benchmark runs it longer.)
"""
import json
import os
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_support import VOLUME, Server  # noqa: E402

MAX_SLOWDOWN = 0.20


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
    seconds = float(sys.argv[sys.argv.index("--seconds") + 1]) if "--seconds" in sys.argv else 4.0
    with Server(lamina, [VOLUME]) as server:
        clients = [server.client() for _ in range(3)]
        clients[0].wait_loaded()
        phase(clients, 1.0)  # warm: the texture uploaded, the budgets measured
        alone = [phase(clients, seconds)]
        stop = threading.Event()
        slow = threading.Thread(target=slow_client, args=(server, stop))
        slow.start()
        time.sleep(2)  # until the slow client's socket buffers are full and its frames stop
        with_slow = phase(clients, seconds)
        stop.set()
        slow.join()
        alone.append(phase(clients, seconds))
        baseline = sum(alone) / len(alone)
        ratio = with_slow / baseline
        print(f"3 dragging clients: {alone[0]:.1f}, {alone[1]:.1f} frames/s alone, {with_slow:.1f} with a client "
              f"that does not read: {ratio:.2f}x")
        for c in clients:
            c.close()
        assert server.alive(), "the server died"
        assert ratio >= 1 - MAX_SLOWDOWN, f"the slow client slowed the others to {ratio:.2f}x"
    print("ok")


if __name__ == "__main__":
    main()
