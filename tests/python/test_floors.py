"""The floors job's versions (scripts/floors.txt) are pyproject.toml's lower bounds, and under
the job (UNSTUCK_FLOORS set, scripts/test-floors.sh) they are the versions installed."""

from __future__ import annotations

import os
import re
from importlib import metadata

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

from conftest import REPO


def _release(text: str) -> tuple:
    parts = [int(p) for p in text.split(".")]
    while len(parts) > 1 and parts[-1] == 0:
        parts.pop()
    return tuple(parts)


def lower_bounds() -> dict:
    """Each package pyproject.toml names with a lower bound, by its name, lower-cased."""
    doc = tomllib.loads((REPO / "pyproject.toml").read_text())
    project = doc["project"]
    specs = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        specs += extra
    out = {}
    for spec in specs:
        m = re.match(r"^([A-Za-z0-9_-]+)(\[[^]]*\])?\s*>=\s*([0-9.]+)", spec)
        if m:
            name = m.group(1).lower()
            bound = _release(m.group(3))
            assert out.get(name, bound) == bound, f"{name}: two lower bounds in pyproject.toml"
            out[name] = bound
    return out


def floors() -> dict:
    out = {}
    for line in (REPO / "scripts/floors.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            m = re.match(r"^([A-Za-z0-9_-]+)(\[[^]]*\])?==([0-9.]+)(\.\*)?$", line)
            assert m, line
            out[m.group(1).lower()] = (m.group(3), bool(m.group(4)))
    return out


def test_the_floors_are_pyprojects_lower_bounds():
    bounds, pinned = lower_bounds(), floors()
    # The packages whose floors the job tests (the build tools' are the build's own).
    for name in ("numpy", "gymnasium", "pandas", "pyarrow", "dask", "salib", "pytest"):
        assert name in bounds, name
        assert _release(pinned[name][0]) == bounds[name], (name, pinned[name], bounds[name])


@pytest.mark.skipif(not os.environ.get("UNSTUCK_FLOORS"), reason="not the floors job")
def test_the_floors_are_installed():
    for name, (release, series) in floors().items():
        want = [int(p) for p in release.split(".")]
        installed = [int(p) for p in re.findall(r"\d+", metadata.version(name))[:3]]
        if series:  # ==1.23.*: any 1.23.x
            assert installed[:len(want)] == want, (name, metadata.version(name))
        else:
            assert _release(".".join(map(str, installed))) == _release(release), name
