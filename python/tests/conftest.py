"""A tiny studio for the module's tests, made once per run with the built `vbc` (as cli_test does):
the sample actor, 3 cameras of 160x120, the builtin walk and punch (15 frames each), a 12-frame
query of Debian's Boxing_Toes.bvh, its ground truth, `vbc retrieve`'s plan, `vbc synth`'s frames
and `vbc eval`'s metrics. Environment (set by ctest, python/CMakeLists.txt): VBC_EXE, VBC_TEST_TMP,
VBC_README; PYTHONPATH holds the module."""

import json
import math
import os
import pathlib
import shutil
import subprocess

import pytest

SAMPLE_MESH = pathlib.Path("/usr/share/assimp/models/Collada/human.zae")
BOXING = pathlib.Path("/usr/share/assimp/models/BVH/Boxing_Toes.bvh")


def write_tiny_rig(path, count):
    """`count` level cameras of 160x120 on a circle of 3.5 m at 1 m height, looking at the axis."""
    f = 60 / math.tan(math.radians(22.5))
    cameras = []
    for c in range(count):
        a = 2 * math.pi * c / count
        ca, sa = math.cos(a), math.sin(a)
        cameras.append({"name": f"c{c}", "width": 160, "height": 120, "fx": f, "fy": f, "cx": 79.5,
                        "cy": 59.5, "R": [ca, 0, -sa, 0, -1, 0, -sa, 0, -ca], "t": [0, 1.0, 3.5]})
    path.write_text(json.dumps({"cameras": cameras}))


def run_vbc(*args, cwd):
    result = subprocess.run([os.environ["VBC_EXE"], *args], cwd=cwd, capture_output=True, text=True)
    assert result.returncode == 0, f"vbc {' '.join(args)}:\n{result.stderr}"


@pytest.fixture(scope="session")
def studio():
    """The folder holding actor.glb, rig.json, db/, query.json, truth/, plan.json, full/, eval/."""
    for f in (SAMPLE_MESH, BOXING):
        if not f.exists():
            pytest.skip(f"{f} missing (assimp-testmodels)")
    folder = pathlib.Path(os.environ.get("VBC_TEST_TMP", "/tmp/vbc-python-test"))
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    write_tiny_rig(folder / "rig.json", 3)
    steps = [
        ["actor", "build", "--sample", "-o", "actor.glb"],
        ["studio", "capture", "--actor", "actor.glb", "--rig", "rig.json", "--motion", "builtin:walk",
         "--motion", "builtin:punch", "--frames", "15", "--fps", "30", "-o", "db"],
        ["query", "create", "--actor", "actor.glb", "--motion", str(BOXING), "--frames", "0:12",
         "--size", "160x120", "-o", "query.json"],
        ["studio", "render", "--actor", "actor.glb", "--query", "query.json", "-o", "truth"],
        ["retrieve", "--db", "db", "--query", "query.json", "-o", "plan.json"],
        ["synth", "--plan", "plan.json", "--background", "truth/backdrop", "--no-video", "-o", "full"],
        ["eval", "--result", "full=full", "--truth", "truth", "-o", "eval"],
    ]
    for step in steps:
        run_vbc(*step, cwd=folder)
    return folder
