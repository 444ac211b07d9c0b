"""cryptomatte.dataset: annotate frames into dicts, write them as a dataset; byte for byte
what `cryptomatte dataset` writes, and each mask read back by a decoder written here."""
import json
import os
import shutil
import subprocess

import pytest

import cryptomatte
from conftest import CORNELL, SAMPLES

CLI = os.environ.get("CRYPTOMATTE_CLI", "")
SPECIAL = SAMPLES / "special_chars.exr"


def decode_counts(text):
    """COCO's compressed counts, read as its format describes them (not by our encoder's code)."""
    counts, p = [], 0
    while p < len(text):
        value, shift, more = 0, 0, True
        while more:
            c = ord(text[p]) - 48
            p += 1
            value |= (c & 0x1F) << shift
            shift += 5
            more = bool(c & 0x20)
            if not more and c & 0x10:
                value -= 1 << shift
        if len(counts) > 2:
            value += counts[-2]
        counts.append(value)
    return counts


def test_annotate_gives_the_record_and_its_masks_decode_to_the_labels():
    record = cryptomatte.dataset.annotate(str(CORNELL), image_id=3)
    assert record["image_id"] == 3
    assert record["name"] == "cornellBox_CryptoWildcard.0001"
    assert (record["width"], record["height"]) == (960, 540)
    names = [i["name"] for i in record["instances"]]
    assert sorted(names) == sorted(["has_n_asterisk", "Rect_]_left", "Rect_[]_right", "rect_[_top",
                                    "has_*_asterisk", "rect_][_bot", "sphere_?_2"])
    for instance in record["instances"]:
        counts = decode_counts(instance["counts"])
        assert sum(counts) == 960 * 540
        assert all(c > 0 for c in counts[1:])
    # Deterministic: the same frame gives the same dict, at any thread count.
    assert cryptomatte.dataset.annotate(str(CORNELL), image_id=3, threads=1) == record


def test_a_bad_category_map_is_an_error_before_any_frame(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"tree*": 3}')
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.dataset.annotate(str(CORNELL), categories=bad)
    assert str(error.value) == f'{bad}: categories: "tree*": the category is number, not a string'
    with pytest.raises(ValueError):
        cryptomatte.dataset.annotate(str(CORNELL), categories_from="colour")
    with pytest.raises(ValueError, match="one or the other"):
        cryptomatte.dataset.annotate(str(CORNELL), categories=bad, categories_from="namespace")


def test_write_checks_every_result_before_writing(tmp_path):
    first = cryptomatte.dataset.annotate(str(CORNELL), image_id=1)
    again = cryptomatte.dataset.annotate(str(CORNELL), image_id=2)  # the same file name: the same frame name
    with pytest.raises(cryptomatte.Error, match="would both be frame 'cornellBox_CryptoWildcard.0001'"):
        cryptomatte.dataset.write([first, again], tmp_path / "ds")
    assert not (tmp_path / "ds").exists()
    escaped = dict(first, name="../escaped")
    with pytest.raises(cryptomatte.Error, match="'../escaped' is not a frame's name"):
        cryptomatte.dataset.write([escaped], tmp_path / "ds")
    assert not (tmp_path / "escaped.json").exists()


@pytest.mark.skipif(not (CLI and os.path.exists(CLI)), reason="the cryptomatte CLI is not built")
def test_write_is_byte_for_byte_the_command(tmp_path):
    renders = [str(CORNELL), str(SPECIAL)]
    categories = tmp_path / "map.json"
    categories.write_text('{"sphere*": "ball", "*": "other"}')
    command = subprocess.run([CLI, "dataset", *renders, "-o", str(tmp_path / "cli"), "--formats", "coco,labels",
                              "--categories", str(categories), "-q"], capture_output=True, text=True)
    assert command.returncode == 0, command.stderr
    results = [cryptomatte.dataset.annotate(path, image_id=i + 1, categories=categories)
               for i, path in enumerate(renders)]
    summary = cryptomatte.dataset.write(results, tmp_path / "py", formats="coco,labels")
    assert (summary["images"], summary["annotations"], summary["categories"]) == (2, 11, ["ball", "other"])
    made = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    assert made == sorted(p.relative_to(tmp_path / "py") for p in (tmp_path / "py").rglob("*") if p.is_file())
    assert len(made) == 8  # instances.json, labels.json, 2 records, 4 label maps
    for relative in made:
        assert (tmp_path / "cli" / relative).read_bytes() == (tmp_path / "py" / relative).read_bytes(), relative
    # A folder that holds a dataset is refused unless overwrite=True.
    with pytest.raises(cryptomatte.Error, match="holds a dataset already; overwrite=True replaces it"):
        cryptomatte.dataset.write(results, tmp_path / "py")
    assert cryptomatte.dataset.write(results[:1], tmp_path / "py", overwrite=True)["images"] == 1


