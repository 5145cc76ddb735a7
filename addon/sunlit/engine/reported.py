"""Which warnings a final render has reported, so that each is said once
per frame and sunlit.batch can put the same set in its JSON report.

Blender calls the engine's render() once per view layer, on one engine
instance for the frame (and, with Persistent Data, for the frames after
it), and each call gathers the same world and scene warnings again. A
FrameWarnings on the engine instance lets the first view layer's report
through and holds back a text already said for that frame; a new frame, or
a view layer rendered a second time (F12 again with Persistent Data),
starts a new set.

The last frame's set is kept here (last_reported) for sunlit.batch, which
renders through bpy.ops.render.render and so never holds the engine's
objects itself. No bpy: the bookkeeping is testable on its own.
"""


class FrameWarnings:
    """The warnings said for one frame of one engine instance."""

    def __init__(self):
        self.scene = None
        self.frame = None
        self.layers = set()
        self.texts = []

    def begin_layer(self, scene_name, frame, layer_name):
        """A view layer's render starts: a new set when the frame changed
        or this layer was rendered already (a new render)."""
        if (scene_name, frame) != (self.scene, self.frame) or layer_name in self.layers:
            self.scene, self.frame = scene_name, frame
            self.layers = set()
            self.texts = []
        self.layers.add(layer_name)
        _last["scene"], _last["frame"], _last["texts"] = self.scene, self.frame, self.texts

    def first_time(self, text):
        """True when `text` was not said for this frame yet (and now is)."""
        if text in self.texts:
            return False
        self.texts.append(text)
        return True


# The set of the frame the engine rendered last: the list object itself, so
# that what later view layers add shows too.
_last = {"scene": None, "frame": None, "texts": []}


def last_reported(scene_name, frame):
    """The warnings the last final render said for frame `frame` of scene
    `scene_name`, in order, each once; [] when the last render was of
    another frame or scene (or said nothing)."""
    if (_last["scene"], _last["frame"]) != (scene_name, frame):
        return []
    return list(_last["texts"])


def forget():
    """Drop the last frame's set (sunlit.batch, before a frame renders, so
    that a render failing before the engine runs reports nothing stale)."""
    _last["scene"], _last["frame"], _last["texts"] = None, None, []
