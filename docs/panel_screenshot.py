"""Makes docs/panel.png: the SurfSynth sidebar panel in Blender's real window, on a virtual display.

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \\
        --python docs/panel_screenshot.py -- dist/surfsynth-legacy-<ver>.zip SAMPLE.png docs/panel.png

Clicks are simulated (closing the splash screen, opening the SurfSynth tab), so the layout is that
of Blender 3.4's factory startup at 1280 x 800."""
import os
import sys

import bpy

ZIP, SAMPLE, OUT = sys.argv[sys.argv.index("--") + 1:][:3]
CROP = (470, 60, 1060, 610)  # left, top, right, bottom in screen pixels: viewport and sidebar


def window():
    return bpy.context.window_manager.windows[0]


def click(x, y):
    for kind, value in (('MOUSEMOVE', 'NOTHING'), ('LEFTMOUSE', 'PRESS'), ('LEFTMOUSE', 'RELEASE')):
        window().event_simulate(type=kind, value=value, x=x, y=y)


def steps():
    import addon_utils

    click(200, 300)  # closes the splash screen
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    addon_utils.enable("surfsynth", default_set=True, handle_error=lambda exc: (_ for _ in ()).throw(exc))
    settings = bpy.context.scene.surfsynth
    settings.sample_image = bpy.data.images.load(os.path.abspath(SAMPLE))
    settings.scale = 2.5
    settings.bake = True
    bpy.data.objects.remove(bpy.data.objects["Cube"])
    bpy.ops.mesh.primitive_monkey_add()
    area = next(a for a in window().screen.areas if a.type == 'VIEW_3D')
    area.spaces[0].show_region_ui = True
    yield
    sidebar = next(r for r in area.regions if r.type == 'UI')
    click(sidebar.x + sidebar.width - 14, sidebar.y + sidebar.height - 175)  # the fourth tab: SurfSynth
    yield
    yield
    full = OUT + ".full.png"
    with bpy.context.temp_override(window=window()):
        bpy.ops.screen.screenshot(filepath=full)
    from PIL import Image

    with Image.open(full) as image:
        image.crop(CROP).save(OUT, optimize=True)
    os.remove(full)


def tick(iterator=steps()):
    try:
        next(iterator)
        return 0.5
    except StopIteration:
        print(f"panel_screenshot: wrote {OUT}")
        os._exit(0)
    except BaseException as exc:
        print(f"panel_screenshot: failed: {exc!r}")
        os._exit(1)


bpy.app.timers.register(tick, first_interval=1.0)
