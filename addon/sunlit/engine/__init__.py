"""The Sunlit render engine: its settings (properties), the RenderEngine
(engine), the depsgraph's export (export), one render (session), the
Rendered viewport (viewport) and the Render properties' panels (panels).

Imports sun/ and materials/ (the world's lighting and the materials), never
the other way round; nothing imports panels."""

from . import engine, panels, properties

_modules = (properties, engine, panels)


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
