"""The world's sun: world.sunlit (properties), the lighting pipeline the
engine and the operators share (lighting), and the sun panel (panel)."""

from . import lighting, panel, properties  # noqa: F401  (lighting: the package's API)

_modules = (properties, panel)


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
