"""The add-on installs, enables strictly, registers its parts, and unregisters without leftovers."""
import inspect
import os
import subprocess
import sys

import bpy
import pytest

from conftest import ADDON_ZIP, KIND, MODULE, ROOT, disable_addon, enable_addon

PARTS = ("SURFSYNTH_PT_main", "SURFSYNTH_OT_synthesize")  # property groups are not in bpy.types


def test_parts_are_registered(addon):
    assert sorted(cls.__name__ for cls in addon.classes) == sorted(["SURFSYNTH_PG_settings", *PARTS])
    for cls in addon.classes:
        assert cls.is_registered, cls.__name__
    for name in PARTS:
        assert hasattr(bpy.types, name), name
    assert hasattr(bpy.types.Scene, "surfsynth")
    assert bpy.types.SURFSYNTH_PT_main.bl_category == "SurfSynth"
    assert bpy.types.SURFSYNTH_PT_main.bl_space_type == 'VIEW_3D'
    assert bpy.ops.surfsynth.synthesize.idname() == "SURFSYNTH_OT_synthesize"


def test_core_is_loaded_from_the_addon_itself(addon):
    core = addon.synthesis_job.core
    installed = os.path.realpath(os.path.dirname(os.path.dirname(addon.__file__)))
    if KIND == "extension":  # the wheel's site-packages sits next to the extension repositories
        installed = os.path.dirname(installed)
    location = os.path.realpath(core._core.__file__)
    assert location.startswith(installed + os.sep), location
    assert not location.startswith(os.path.join(ROOT, "build"))
    assert core.__name__ == MODULE + ".native"
    with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
        assert f"project(surfsynth VERSION {core.__version__} " in f.read()


def test_settings_defaults_come_from_the_core(addon, scene):
    core = addon.synthesis_job.core
    defaults = inspect.signature(core.synthesize).parameters
    options = core.SynthesisOptions()  # the synthesis options' defaults, from the core's field table
    settings = scene.surfsynth
    assert settings.levels == defaults["levels"].default
    assert settings.seed == options.seed
    assert settings.sampling == options.sampling
    assert settings.search == options.search == "coherent"
    # the core's max_size=None means the search's own default: 1024 px for the coherent search
    assert defaults["max_size"].default is None
    assert settings.max_size == core.synthesis.default_max_size(settings.search) == 1024
    assert abs(settings.scale - core.limits.DEFAULT_SCALE) < 1e-6
    assert settings.bl_rna.properties["levels"].hard_max == core.limits.MAX_LEVELS
    bake = inspect.signature(core.bake_texture).parameters
    assert settings.bake_size == bake["size"].default and settings.bake_margin == bake["margin"].default
    assert settings.bake_mode == bake["mode"].default == "sample"
    search_items = settings.bl_rna.properties["search"].enum_items
    assert [item.identifier for item in search_items] == list(core.synthesis.SEARCH_MODES)
    assert [item.identifier for item in settings.bl_rna.properties["bake_mode"].enum_items] == ["sample", "faces"]
    assert "128-256 px" in settings.bl_rna.properties["max_size"].description


def test_unregister_leaves_nothing(addon):
    classes = addon.classes
    disable_addon()
    try:
        assert not any(cls.is_registered for cls in classes)
        for name in PARTS:
            assert not hasattr(bpy.types, name), name
        assert not hasattr(bpy.types.Scene, "surfsynth")
        assert "surfsynth" not in dir(bpy.ops)
    finally:
        module = enable_addon()
    assert module is sys.modules[MODULE]
    assert hasattr(bpy.types, "SURFSYNTH_OT_synthesize")


@pytest.mark.skipif(KIND != "extension", reason="the extension zip is tested in Blender 4.2+")
def test_extension_zip_passes_blenders_validation(addon):
    import addon_utils

    tool = next((os.path.join(p, "bl_pkg", "cli", "blender_ext.py") for p in addon_utils.paths()
                 if os.path.isfile(os.path.join(p, "bl_pkg", "cli", "blender_ext.py"))), None)
    if tool is None:
        pytest.skip("this Blender has no extension command-line tool")
    done = subprocess.run([sys.executable, tool, "validate", ADDON_ZIP], capture_output=True, text=True)
    assert done.returncode == 0 and "Success" in done.stdout, done.stdout + done.stderr




def test_a_blender_without_a_core_for_it_gets_a_message_not_a_traceback(addon, tmp_path):
    """The add-on without any native core (as a Blender whose Python no wheel serves sees it): it
    enables, says which platform, Python and wheel it looked for, and shows that in the sidebar; it
    never falls back to a core found elsewhere, such as the one already loaded."""
    import zipfile

    import addon_utils

    name = "surfsynth_without_core"
    package = tmp_path / f"{name}.zip"
    addon_dir = os.path.join(ROOT, "addon", "surfsynth")
    with zipfile.ZipFile(package, "w") as z:
        for f in sorted(os.listdir(addon_dir)):
            if f.endswith(".py"):
                z.write(os.path.join(addon_dir, f), f"{name}/{f}")
    assert 'FINISHED' in bpy.ops.preferences.addon_install(filepath=str(package), overwrite=True)
    try:
        module = addon_utils.enable(name, default_set=True, handle_error=lambda exc: pytest.fail(repr(exc)))
        assert module is not None
        tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
        message = module.CORE_ERROR
        assert message and module.core_loader.blender_platform() in message and f"{tag}-{tag}" in message, message
        assert f"Python {sys.version_info.major}.{sys.version_info.minor}" in message
        assert bpy.types.SURFSYNTH_PT_unavailable.bl_category == "SurfSynth"
        assert f"{name}.native" not in sys.modules
    finally:
        addon_utils.disable(name, default_set=True)
    assert not hasattr(bpy.types, "SURFSYNTH_PT_unavailable")
