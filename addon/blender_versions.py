"""What differs between the Blender versions the add-on runs on (3.4 to 5.x), in one place."""

import bpy

# Blender 5.0 deprecates Material.use_nodes and World.use_nodes (to go in 6.0): every material and
# world renders from its node tree, and a file's materials without nodes get trees when it loads.
_ALWAYS_NODES = bpy.app.version >= (5, 0, 0)


def uses_nodes(id_block) -> bool:
    """Whether a material or world renders from its node tree (the tree may still be missing)."""
    return _ALWAYS_NODES or id_block.use_nodes


def set_uses_nodes(id_block, value: bool) -> bool:
    """Switches a material or world to its node tree or off it; False where the Blender cannot
    switch off (5.0+: the tree stays what renders)."""
    if _ALWAYS_NODES:
        return value
    id_block.use_nodes = value
    return True
