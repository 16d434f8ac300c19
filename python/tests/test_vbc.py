"""The Python module against the CLI on a tiny studio (conftest.py): frames equal `vbc synth`'s
PNGs, retrieval equals `vbc retrieve`'s plan, bad paths raise vbc.Error naming the file, per-frame
metrics equal `vbc eval`'s CSV, and README.md's Python example runs."""

import csv
import json
import math
import os
import pathlib
import re
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

import vbc

# Plan fields that are timings, and so differ between any two runs.
TIMINGS = ("ms_per_frame", "stage_ms")


def without_timings(plan):
    plan = json.loads(json.dumps(plan))
    for key in TIMINGS:
        del plan["summary"][key]
    return plan


def decode_png(path):
    """An 8-bit RGBA, non-interlaced PNG as an H x W x 4 array (the filters of the PNG standard)."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 6, 0), "8-bit RGBA, not interlaced"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * 4
    out = np.zeros((height, stride), np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        up = out[y - 1] if y > 0 else np.zeros(stride, np.int32)
        if kind in (0, 2):
            out[y] = (line + (up if kind == 2 else 0)) % 256
        else:  # Sub, Average, Paeth depend on the pixel to the left: one byte at a time
            row = out[y]
            for x in range(stride):
                a = row[x - 4] if x >= 4 else 0
                b, c = up[x], (up[x - 4] if x >= 4 else 0)
                if kind == 1:
                    predictor = a
                elif kind == 3:
                    predictor = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (line[x] + predictor) % 256
    return out.astype(np.uint8).reshape(height, width, 4)


def test_retrieval_equals_vbc_retrieve(studio):
    db = vbc.Database.open(studio / "db")
    plan = vbc.retrieve(db, vbc.Query.load(studio / "query.json"))
    cli = json.loads((studio / "plan.json").read_text())
    assert plan.path is None
    assert plan.num_frames == 12
    assert without_timings(plan.to_dict()) == without_timings(cli)
    assert without_timings(json.loads(plan.to_json())) == without_timings(cli)


def test_retrieval_options_reach_the_plan(studio):
    db = vbc.Database.open(studio / "db")
    plan = vbc.retrieve(studio / "db", str(studio / "query.json"), actor=studio / "actor.glb",
                        num_candidates=20, **{"lambda": 1.5})  # paths, or the objects
    options = plan.to_dict()["options"]
    assert options["num_candidates"] == 20 and options["lambda"] == 1.5
    with pytest.raises(vbc.Error, match="unknown option 'candidates'.*num_candidates"):
        vbc.retrieve(db, vbc.Query.load(studio / "query.json"), candidates=20)
    with pytest.raises(vbc.Error, match="candidates 0 must be >= 1"):  # as `vbc retrieve` says it
        vbc.retrieve(db, vbc.Query.load(studio / "query.json"), num_candidates=0)


def test_frames_equal_vbc_synth_pngs(studio):
    synthesizer = vbc.Synthesizer(studio / "plan.json", background=studio / "truth" / "backdrop")
    assert (synthesizer.num_frames, synthesizer.height, synthesizer.width) == (12, 120, 160)
    frames = synthesizer.frames(range(3, 6))
    assert frames.shape == (3, 120, 160, 4) and frames.dtype == np.uint8
    for k, t in enumerate(range(3, 6)):
        png = vbc.read_image(studio / "full" / f"frame_{t:06d}.png")  # RGBA
        assert png.shape == (120, 160, 4)
        np.testing.assert_array_equal(frames[k], png, err_msg=f"frame {t}")
    # The PNG file's own channel order (R, G, B, A), decoded without vbc and OpenCV.
    np.testing.assert_array_equal(frames[0], decode_png(studio / "full" / "frame_000003.png"))
    assert (frames[..., 3] == 255).sum() > 100  # the actor is there


def test_synthesize_one_frame_from_a_plan_in_memory(studio):
    plan = vbc.Plan.load(studio / "plan.json")
    frame = vbc.synthesize(plan, 7, background=str(studio / "truth" / "backdrop"))
    assert frame.shape == (120, 160, 4)
    np.testing.assert_array_equal(frame, vbc.read_image(studio / "full" / "frame_000007.png"))


def test_tuning_options_as_vbc_synth_options_takes_them(studio):
    """`options` as a dict or a file, as `vbc synth --options`: a result's own summary.json gives
    its frames again, and a misspelt key raises naming it."""
    summary = studio / "full" / "summary.json"
    synthesizer = vbc.Synthesizer(studio / "plan.json", background=studio / "truth" / "backdrop",
                                  options=summary)
    np.testing.assert_array_equal(synthesizer.frame(4), vbc.read_image(studio / "full" / "frame_000004.png"))
    plain = vbc.Synthesizer(studio / "plan.json", options={"temporal_filter": {"radius": 0}})
    assert plain.options["temporal_filter"]["radius"] == 0
    with pytest.raises(vbc.Error, match="temporal_filter.raduis"):
        vbc.Synthesizer(studio / "plan.json", options={"temporal_filter": {"raduis": 0}})


def test_read_metrics_equals_vbc_eval_csv(studio):
    metrics = vbc.read_metrics(studio / "eval")
    assert list(metrics) == ["full"]
    with open(studio / "eval" / "per_frame_full.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 12
    full = metrics["full"]
    assert full["frame"].dtype == np.int64 and list(full["frame"]) == list(range(12))
    for column in ("psnr", "ssim", "tde", "flip"):
        expected = [float(r[column]) if r[column] else math.nan for r in rows]
        np.testing.assert_array_equal(full[column], np.array(expected), err_msg=column)
    assert math.isnan(full["tde"][-1])  # the last frame has no pair
    assert vbc.read_metrics(studio / "eval" / "summary.json").keys() == metrics.keys()


def test_database_actor_query_describe_themselves(studio):
    db = vbc.Database.open(studio / "db")
    assert db.tracked
    assert [c["name"] for c in db.cameras] == ["c0", "c1", "c2"]
    assert sorted(s["num_frames"] for s in db.sequences) == [15] * len(db.sequences)
    actor = db.actor()
    assert actor.num_faces == db.num_facets
    assert actor.vertices.shape == (actor.num_vertices, 3) and actor.faces.shape == (actor.num_faces, 3)
    assert vbc.Actor.load(studio / "actor.glb").joint_names == actor.joint_names
    query = vbc.Query.load(studio / "query.json")
    assert (query.width, query.height) == (160, 120)


@pytest.mark.parametrize("load", [vbc.Actor.load, vbc.Database.open, vbc.Query.load, vbc.Plan.load,
                                  vbc.read_image, vbc.read_metrics, vbc.synthesize])
def test_a_bad_path_raises_naming_the_file(tmp_path, load):
    bad = tmp_path / "no_such_file.json"
    with pytest.raises(vbc.Error) as error:
        load(bad)
    assert "no_such_file.json" in str(error.value)
    assert isinstance(error.value, RuntimeError)


def test_a_bad_frame_and_mode_raise_vbc_error(studio):
    with pytest.raises(vbc.Error, match="mode"):
        vbc.Synthesizer(studio / "plan.json", mode="fast")
    synthesizer = vbc.Synthesizer(studio / "plan.json", mode="best-frame")
    with pytest.raises(vbc.Error, match="target frame 12 is outside the plan's 12 frames"):
        synthesizer.frame(12)
    corrupt = studio / "corrupt_plan.json"
    corrupt.write_text("{ not json")
    with pytest.raises(vbc.Error) as error:
        vbc.Plan.load(corrupt)
    assert error.value.source == str(corrupt)


def test_readme_python_example_runs(studio):
    """README.md's block after `<!-- python -->`, run in the studio folder as written."""
    readme = pathlib.Path(os.environ["VBC_README"]).read_text()
    blocks = re.findall(r"<!-- python -->\s*```python\n(.*?)```", readme, re.S)
    assert len(blocks) == 1, "README.md has one Python example marked <!-- python -->"
    result = subprocess.run([sys.executable, "-c", blocks[0]], cwd=studio, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "(4, 120, 160, 4) uint8" in result.stdout
