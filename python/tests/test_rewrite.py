"""cryptomatte.prune: manifests keep the names some pixel holds; every other byte is copied."""
import cryptomatte
import pytest

from conftest import MULTICHANNEL


def test_prune_keeps_the_held_names_and_diff_proves_it(tmp_path):
    out = tmp_path / "out.exr"
    before = MULTICHANNEL.read_bytes()
    (report,) = cryptomatte.prune([MULTICHANNEL], [out])
    assert report["output"] == str(out)
    by_type = {t["type"]: t for t in report["types"]}
    assert by_type["crypto_object"] == {"type": "crypto_object", "names": 407, "kept": 300, "dropped": 107}
    assert by_type["crypto_asset"]["dropped"] == 0
    assert MULTICHANNEL.read_bytes() == before
    diff = cryptomatte.diff(MULTICHANNEL, out)
    for t in diff["types"]:
        assert all(n["max_abs"] == 0.0 for n in t["names"]), t["type"]
    (objects,) = [t for t in diff["types"] if t["type"] == "crypto_object"]
    assert len(objects["only_in_a"]) == 107 and objects["only_in_b"] == []


def test_prune_refuses_to_overwrite_its_input(tmp_path):
    with pytest.raises(cryptomatte.Error):
        cryptomatte.prune([MULTICHANNEL], [MULTICHANNEL])
    with pytest.raises(cryptomatte.Error, match="2 inputs but 1 outputs"):
        cryptomatte.prune([MULTICHANNEL, MULTICHANNEL], [tmp_path / "a.exr"])
    # Checked for every output before any is written.
    with pytest.raises(cryptomatte.Error, match="given as the output of two inputs"):
        cryptomatte.prune([MULTICHANNEL, MULTICHANNEL], [tmp_path / "b.exr", tmp_path / "b.exr"])
    with pytest.raises(cryptomatte.Error):
        cryptomatte.prune([MULTICHANNEL, MULTICHANNEL], [tmp_path / "c.exr", MULTICHANNEL])
    with pytest.raises(cryptomatte.Error, match="only .exr holds them"):
        cryptomatte.prune([MULTICHANNEL], [tmp_path / "d.png"])
    assert list(tmp_path.iterdir()) == []


def test_repack_sorts_ranks_and_reports_what_diff_finds(tmp_path):
    from conftest import CORNELL

    out = tmp_path / "out.exr"
    before = CORNELL.read_bytes()
    report = cryptomatte.repack(CORNELL, out, ranks=2)
    assert report["output"] == str(out)
    assert report["compression"] == "zips" and report["parts_in"] == 1  # the input's
    (t,) = report["types"]
    assert (t["type"], t["ranks_in"], t["ranks_out"], t["reordered_pixels"], t["names"]) == (
        "uCryptoWildcard", 6, 2, 2672, 7)
    assert t["sidecar"] is None and t["dropped_pixels"] == 26
    assert CORNELL.read_bytes() == before
    diff = cryptomatte.diff(CORNELL, out)
    (names,) = [d["names"] for d in diff["types"]]
    assert max(n["max_abs"] for n in names) == t["dropped_id_max"]


def test_repack_refuses_before_writing(tmp_path):
    with pytest.raises(cryptomatte.Error, match="preview must be 'keep', 'drop' or 'make'"):
        cryptomatte.repack(MULTICHANNEL, tmp_path / "a.exr", preview="maybe")
    with pytest.raises(cryptomatte.Error, match="compression 'dwaa' is lossy"):
        cryptomatte.repack(MULTICHANNEL, tmp_path / "b.exr", compression="dwaa")
    with pytest.raises(cryptomatte.Error):
        cryptomatte.repack(MULTICHANNEL, MULTICHANNEL)
    assert list(tmp_path.iterdir()) == []


def test_merge_tiles_of_one_render(tmp_path):
    import pathlib
    import subprocess
    from conftest import SOURCE_DIR

    render = pathlib.Path(cryptomatte.__file__).resolve().parent.parent / "renderer" / "cryptomatte-render"
    if not render.exists():
        pytest.skip("no renderer built beside the module")
    scene = str(SOURCE_DIR / "samples" / "scenes" / "assets.json")
    for name, crop in (("whole", None), ("left", "0,0,170,179"), ("right", "150,0,319,179")):
        args = [str(render), scene, "-o", str(tmp_path / f"{name}.exr"), "-q"]
        subprocess.run(args + (["--crop", crop] if crop else []), check=True)
    out = tmp_path / "merged.exr"
    report = cryptomatte.merge([tmp_path / "left.exr", tmp_path / "right.exr"], out, mode="tiles",
                               beauty=tmp_path / "whole.exr")
    assert [(t["type"], t["inputs"]) for t in report["types"]] == [
        ("CryptoObject", 2), ("CryptoMaterial", 2), ("CryptoAsset", 2)]
    diff = cryptomatte.diff(tmp_path / "whole.exr", out)
    assert diff["verdict"] == "pass"
    with pytest.raises(cryptomatte.Error, match="mode must be 'objects' or 'tiles'"):
        cryptomatte.merge([tmp_path / "left.exr", tmp_path / "right.exr"], tmp_path / "x.exr", mode="both")
    assert not (tmp_path / "x.exr").exists()
