"""Bakes the Cornell fixture with a packaged add-on installed as a user installs it (the add-on zip,
into empty user folders of the Blender on PATH) and keeps every radiosity value in VALUES.npz.

    python3 tests/package/package_bake.py PACKAGE.zip VALUES.npz

tools/trixie_lane.sh runs it on the host for the reference that tests/package/ compares the same
package's bake on Debian 13 with."""

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "blender"))
import blender_run  # noqa: E402


def bake(package, values, folder):
    """The install_and_bake script's result (what was baked, which shared libraries were mapped)."""
    source = blender_run.copy_fixture("cornell", Path(folder) / "in")
    return blender_run.run_script("install_and_bake", "legacy", package, values, blend=source,
                                  env=blender_run.isolated_user_folders(Path(folder) / "user"))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as work:
        outcome = bake(sys.argv[1], sys.argv[2], work)["outcome"]
    if outcome != ["FINISHED"]:
        sys.exit("package_bake: the bake ended %s" % outcome)
