"""The package version, read once from the installed metadata (pyproject.toml's
`version` is the only place it is written).  A source tree used without an install
(on PYTHONPATH, as tools/gpu_check.sh runs it) reads the same line of its
pyproject.toml instead."""
import re
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


def _from_source_tree() -> str:
    try:
        text = (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
    except OSError:
        return "0+unknown"
    project = text.split("[project]", 1)[-1]
    m = re.search(r'^version\s*=\s*"([^"]+)"', project, re.M)
    return m.group(1) if m else "0+unknown"


try:
    __version__ = version("taichi_sph")
except PackageNotFoundError:          # a source tree on sys.path without an install
    __version__ = _from_source_tree()
