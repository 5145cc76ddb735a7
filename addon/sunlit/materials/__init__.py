"""Materials: material.sunlit (properties), the node tree -> library
material mapping (export.MaterialCache) and the Material properties panel.
Imports native and compat only; nothing imports the panel module."""

from . import panel, properties

_classes_modules = (properties, panel)


def register():
    for module in _classes_modules:
        module.register()


def unregister():
    for module in reversed(_classes_modules):
        module.unregister()
