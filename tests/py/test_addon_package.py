"""The add-on's packaging without Blender: addon/install.py's copy and zip
(what build.sh installs into each Blender), and blender_manifest.toml
against bl_info."""

import importlib.util
import os
import threading
import tomllib
import zipfile

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
SOURCE = os.path.join(ROOT, "addon", "sunlit")


@pytest.fixture(scope="module")
def install():
    spec = importlib.util.spec_from_file_location(
        "sunlit_install", os.path.join(ROOT, "addon", "install.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def library(tmp_path):
    path = tmp_path / "libsunlit.so"
    path.write_bytes(b"\x7fELF not really")
    return str(path)


def shipped(install):
    return sorted(relative for _, relative in install._files(SOURCE))


def test_manifest_matches_bl_info(install):
    with open(os.path.join(SOURCE, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    assert manifest["schema_version"] == "1.0.0"
    assert manifest["id"] == "sunlit" == os.path.basename(SOURCE)
    assert manifest["type"] == "add-on"
    assert manifest["version"] == install.addon_version(SOURCE)
    assert tuple(map(int, manifest["blender_version_min"].split("."))) == (4, 2, 0)
    assert "files" in manifest["permissions"]
    assert manifest["platforms"] == ["linux-x64"]


def test_copy_installs_and_replaces_a_stale_copy(install, library, tmp_path):
    into = tmp_path / "addons"
    stale = into / "sunlit"
    stale.mkdir(parents=True)
    (stale / "gone.py").write_text("# a module the add-on no longer has\n")
    target = install.copy_addon(SOURCE, library, str(into))
    assert target == str(stale)
    files = sorted(os.path.relpath(os.path.join(d, n), target)
                   for d, _, names in os.walk(target) for n in names)
    assert files == sorted(shipped(install) + [os.path.join("lib", "libsunlit.so")])
    assert not (stale / "gone.py").exists()
    assert os.listdir(into) == ["sunlit"]  # no temporary folder left beside it
    assert not os.path.islink(target)


def test_copy_replaces_a_link(install, library, tmp_path):
    into = tmp_path / "addons"
    into.mkdir()
    (into / "sunlit").symlink_to(tmp_path / "checkout-that-will-be-deleted")
    target = install.copy_addon(SOURCE, library, str(into))
    assert not os.path.islink(target) and os.path.isfile(os.path.join(target, "__init__.py"))
    assert os.listdir(into) == ["sunlit"]


def test_copy_is_never_seen_half_done(install, library, tmp_path):
    """While copies replace each other, the add-on's folder always has its
    __init__.py and library (the exchange is atomic)."""
    into = tmp_path / "addons"
    install.copy_addon(SOURCE, library, str(into))
    done, missing = threading.Event(), []

    def watch():
        while not done.is_set():
            for name in ("__init__.py", os.path.join("lib", "libsunlit.so")):
                if not os.path.exists(os.path.join(into, "sunlit", name)):
                    missing.append(name)

    watcher = threading.Thread(target=watch)
    watcher.start()
    for _ in range(20):
        install.copy_addon(SOURCE, library, str(into))
    done.set()
    watcher.join()
    assert not missing


def test_copy_without_library_changes_nothing(install, tmp_path):
    into = tmp_path / "addons"
    with pytest.raises(FileNotFoundError, match="build it with ./build.sh"):
        install.copy_addon(SOURCE, str(tmp_path / "missing.so"), str(into))
    assert not into.exists() or os.listdir(into) == []


def test_zip_holds_the_package_with_its_library(install, library, tmp_path):
    output = tmp_path / "sunlit-addon.zip"
    install.make_zip(SOURCE, library, str(output))
    with zipfile.ZipFile(output) as archive:
        names = sorted(archive.namelist())
        assert archive.read("sunlit/lib/libsunlit.so") == open(library, "rb").read()
    assert names == sorted(["sunlit/" + n for n in shipped(install)] + ["sunlit/lib/libsunlit.so"])
    assert "sunlit/__init__.py" in names and "sunlit/blender_manifest.toml" in names
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    assert sorted(os.listdir(tmp_path)) == ["libsunlit.so", "sunlit-addon.zip"]
