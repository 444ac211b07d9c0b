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
