"""The add-on runs on Blender 3.4 to 5.x. What 5.0 deprecates or removes and the add-on has to use
goes through addon/blender_versions.py; the rest it must not use at all (5.0's Python API notes)."""

import re

import blender_run

ADDON = blender_run.REPO / "addon"
# Deprecated in 5.0 (to go in 6.0): through blender_versions only.
DEPRECATED = re.compile(r"\.use_nodes\b")
# Removed or renamed in 5.0.
REMOVED = re.compile(r"\bimport bgl\b|\bBLENDER_EEVEE_NEXT\b|\.bindcode\b|\bscene\.node_tree\b|\baction\.fcurves\b")


def test_the_add_on_reaches_what_blender_5_deprecates_through_one_module():
    sources = {path.name: path.read_text() for path in ADDON.rglob("*.py")}
    assert DEPRECATED.search(sources.pop("blender_versions.py"))
    assert [name for name, text in sources.items() if DEPRECATED.search(text)] == []


def test_the_add_on_uses_nothing_blender_5_removed():
    assert [path.name for path in ADDON.rglob("*.py") if REMOVED.search(path.read_text())] == []
