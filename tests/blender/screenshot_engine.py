"""Not a test: a screenshot of Blender's window with the Sunlit engine, the
3D view in Rendered shading through the scene camera and the Render
properties showing Sunlit's panels. It needs a window (no GPU drawing in
background mode), e.g. under Xvfb:

    blender -b --factory-startup --python-expr "import bpy; \\
        bpy.ops.wm.save_as_mainfile(filepath='empty.blend')"
    SUNLIT_ROOT=. xvfb-run -a -s "-screen 0 1280x800x24" \\
        blender --factory-startup empty.blend -P tests/blender/screenshot_engine.py \\
        -- docs/img/engine-viewport.png

(opening a file keeps the splash screen away). The scene is the engine
tests' (engine_testing.build_scene); 32 samples, the viewport at half size.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import engine_testing as et  # noqa: E402
from engine_testing import sunlit  # noqa: E402

OUTPUT = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "engine-viewport.png"

sunlit.register()
scene = et.build_scene(samples=32)
window = bpy.context.window_manager.windows[0]
areas = sorted(window.screen.areas, key=lambda a: a.width * a.height, reverse=True)
view = areas[0]
view.type = "VIEW_3D"
view.spaces.active.shading.type = "RENDERED"
view.spaces.active.region_3d.view_perspective = "CAMERA"
for area in areas:
    if area.type == "PROPERTIES":
        area.spaces.active.context = "RENDER"
state = {"ticks": 0}


def tick():
    state["ticks"] += 1
    if state["ticks"] == 10:  # 5 s: the viewport has its 32 samples
        bpy.ops.screen.screenshot(filepath=os.path.abspath(OUTPUT))
        print("wrote %s" % OUTPUT, flush=True)
    if state["ticks"] > 11:
        bpy.ops.wm.quit_blender()
        return None
    return 0.5


bpy.app.timers.register(tick, first_interval=1.0)
