# Where the tests find the lamina executable (for image-equals-CLI checks) and the repository's data/.
import os
import pathlib
import subprocess

import numpy as np
import pytest

import lamina

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "data"


def lamina_exe():
    # LAMINA_EXE from scripts/test; else the build tree the module was loaded from (build/python/lamina).
    exe = os.environ.get("LAMINA_EXE") or str(pathlib.Path(lamina.__file__).resolve().parents[2] / "lamina")
    if not os.access(exe, os.X_OK):
        pytest.fail(f"no lamina executable at {exe} (set LAMINA_EXE)")
    return exe


def run_cli(*args, check=True):
    result = subprocess.run([lamina_exe(), *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and result.returncode != 0:
        raise AssertionError(f"lamina {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
    return result


def read_pfm(path):
    """A PFM as a (height, width, 3) float32 array, row 0 at the top (independent of lamina's reader)."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        width, height = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(height, width, 3)[::-1].astype(np.float32)


@pytest.fixture(scope="session")
def renderer():
    with lamina.Renderer() as r:
        yield r


def data_file(name):
    path = DATA / name
    if not path.exists():
        pytest.fail(f"{path} is missing: the repository's test data (data/README.md)")
    return path
