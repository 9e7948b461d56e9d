"""The installed add-on's interface as a user finds it: the sidebar tab, the Render menu entry (which
F3 search lists), Blender-style presets that ship with the package and that a user can save, the
add-on preferences, and settings that read as they are set."""

import pytest

import blender_run
from test_install import build_package


@pytest.fixture(scope="module")
def interface(tmp_path_factory):
    folder = tmp_path_factory.mktemp("interface")
    return blender_run.run_script("installed_interface", build_package("legacy"),
                                  env=blender_run.isolated_user_folders(folder / "user"))


def test_the_panel_is_a_sidebar_tab_and_the_operator_is_in_the_render_menu(interface):
    assert interface["panel"] == ["VIEW_3D", "UI", "Radiosity"]
    assert interface["render_menu"] is True


def test_shipped_presets_set_the_error_target(interface):
    assert interface["shipped_presets"] == ["Draft.py", "Final.py", "Medium.py"]
    assert interface["final"]["tolerance"] == pytest.approx(0.005)
    assert interface["final"]["error_target"] == pytest.approx(0.5)  # percent, as the preset names it
    assert interface["final"]["menu_label"] == "Final"


def test_a_saved_preset_restores_the_settings(interface):
    assert interface["saved_preset_exists"]
    assert interface["saved"]["tolerance"] == pytest.approx(0.003)
    assert interface["saved"]["samples"] == 24


def test_threads_come_from_the_preferences(interface):
    assert interface["default_threads"] == 0
    assert interface["preferred_threads"] == 1


def test_the_custom_range_starts_at_the_scene_range(interface):
    assert interface["custom_range"] == [5, 17]
    assert interface["custom_settings_range"] == [5, 17]
