# Renderer lifetime: uploads kept across calls, memory flat over many renders and renderers,
# the GIL released while rendering, a clean interpreter exit.
import gc
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lamina


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def test_volumes_are_kept_while_alive(renderer):
    gc.collect()  # volumes of earlier tests that exception tracebacks kept in reference cycles
    renderer.render(lamina.read_volume("phantom:box"), width=8, height=8)  # a temporary: dropped on the next call
    a = lamina.read_volume("phantom:blob")
    b = lamina.Volume(np.arange(4 * 5 * 6, dtype=np.uint16).reshape(4, 5, 6))
    renderer.render(a, width=16, height=16)
    renderer.render(a, width=16, height=16, azimuth=40)
    assert renderer.volumes_held == 1
    renderer.render(b, width=16, height=16)
    assert renderer.volumes_held == 2
    del b
    gc.collect()
    renderer.render(a, width=16, height=16)
    assert renderer.volumes_held == 1


def test_two_hundred_renders_keep_memory_flat(renderer):
    volume = lamina.read_volume("phantom:marschner-lobb")
    tf = lamina.transfer_function("iso", volume)
    for i in range(20):
        renderer.render(volume, tf, width=64, height=64, azimuth=i, shading=True)
    before = rss_mb()
    for i in range(200):
        image = renderer.render(volume, tf, width=64, height=64, azimuth=3 * i, shading=i % 2 == 0)
    grown = rss_mb() - before
    print(f"200 renders: RSS {before:.1f} MB -> {before + grown:.1f} MB")
    assert image[..., 3].max() > 0
    assert grown < 8, f"RSS grew {grown:.1f} MB over 200 renders"


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_renderers_created_and_dropped_in_a_loop(backend):
    volume = lamina.read_volume("phantom:blob")

    def cycle():
        r = lamina.Renderer(backend)
        image = r.render(volume, width=32, height=32)
        assert r.backend == backend and image[..., 3].max() > 0
        del r
        gc.collect()

    for _ in range(3):
        cycle()
    before = rss_mb()
    for _ in range(20):
        cycle()
    grown = rss_mb() - before
    print(f"20 {backend} renderers: RSS {before:.1f} MB -> {before + grown:.1f} MB")
    assert grown < 30, f"RSS grew {grown:.1f} MB over 20 renderers"


def test_gil_is_released_while_rendering():
    volume = lamina.read_volume("phantom:marschner-lobb")
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        lamina.reference(volume, "iso", width=160, height=160, shading=True)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    started.wait()
    count, t0 = 0, time.perf_counter()
    while not done.is_set():
        count += 1
    elapsed = time.perf_counter() - t0
    thread.join()
    print(f"main thread ran {count} iterations during a {elapsed * 1000:.0f} ms render")
    assert elapsed > 0.05 and count > 1000


def test_renders_from_threads(renderer):
    volume = lamina.read_volume("phantom:blob")
    expected = renderer.render(volume, width=24, height=24)
    results = []

    def work():
        results.append(renderer.render(volume, width=24, height=24))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4 and all(np.array_equal(r, expected) for r in results)


@pytest.mark.parametrize("how", ["open", "closed", "both-backends", "one-call"])
def test_interpreter_exits_cleanly(how):
    script = {
        "open": "r = lamina.Renderer(); r.render(v, width=16, height=16)",
        "closed": "r = lamina.Renderer(); r.render(v, width=16, height=16); r.close()",
        "both-backends": "a = lamina.Renderer('egl'); b = lamina.Renderer('osmesa'); "
                         "a.render(v, width=16, height=16); b.render(v, width=16, height=16)",
        "one-call": "lamina.render(v, width=16, height=16, backend='osmesa'); lamina.render(v, width=16, height=16)",
    }[how]
    code = f"import lamina; v = lamina.read_volume('phantom:blob'); {script}; print('ok')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                            env={**__import__("os").environ})
    assert result.returncode == 0, result.stderr
    assert result.stdout == "ok\n" and result.stderr == ""
