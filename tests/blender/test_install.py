"""Runs inside real Blender (make test), in a fresh user profile:

    bpy 4.5 / 5.2:  python tests/blender/test_install.py -- build/ecmaps-<v>-extension.zip --extension
    Blender 3.4:    blender -b --factory-startup --python-exit-code 1 \\
                        --python tests/blender/test_install.py -- build/ecmaps-<v>-legacy.zip

Installs the zip as a user would and proves what users cannot see:
- the compiled core Blender loaded is the installed one, and every library it
  loads resolves inside the installation (the extension's site-packages, or
  the legacy add-on's folder) or is a system C/C++ runtime library; a system
  OpenSubdiv or libgomp fails (tests/packaging/vendoring.py: ldd and
  /proc/self/maps);
- as an extension, bl_ext.user_default.ecmaps and the wheel's top-level
  package ecmaps are one package (the same api module, the same core);
- the README's headless script, taken from README.md between its markers,
  runs as written on a saved .blend with Suzanne, and its output file holds
  the base and the remesh;
- installing the same zip again over the running add-on (an update) rewrites
  no file Blender has mapped, and the next build works.
"""
import os
import re
import sys
import tempfile

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "packaging"))
import vendoring  # noqa: E402

sys.path.insert(0, HERE)
from harness import AS_EXTENSION, MODULE, ZIP, install, run  # noqa: E402
MAPPED_BEFORE = vendoring.mapped_files()  # Blender's own libraries (Debian's Blender maps the system's libosdCPU)


def installed_root():
    """Where the installation put the package and its libraries."""
    if AS_EXTENSION:
        return os.path.join(bpy.utils.user_resource("EXTENSIONS"), ".local", "lib",
                            "python%d.%d" % sys.version_info[:2], "site-packages")
    return os.path.join(bpy.utils.user_resource("SCRIPTS", path="addons"), "ecmaps")


def test_core_is_the_installed_one_and_self_contained():
    root = installed_root()
    package = sys.modules["ecmaps"]  # the wheel's package (extension) or the add-on itself (legacy)
    assert package.core_import_error() is None, package.core_import_error()
    core = sys.modules["ecmaps._core"].__file__
    tag = "cpython-%d%d" % sys.version_info[:2]
    assert tag in os.path.basename(core), (core, tag)
    for line in vendoring.check(core, root, MAPPED_BEFORE):
        print("ecmaps install test: " + line)


def test_extension_and_wheel_package_are_one():
    import importlib

    ext = sys.modules[MODULE]
    import ecmaps

    real = os.path.realpath
    site = real(installed_root())
    assert real(ecmaps.__file__).startswith(site + os.sep), \
        "import ecmaps found %s, not the wheel in %s" % (ecmaps.__file__, site)
    assert importlib.import_module(MODULE + ".api") is ecmaps.api
    assert ext.parameterize is ecmaps.parameterize and ext.remesh is ecmaps.remesh
    assert ext.__version__ == ecmaps.__version__
    repo = real(os.path.join(bpy.utils.user_resource("EXTENSIONS"), "user_default"))
    assert real(ext.__file__).startswith(repo + os.sep), (ext.__file__, repo)
    # Disabling and enabling again (what Preferences does) re-registers the same operators.
    bpy.ops.preferences.addon_disable(module=MODULE)
    assert not hasattr(bpy.types.Scene, "ecmaps")
    bpy.ops.preferences.addon_enable(module=MODULE)
    assert hasattr(bpy.types.Scene, "ecmaps") and hasattr(bpy.ops.ecmaps, "remesh")


def readme_script():
    """The Python block of README.md between the headless-script markers."""
    with open(os.path.join(ROOT, "README.md")) as f:
        text = f.read()
    m = re.search(r"<!-- headless-script -->(.*?)<!-- /headless-script -->", text, re.S)
    assert m, "README.md has no <!-- headless-script --> ... <!-- /headless-script --> section"
    blocks = re.findall(r"```python\n(.*?)```", m.group(1), re.S)
    assert len(blocks) == 1, "expected one python block between the markers, found %d" % len(blocks)
    return blocks[0]


def test_readme_headless_script_runs_as_written():
    code = readme_script()
    with tempfile.TemporaryDirectory() as tmp:
        # my.blend with Suzanne, as the README's command line opens it.
        for ob in list(bpy.data.objects):
            bpy.data.objects.remove(ob)
        bpy.ops.mesh.primitive_monkey_add()
        assert bpy.context.active_object.name == "Suzanne"
        my_blend = os.path.join(tmp, "my.blend")
        bpy.ops.wm.save_as_mainfile(filepath=my_blend)
        bpy.ops.wm.open_mainfile(filepath=my_blend)
        exec(compile(code, "README.md headless script", "exec"), {"__name__": "__main__"})
        out = os.path.join(tmp, "remeshed.blend")
        assert os.path.isfile(out), "the README's script wrote no %s" % out
        bpy.ops.wm.open_mainfile(filepath=out)
        base = bpy.data.objects["Suzanne.base"].data
        remesh = bpy.data.objects["Suzanne.remesh"].data
        assert 0 < len(base.polygons) <= 200, len(base.polygons)
        assert len(remesh.polygons) == 64 * len(base.polygons), (len(remesh.polygons), len(base.polygons))
        bpy.ops.wm.read_homefile(use_empty=True)


def mapped_inodes(under):
    """{path: inode} of the files under `under` that this process has mapped;
    a path ending in " (deleted)" was replaced while mapped (an extension's
    wheels are taken out and put back when it is disabled and enabled)."""
    found = {}
    with open("/proc/self/maps") as f:
        for line in f:
            parts = line.split(None, 5)
            path = parts[5].strip() if len(parts) == 6 else ""
            if path.startswith(under + os.sep):
                found[path] = int(parts[4])
    return found


def build_on_suzanne():
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_monkey_add()
    assert bpy.ops.ecmaps.build_base_domain(target_faces=200) == {"FINISHED"}


def test_installing_again_over_the_running_addon_keeps_blender_up():
    """Install the same zip again, as a user updating it does, while the add-on
    is enabled and its core is loaded, then build. The legacy zip had no
    folder entries, so Blender's Install wrote the new files over the mapped
    _core and libraries in place instead of removing the old folder: Blender
    died at the next build (or at exit). Every mapped file of the installation
    must be either untouched or a new file (a new inode) afterwards."""
    root = os.path.realpath(installed_root())
    build_on_suzanne()
    mapped = mapped_inodes(root)
    assert any("_core" in path for path in mapped), "the core is not mapped from %s: %s" % (root, mapped)
    before = {path: inode for path, inode in mapped.items() if not path.endswith(" (deleted)")}
    stamps = {path: os.stat(path).st_mtime_ns for path in before}
    install()
    for path, inode in before.items():
        if os.path.exists(path) and os.stat(path).st_ino == inode:
            assert os.stat(path).st_mtime_ns == stamps[path], "the install rewrote mapped %s in place" % path
    build_on_suzanne()


def main():
    print("ecmaps install test: Blender %s, Python %d.%d, %s" % (
        bpy.app.version_string, sys.version_info[0], sys.version_info[1], ZIP))
    install()
    tests = [test_core_is_the_installed_one_and_self_contained] + \
        ([test_extension_and_wheel_package_are_one] if AS_EXTENSION else []) + \
        [test_readme_headless_script_runs_as_written, test_installing_again_over_the_running_addon_keeps_blender_up]
    run(tests, "install")


main()
