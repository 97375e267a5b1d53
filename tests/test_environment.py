"""The pins agree: requirements.txt, environment.yml, pyproject.toml, constraints.txt."""

import re
import tomllib

import yaml

from parking.paths import ROOT

PIN = re.compile(r"^\s*([A-Za-z0-9_.\-\[\]]+)\s*==\s*([^\s;#]+)")


def _norm(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins(lines):
    out = {}
    for line in lines:
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        m = PIN.match(line)
        assert m, f"not an exact pin: {line!r}"
        name = _norm(m.group(1))
        assert name not in out, f"{name} pinned twice"
        out[name] = m.group(2)
    return out


def requirements():
    return _pins((ROOT / "requirements.txt").read_text().splitlines())


def test_every_requirement_is_pinned_exactly():
    reqs = requirements()
    for needed in ["numpy", "numba", "opencv-python-headless", "pymunk", "pandas", "matplotlib", "papermill",
                   "ipykernel", "jupyter-book", "pytest", "hypothesis"]:
        assert needed in reqs, f"{needed} missing from requirements.txt"
    assert reqs["jupyter-book"].startswith("1."), "Jupyter Book 2.x downloads its theme at build time"


def test_environment_yml_lists_the_same_packages_at_the_same_versions():
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    assert "conda-forge" in env["channels"]
    conda, pip = {}, []
    for dep in env["dependencies"]:
        if isinstance(dep, dict):
            pip += dep["pip"]
        else:
            name, _, version = dep.partition("=")
            conda[_norm(name)] = version.lstrip("=")
    assert conda.get("python") == "3.11"
    pinned = _pins(pip)
    pinned.update({k: v for k, v in conda.items() if k not in ("python", "pip")})
    assert pinned == requirements()


def test_pyproject_pins_agree_with_requirements():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    deps = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        deps += extra
    assert _pins(deps) == requirements()


def test_constraints_pin_the_same_versions():
    constraints = _pins(l for l in (ROOT / "constraints.txt").read_text().splitlines())
    for name, version in requirements().items():
        assert constraints.get(name) == version, f"constraints.txt has {name}=={constraints.get(name)}, not {version}"
