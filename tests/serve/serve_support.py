"""What the `lamina serve` tests share: starting and stopping a server on
loopback, a WebSocket client of its protocol (src/serve/protocol.h), images
and their PSNR, and `lamina render` with the same parameters."""
import json
import os
import select
import signal
import socket
import struct
import subprocess
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request

import numpy as np
import websocket
from PIL import Image

SOURCE = os.environ.get("LAMINA_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
VOLUME = os.path.join(SOURCE, "data", "ct_tooth_103x94x161_u8.nrrd")
PRESETS = os.path.join(SOURCE, "tests", "data", "paraview_sample_presets.json")


class Server:
    """`lamina serve` on 127.0.0.1 and a free port, stopped by stop() (or the with-block).
    `launcher`: the command before VOLUME... instead of `LAMINA serve` (mpirun ... lamina-mpi serve)."""

    def __init__(self, lamina, volumes, *flags, timeout=60, launcher=None):
        command = launcher or [lamina, "serve"]
        self.process = subprocess.Popen([*command, *volumes, "--port", "0", "--presets", PRESETS, *flags],
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + timeout
        line = ""
        while time.time() < deadline and "http://" not in line:
            ready, _, _ = select.select([self.process.stdout], [], [], max(0.0, deadline - time.time()))
            if not ready or self.process.poll() is not None:
                break
            line = self.process.stdout.readline()
        if "http://" not in line:
            self.stop()
            raise RuntimeError("lamina serve printed no URL: " + line + self.process.stderr.read())
        self.url = line.split()[-1]
        parts = urllib.parse.urlsplit(self.url)
        assert parts.hostname == "127.0.0.1", self.url
        self.base = f"http://{parts.netloc}/"
        self.token = urllib.parse.parse_qs(parts.query)["token"][0]
        assert len(self.token) == 32, self.token

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()

    def alive(self):
        return self.process.poll() is None

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        for stream in (self.process.stdout, self.process.stderr):
            if stream:
                stream.close()
        return self.process.returncode

    def get(self, path, **query):
        """(status, body) of an HTTP GET."""
        url = self.base + path + ("?" + urllib.parse.urlencode(query) if query else "")
        try:
            with urllib.request.urlopen(url, timeout=120) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def png(self, state):
        status, body = self.get("png", token=self.token, state=json.dumps(state))
        assert status == 200, (status, body[:200])
        return decode(body)

    def client(self, token=None, **options):
        return Client(self.base.replace("http://", "ws://") + "ws?token=" + (self.token if token is None else token),
                      **options)


class Client:
    """One WebSocket connection; messages are JSON (text) or (header, image bytes) (binary)."""

    def __init__(self, url, sockopt=(), timeout=60):
        self.ws = websocket.create_connection(url, timeout=timeout, sockopt=sockopt)
        self.seq = 0
        self.hello = self.receive()
        assert self.hello["type"] == "hello", self.hello

    def close(self):
        self.ws.close()

    def send(self, message):
        self.ws.send(message if isinstance(message, (str, bytes)) else json.dumps(message))

    def receive(self):
        m = self.ws.recv()
        if isinstance(m, bytes):
            n = struct.unpack("<I", m[:4])[0]
            header = json.loads(m[4:4 + n])
            if header["type"] == "frame":  # the server draws the next frame once this one is acknowledged
                self.send({"type": "ack", "frame": header["frame"]})
            return header, m[4 + n:]
        return json.loads(m)

    def drain(self, quiet=0.5):
        """Reads (and acknowledges) whatever arrives until nothing has for `quiet` seconds."""
        self.ws.settimeout(quiet)
        try:
            while True:
                self.receive()
        except websocket.WebSocketTimeoutException:
            pass
        finally:
            self.ws.settimeout(60)

    def wait_loaded(self, volume=0, timeout=60):
        if self.hello["volumes"][volume]["loaded"]:
            return self.hello["volumes"][volume]
        deadline = time.time() + timeout
        while time.time() < deadline:
            m = self.receive()
            if isinstance(m, dict) and m["type"] == "volume" and m["volume"]["index"] == volume:
                assert not m["volume"]["error"], m
                if m["volume"]["loaded"]:
                    self.hello["volumes"][volume] = m["volume"]
                    return m["volume"]
        raise AssertionError("volume %d did not load" % volume)

    def view(self, state, interacting=False):
        self.seq += 1
        self.send({"type": "view", "seq": self.seq, "interacting": interacting, "state": state})
        return self.seq

    def frame(self, seq=None, final=True, timeout=120):
        """The next frame answering `seq` (the last sent), the full image if `final`: (header, jpeg bytes)."""
        seq = self.seq if seq is None else seq
        deadline = time.time() + timeout
        while time.time() < deadline:
            m = self.receive()
            if isinstance(m, tuple) and m[0]["type"] == "frame" and m[0]["seq"] == seq and (m[0]["final"] or not final):
                return m
            if isinstance(m, dict) and m["type"] == "error":
                raise AssertionError("error frame: " + m["message"])
        raise AssertionError("no frame for seq %d" % seq)

    def error(self, timeout=20):
        """The next error frame's message (other messages skipped)."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            m = self.receive()
            if isinstance(m, dict) and m["type"] == "error":
                return m["message"]
        raise AssertionError("no error frame")


def decode(data):
    """An image file's bytes as float RGB in [0, 1], rows from the top."""
    import io
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=np.float64) / 255.0


def read_pfm(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        width, height = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4").reshape(height, width, 3)
    return np.flipud(data).astype(np.float64)


def psnr(a, b):
    mse = float(np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(1.0 / mse)


def render_flags(state):
    """`lamina render`'s flags for a view state (pan 0; protocol.h)."""
    flags = ["--azimuth", str(state.get("azimuth", 0)), "--elevation", str(state.get("elevation", 0)),
             "--zoom", str(state.get("zoom", 1)), "--width", str(state.get("width", 512)),
             "--height", str(state.get("height", 512)), "--mode", state.get("mode", "slice3d")]
    if state.get("perspective"):
        flags.append("--perspective")
    if state.get("shading"):
        flags.append("--shading")
    if state.get("mip"):
        flags.append("--mip")
    rate = state.get("rate", 2)
    if rate != 2:
        flags += ["--sample-distance", repr(min(state["spacing"]) / rate)]
    preset = state.get("preset", "")
    if preset:
        builtin = preset in ("default", "grayscale", "ct-skin-bone", "ct-bone", "mri", "iso", "auto")
        flags += ["--tf", preset if builtin else PRESETS + ":" + preset]
    opacity = state.get("opacity", [])
    if opacity:
        flags += ["--opacity", ",".join(f"{opacity[i]!r}:{opacity[i + 1]!r}" for i in range(0, len(opacity), 2))]
    background = state.get("background", [0, 0, 0])
    flags += ["--background", ",".join(repr(float(v)) for v in background)]
    return flags


def lamina_render(lamina, volume, state, *extra):
    """`lamina render --out-float` of the view (and `extra` flags): float RGB with the background."""
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "frame.pfm")
        clean = {k: v for k, v in state.items() if k != "spacing"}
        # --out too: without it `lamina render` also writes its default PNG in the working directory.
        args = [lamina, "render", volume, *render_flags(state), *extra, "--out-float", out, "--out",
                os.path.join(folder, "frame.png")]
        result = subprocess.run(args, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, (clean, result.stderr)
        return read_pfm(out)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
