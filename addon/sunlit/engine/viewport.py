"""The Rendered viewport: a progressive render of the 3D view at reduced
resolution, restarted when the scene or the view changes.

No drawing here (engine.py draws with the `gpu` module): this module turns
the view's matrices into library camera parameters and keeps one native
scene and one running render, so that it can be tested in `blender -b`,
where there is no GPU.
"""

import bpy
import numpy as np

from .. import compat, native
from . import denoise, export, session

# The viewport renders at this fraction of the region's size, and at most
# MAX_PIXELS pixels: a first pass in a fraction of a second on two cores.
SCALE = 0.5
MAX_PIXELS = 160_000


def view_camera(view_matrix, window_matrix, is_perspective, clip_start, clip_end):
    """native.camera_params of a 3D view: camera_to_world is the inverse of
    the view matrix; the projection (window) matrix gives the field of view
    and the off-centre shift. With the library's horizontal fit on a 36 mm
    sensor (docs/rendering.md, "Camera"): perspective P00 = 2 f / sensor,
    the view plane's centre at (P02 / P00, P12 / P11) at unit distance and
    a shift of (P02 / 2, P12 P00 / (2 P11)) frame widths; orthographic
    P00 = 2 / ortho_scale and the centre at (-P03 / P00, -P13 / P11)."""
    camera_to_world = np.linalg.inv(np.array(view_matrix, dtype=np.float64))
    p = np.array(window_matrix, dtype=np.float64)
    sensor = 36.0
    if is_perspective:
        return native.camera_params(
            "perspective", matrix=camera_to_world, sensor_fit="horizontal",
            focal_length_mm=p[0, 0] * sensor / 2.0, sensor_width_mm=sensor,
            sensor_height_mm=sensor, shift_x=p[0, 2] / 2.0,
            shift_y=p[1, 2] * p[0, 0] / (2.0 * p[1, 1]),
            clip_start=clip_start, clip_end=clip_end, aperture_fstop=0.0)
    # Blender's orthographic view clips at +-clip_end / 2 around its view
    # point (ED_view3d_clip_range_get): start the rays that far behind it.
    back = camera_to_world[:3, 2] / np.linalg.norm(camera_to_world[:3, 2])
    camera_to_world[:3, 3] += back * (clip_end / 2.0)
    return native.camera_params(
        "orthographic", matrix=camera_to_world, sensor_fit="horizontal",
        ortho_scale=2.0 / p[0, 0], shift_x=-p[0, 3] / 2.0,
        shift_y=-p[1, 3] * p[0, 0] / (2.0 * p[1, 1]),
        clip_start=0.0, clip_end=max(clip_end, 1e-3), aperture_fstop=0.0)


def reduced_size(width, height):
    """The viewport render's size for a region of width x height pixels."""
    scale = SCALE
    if width * height * scale * scale > MAX_PIXELS:
        scale = (MAX_PIXELS / float(width * height)) ** 0.5
    return max(1, int(width * scale)), max(1, int(height * scale))


def _instancer(obj):
    """Whether moving `obj` moves geometry other than its own: instances of
    a collection, vertices or faces, particles, geometry-nodes output."""
    original = obj.original
    return (original.instance_type != "NONE" or len(original.particle_systems) > 0 or
            any(modifier.type == "NODES" for modifier in original.modifiers))


