"""The add-on package built on the host (Debian 12: Embree 3, TBB 2021, GCC 12's OpenMP runtime) in a
Blender on a system without its Embree: Debian 13's Blender 4.3, which links Embree 4 (functions of
the same names as Embree 3's) and the system's TBB and OpenMP runtime. tools/trixie_lane.sh runs
these tests in its chroot with
  ANIMRAD_FOREIGN_PACKAGE  the host's build/animated_radiosity.zip
  ANIMRAD_FOREIGN_VALUES   the host Blender's bake of the Cornell fixture with it (package_bake.py)"""

import os
from pathlib import Path

import numpy as np

import package_bake

PACKAGE = Path(os.environ["ANIMRAD_FOREIGN_PACKAGE"])
HOST_VALUES = Path(os.environ["ANIMRAD_FOREIGN_VALUES"])


def test_the_system_has_no_embree_3():
    system = [path for folder in ("/usr/lib", "/lib") for path in Path(folder).rglob("libembree3*")]
    assert not system, "this test needs a system without Embree 3"


def test_the_package_bakes_with_its_own_embree_as_the_host_does(tmp_path):
    values = tmp_path / "values.npz"
    result = package_bake.bake(PACKAGE, values, tmp_path)

    assert result["outcome"] == ["FINISHED"]
    carried = Path(result["package_folder"]) / "lib"
    assert [p for p in result["mapped"] if Path(p).name.startswith("libembree3")] == [str(carried / "libembree3.so.3")]
    assert any(Path(p).name.startswith("libembree4") for p in result["mapped"]), "Blender's own Embree 4 is loaded too"
    with np.load(HOST_VALUES) as host, np.load(values) as here:
        assert sorted(here.files) == sorted(host.files) and host.files
        for name in host.files:
            # The same library and Embree, other Blender, TBB and OpenMP runtime: bitwise the same.
            assert np.array_equal(here[name], host[name]), name