@pytest.mark.skipif(not (CLI and os.path.exists(CLI)), reason="the cryptomatte CLI is not built")
def test_export_dask_on_a_local_cluster_is_byte_for_byte_the_command(tmp_path):
    distributed = pytest.importorskip("distributed")
    renders = []
    for f in range(1, 5):  # a four-frame sequence, one frame of other names
        path = tmp_path / f"shot.{f:04d}.exr"
        shutil.copyfile(SPECIAL if f == 2 else CORNELL, path)
        renders.append(str(path))
    command = subprocess.run([CLI, "dataset", str(tmp_path / "shot.####.exr"), "-o", str(tmp_path / "cli"),
                              "--formats", "coco,labels", "--categories-from", "namespace", "-q"],
                             capture_output=True, text=True)
    assert command.returncode == 0, command.stderr
    # Two worker processes, on the loopback address only.
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        summary = cryptomatte.dataset.export_dask(tmp_path / "shot.####.exr", tmp_path / "dask", client=client,
                                                  formats="coco,labels", categories_from="namespace")
        # The frames ran on both workers' processes, not here.
        assert len(client.scheduler_info()["workers"]) == 2
    assert (summary["images"], summary["annotations"]) == (4, 25)
    made = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    assert made == sorted(p.relative_to(tmp_path / "dask") for p in (tmp_path / "dask").rglob("*") if p.is_file())
    assert len(made) == 2 + 4 + 8
    for relative in made:
        assert (tmp_path / "cli" / relative).read_bytes() == (tmp_path / "dask" / relative).read_bytes(), relative
    assert cryptomatte.dataset.frames_of(str(tmp_path / "shot.####.exr"), "2-3") == [(renders[1], 2), (renders[2], 3)]


@pytest.mark.skipif(not (CLI and os.path.exists(CLI)), reason="the cryptomatte CLI is not built")
def test_soft_masks_and_images_written_with_each_frame_are_byte_for_byte_the_command(tmp_path):
    distributed = pytest.importorskip("distributed")
    for f in range(1, 4):
        shutil.copyfile(SPECIAL if f == 2 else CORNELL, tmp_path / f"shot.{f:04d}.exr")
    pattern = str(tmp_path / "shot.####.exr")
    command = subprocess.run([CLI, "dataset", pattern, "-o", str(tmp_path / "cli"), "--formats", "coco,soft",
                              "--image", "-q"], capture_output=True, text=True)
    assert command.returncode == 0, command.stderr
    made = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    # instances.json, 3 records, and each frame's soft masks and image, staged and published
    assert len(made) == 1 + 3 + 2 * (3 + 3)
    # By hand: annotate writes the frame's own files into out_dir, write assembles.
    out = tmp_path / "py"
    results = [cryptomatte.dataset.annotate(path, image_id=i + 1, frame=frame, soft="exr", image=True, out_dir=out)
               for i, (path, frame) in enumerate(cryptomatte.dataset.frames_of(pattern))]
    assert results[0]["soft"] == "exr" and results[0]["image"] is True
    cryptomatte.dataset.write(results, out, formats="coco,soft")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        cryptomatte.dataset.export_dask(pattern, tmp_path / "dask", client=client, formats="coco,soft", image=True)
    for folder in ("py", "dask"):
        assert made == sorted(p.relative_to(tmp_path / folder) for p in (tmp_path / folder).rglob("*") if p.is_file())
        for relative in made:
            assert (tmp_path / "cli" / relative).read_bytes() == (tmp_path / folder / relative).read_bytes(), relative
    # Soft masks and images need the folder; a write of soft masks the records lack is refused.
    with pytest.raises(ValueError, match="give out_dir"):
        cryptomatte.dataset.annotate(str(CORNELL), soft="exr")
    plain = cryptomatte.dataset.annotate(str(CORNELL))
    with pytest.raises(cryptomatte.Error, match="has no soft masks"):
        cryptomatte.dataset.write([plain], tmp_path / "bad", formats="coco,soft")
    with pytest.raises(cryptomatte.Error, match="holds a dataset already"):
        cryptomatte.dataset.export_dask(pattern, tmp_path / "dask", client=None, formats="coco")