class ViewportRender:
    """One native scene of the depsgraph and one progressive render of a
    view of it. update() on every depsgraph change moves objects in place
    or exports anew; view() restarts the render when the camera or the
    size changes."""

    def __init__(self):
        self.scene = None
        self.render = None
        self.placements = {}
        self.terminators = {}
        self.values = None
        # Film > Transparent, Transparent Glass and its threshold.
        self.film = (False, False, 0.1)
        # Light Paths > Clamping and Caustics (session.light_path_params).
        self.paths = {}
        self.exports = 0  # full exports (the tests read it)
        self.key = None
        self.warnings = []
        self.error = None
        self.generation = 0  # counts restarts (the tests read it)

    def stop(self):
        if self.render is not None:
            self.render.close()  # cancels, waits (the pass under way is dropped)
            self.render = None
        self.key = None

    def free(self):
        self.stop()
        if self.scene is not None:
            self.scene.close()
            self.scene = None

    def sync(self, depsgraph):
        """Export the depsgraph anew (an edit restarts the render)."""
        self.free()
        self.error = None
        values = session.settings(depsgraph.scene)
        self.values = values
        self.film = session.film_settings(depsgraph.scene)
        self.paths = session.light_path_params(depsgraph.scene)
        scene = native.Scene(session.device(int(values["threads"])))
        try:
            stats = export.export_scene(depsgraph, scene, session.material_cache())
            self.warnings = list(stats.warnings)
            self.placements = stats.placements
            self.terminators = stats.terminators
            frame = session.FrameRender(depsgraph)
            environment = frame._environment()
            self.warnings += frame.warnings
            if environment is not None:
                scene.set_environment(environment)
            scene.commit()
        except (native.SunlitError, export.ExportError, session.RenderFailed) as error:
            scene.close()
            self.error = str(error)
            return
        self.scene = scene
        self.exports += 1

    def update(self, depsgraph):
        """Apply the depsgraph's changes: objects that only moved (not
        instancers) get their new transform in the library's scene (its top
        level is rebuilt, no mesh), a Scene update that leaves scene.sunlit
        as it was (a selection) changes nothing, anything else exports the
        whole scene again; an object whose update carries no flag but whose
        Shadow Terminator offsets changed (Blender 4+ tags an Object so; 3.x's
        Cycles settings tag nothing) gets them in place. Returns "moved" (a
        change made in place), "unchanged" or "exported"."""
        if self.scene is None:
            self.sync(depsgraph)
            return "exported"
        moves, terminators = [], []
        for update in depsgraph.updates:
            block = update.id
            flags = (update.is_updated_transform, update.is_updated_geometry,
                     update.is_updated_shading)
            if isinstance(block, bpy.types.Scene):
                # A selection, or scene.sunlit (which view() reads: the
                # render restarts, the scene stays).
                continue
            if isinstance(block, bpy.types.Object) and not any(flags[1:]):
                if not flags[0]:
                    # Selected, renamed: nothing the render shows; or an
                    # object setting such as its Shadow Terminator.
                    address = block.original.as_pointer()
                    offsets = compat.shadow_terminator(block)
                    known = self.terminators.get(address)
                    if known is not None and offsets != known:
                        terminators.append((self.placements[address][1], address, offsets))
                    continue
                placed = self.placements.get(block.original.as_pointer())
                if placed is not None and not _instancer(block):
                    moves.append((placed, block))
                    continue
            self.sync(depsgraph)
            return "exported"
        if not moves and not terminators:
            return "unchanged"
        self.stop()  # the scene cannot commit while a render of it runs
        stats = export.ExportStats()
        try:
            for ident, address, offsets in terminators:
                self.scene.set_instance_shadow_terminator(ident, *offsets)
                self.terminators[address] = offsets
            for (kind, ident), obj in moves:
                if kind == "instance":
                    self.scene.set_instance_transform(ident, np.array(obj.matrix_world))
                else:
                    lamp = export.lamp_params(obj, obj.matrix_world, stats)
                    if lamp is None:
                        self.sync(depsgraph)
                        return "exported"
                    self.scene.set_lamp(ident, lamp[0], lamp[1], **lamp[2])
                    export.set_lamp_visibility(self.scene, ident, obj)
            try:
                self.scene.commit()
            except native.SunlitBusy:
                # A render of this scene still runs (stop() ends only the
                # viewport's own): its changes are kept, so stop again and
                # commit them rather than export the scene anew.
                self.stop()
                self.scene.commit()
        except native.SunlitError as error:
            self.error = str(error)
            self.sync(depsgraph)
            return "exported"
        return "moved"

    def view(self, camera, width, height, scene=None):
        """(Re)start the render for `camera` (camera_params) on a region of
        width x height with `scene`'s scene.sunlit (the exported scene's
        when None) when any of them differs from the running one's."""
        if self.scene is None:
            return
        values = session.settings(scene) if scene is not None else self.values
        film = session.film_settings(scene) if scene is not None else self.film
        paths = session.light_path_params(scene) if scene is not None else self.paths
        size = reduced_size(width, height)
        key = (bytes(camera), size, tuple(sorted(values.items())), film,
               tuple(sorted(paths.items())))
        if key == self.key:
            return
        self.stop()
        try:
            self.render = native.Render(
                self.scene, camera, width=size[0], height=size[1],
                samples=int(values["samples"]), max_bounces=int(values["max_bounces"]),
                seed=int(values["seed"]), filter_width_px=float(values["filter_width"]),
                sampler=session.sampler_name(values["sampler"]), samples_per_pass=1,
                film_transparent=int(film[0]), transparent_glass=int(film[1]),
                transparent_glass_roughness=film[2], **paths)
            self.render.start()
        except native.SunlitError as error:
            self.error = str(error)
            self.render = None
            return
        self.key = key
        self.values = values
        self.film = film
        self.paths = paths
        self.size = size
        self.shown = -1
        self.generation += 1

    def _denoised(self, rgba, samples):
        """The viewport's image through OpenImageDenoise (denoise.py) with
        the final render's Passes and Prefilter, from the Start Sample on,
        when Viewport Denoise is on; as it is otherwise, and, where the
        build has no OpenImageDenoise or it fails, with one warning."""
        values = self.values or {}
        if not values.get("use_preview_denoising") or \
                samples < int(values.get("preview_denoising_start_sample", 1)):
            return rgba
        ok, why = denoise.available()
        if not ok:
            text = "viewport denoising: %s: the viewport is not denoised" % why
        else:
            try:
                return denoise.denoise(rgba, self.render.read_pass("albedo", flip=True),
                                       self.render.read_pass("normal", flip=True),
                                       prefilter=values.get("denoising_prefilter", "ACCURATE"),
                                       input_passes=values.get("denoising_input_passes",
                                                               "RGB_ALBEDO_NORMAL"))
            except denoise.DenoiseError as error:
                text = "viewport denoising failed: %s: the viewport is not denoised" % error
        if text not in self.warnings:
            self.warnings.append(text)
        return rgba

    def pixels(self):
        """(rgba H x W x 4 bottom row first, passes done, still running) of
        the last complete pass; None before the first pass."""
        if self.render is None:
            return None
        progress = self.render.progress
        if progress["passes_done"] == 0:
            return None
        # Alpha as the final render's: 1 on an opaque film but for holdouts.
        rgba = self.render.read_pass("combined", flip=True)
        rgba = self._denoised(rgba, progress["passes_done"])
        return rgba, progress["passes_done"], progress["state"] == "running"
