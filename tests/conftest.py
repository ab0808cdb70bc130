"""Shared fixtures: real installs of the test plugin packages under ``tests/plugin_packages``,
and ``saved``, the figures a test's code wrote (to inspect their layout).

The registry finds plugins through installed distribution metadata, so the tests install the
packages into the running interpreter with pip, exactly as a researcher would, and uninstall
them afterwards. Nothing about entry points is faked.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from hgvmodel import fingerprint, registry

PLUGIN_PACKAGES_DIR = Path(__file__).parent / "plugin_packages"
#: Folder under ``tests/plugin_packages`` -> distribution name, for every test package.
TEST_DISTRIBUTIONS = {
    folder.name: tomllib.loads((folder / "pyproject.toml").read_text())["project"]["name"]
    for folder in sorted(PLUGIN_PACKAGES_DIR.iterdir())
    if (folder / "pyproject.toml").is_file()
}
_PIP_TIMEOUT_S = 300


def clear_registry_caches() -> None:
    """Forget discovered plugins (and Python's import and metadata caches) after a pip run."""
    importlib.invalidate_caches()
    for group in registry.GROUPS:
        group.clear_cache()
    fingerprint.clear_caches()


def _builds_wheels_offline() -> bool:
    """True if this interpreter's setuptools can build a wheel without build isolation:
    setuptools >= 70.1 has ``bdist_wheel`` built in, older releases need ``wheel``."""
    try:
        release = importlib.metadata.version("setuptools").split(".")
    except importlib.metadata.PackageNotFoundError:
        return False
    numbers = tuple(int(part) if part.isdigit() else 0 for part in (release + ["0"])[:2])
    if numbers >= (70, 1):
        return True
    try:
        importlib.metadata.version("wheel")
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def _pip(*arguments: str) -> None:
    command = [sys.executable, "-m", "pip", *arguments, "-q", "--disable-pip-version-check"]
    result = subprocess.run(
        command, capture_output=True, text=True, timeout=_PIP_TIMEOUT_S, check=False
    )
    if result.returncode != 0:
        raise RuntimeError(
            f"`{' '.join(command)}` failed ({result.returncode}):\n{result.stdout}{result.stderr}"
        )


def _is_installed(distribution: str) -> bool:
    try:
        importlib.metadata.distribution(distribution)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


class PluginPackages:
    """Installs and uninstalls the packages under ``tests/plugin_packages`` with pip."""

    def __init__(self, build_root: Path):
        self.build_root = build_root
        self.installed: list[str] = []

    def install(self, folder: str, edits: dict[str, tuple[str, str]] | None = None) -> str:
        """pip-install ``tests/plugin_packages/<folder>``; returns its distribution name.

        ``edits`` maps a file of the package (path relative to ``folder``) to ``(old, new)``:
        the copy that is installed has ``old`` replaced by ``new`` there (a researcher editing
        a plugin and reinstalling it; an installed version is replaced)."""
        distribution = TEST_DISTRIBUTIONS[folder]
        # build from a copy: setuptools writes build/ and *.egg-info next to the sources
        source = self.build_root / folder
        shutil.rmtree(source, ignore_errors=True)
        shutil.copytree(
            PLUGIN_PACKAGES_DIR / folder,
            source,
            ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"),
        )
        for name, (old, new) in (edits or {}).items():
            text = (source / name).read_text()
            assert old in text, f"{old!r} is not in {name}"
            (source / name).write_text(text.replace(old, new))
        # Offline when the interpreter can build wheels itself (the normal case); otherwise
        # pip fetches setuptools into an isolated build environment.
        isolation = ["--no-build-isolation"] if _builds_wheels_offline() else []
        _pip("install", "--no-deps", "--force-reinstall", *isolation, str(source))
        if distribution not in self.installed:
            self.installed.append(distribution)
        clear_registry_caches()
        return distribution

    def uninstall(self, distribution: str) -> None:
        """pip-uninstall ``distribution`` and forget its modules and plugins."""
        files = importlib.metadata.distribution(distribution).files or []
        top_level = {file.parts[0] for file in files if not file.parts[0].endswith(".dist-info")}
        _pip("uninstall", "-y", distribution)
        if distribution in self.installed:
            self.installed.remove(distribution)
        for module in list(sys.modules):
            if module.split(".")[0] in top_level:
                del sys.modules[module]
        clear_registry_caches()

    def uninstall_all(self) -> None:
        for distribution in reversed(list(self.installed)):
            self.uninstall(distribution)


@pytest.fixture(scope="session")
def plugin_packages(tmp_path_factory):
    """The installer; uninstalls whatever it installed when the session ends."""
    packages = PluginPackages(tmp_path_factory.mktemp("plugin_packages"))
    # a test session that was killed may have left a test package installed
    for distribution in TEST_DISTRIBUTIONS.values():
        if _is_installed(distribution):
            packages.installed.append(distribution)
            packages.uninstall(distribution)
    try:
        yield packages
    finally:
        packages.uninstall_all()


@pytest.fixture(scope="session")
def example_plugin(plugin_packages) -> str:
    """``hgv-example-plugin`` installed for the session (objective ``max_final_speed``,
    heating model ``example_tauber``); yields its distribution name."""
    distribution = plugin_packages.install("hgv_example_plugin")
    yield distribution
    plugin_packages.uninstall(distribution)


@pytest.fixture
def saved(monkeypatch):
    """The figures passed to ``save_figure`` (still written), to inspect their layout."""
    from hgvmodel.analysis import canvas, plotting

    figures = []
    original = canvas.save_figure

    def capture(figure, path):
        figures.append(figure)
        return original(figure, path)

    monkeypatch.setattr(canvas, "save_figure", capture)
    monkeypatch.setattr(plotting, "save_figure", capture)
    return figures
