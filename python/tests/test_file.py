"""Opening files: types, manifests, collisions, mattes as arrays, picking, ranks."""
import shutil

import numpy as np
import pytest

import cryptomatte
from conftest import CORNELL, CORNELL_SUMS, MULTICHANNEL, SIDECAR


def test_cornell_types(cornell):
    assert cornell.path == str(CORNELL)
    assert [t.name for t in cornell.types] == ["uCryptoWildcard"]
    t = cornell.type()
    assert t is not None and t.name == "uCryptoWildcard"
    assert cornell.type("uCryptoWildcard").key == t.key
    assert t.rank_count == 6
    assert t.rank_layers == ["uCryptoWildcard00", "uCryptoWildcard01", "uCryptoWildcard02"]
    assert t.layers == t.rank_layers  # the older name
    assert t.usable and t.problem == ""
    assert t.warnings == []
    assert t.manifest_source == "embedded"
    assert t.sidecar_path is None
    assert t.display_window == (0, 0, 959, 539)
    assert t.data_window[0] == 167 and t.data_window[2] == 792
    assert t.hash == "MurmurHash3_32"
    assert t.conversion == "uint32_to_float32"


def test_cornell_manifest(cornell):
    manifest = cornell.type().manifest
    assert len(manifest) == 7
    assert sorted(manifest.names()) == sorted(CORNELL_SUMS)
    assert "has_*_asterisk" in manifest
    assert "nope" not in manifest
    assert manifest.find("nope") is None
    for name, hex_id in manifest.items():
        assert manifest.find(name) == manifest[name] == hex_id
        assert manifest.names_for(hex_id) == [name]
        assert manifest.names_for(cryptomatte.hex_to_float(hex_id)) == [name]
        assert hex_id == cryptomatte.name_to_hex(name)
    assert manifest.names_for("00000000") == []
    assert manifest.collisions() == []
    with pytest.raises(KeyError):
        manifest["nope"]


def test_multichannel_types(multichannel):
    counts = {t.name: len(t.manifest) for t in multichannel.types}
    assert counts == {"crypto_asset": 2, "crypto_material": 4, "crypto_object": 407}
    with pytest.raises(cryptomatte.Error) as error:
        multichannel.type()
    assert str(error.value) == (f"{MULTICHANNEL}: the file holds 3 Cryptomatte types; choose one of: "
                                "crypto_asset, crypto_material, crypto_object")


def test_sidecar_manifest():
    f = cryptomatte.open(SIDECAR)
    t = f.type("crypto_asset")
    assert t.manifest_source == "sidecar"
    assert t.sidecar_path.endswith("sidecar_manifest.crypto_asset.json")
    assert len(t.manifest) == 8
    assert t.manifest.find("default") == "42c9679f"
    # Without manifests, the type is still there and names are hashed.
    bare = cryptomatte.open(SIDECAR, load_manifests=False)
    assert len(bare.type("crypto_asset").manifest) == 0


def test_a_missing_sidecar_degrades_to_no_names(tmp_path):
    # As in the gizmo: the type stays usable, without names, and says why.
    lone = tmp_path / "sidecar_manifest.exr"
    shutil.copyfile(SIDECAR, lone)
    t = cryptomatte.open(lone).type("crypto_asset")
    assert len(t.manifest) == 0
    assert len(t.warnings) == 1
    assert t.warnings[0].startswith("sidecar manifest " + str(tmp_path / "sidecar_manifest.crypto_asset.json")
                                    + ": cannot read sidecar manifest: No such file or directory")
    assert t.warnings[0].endswith("; going on without names")
    f = cryptomatte.open(lone)
    # Names are hashed: "default" still selects its pixels, the same as with the sidecar.
    with_names = cryptomatte.open(SIDECAR).matte("crypto_asset", "default")
    with pytest.warns(cryptomatte.CryptomatteWarning,
                      match=r"crypto_asset: default is not in the manifest \(it could not be read\); "
                            r"selecting its hash <100.702384949>"):
        without = f.matte("crypto_asset", "default")
    assert without.sum(dtype=np.float64) == with_names.sum(dtype=np.float64) == pytest.approx(434.5075, abs=1e-4)
    # A pick on "default" gives its <ID>, as the gizmo's would.
    assert f.pick("crypto_asset", 20, 19)[0]["names"] == []
    keyer = cryptomatte.Keyer()
    assert keyer.pick(cryptomatte.load_frame(f), 20, 19) == ("id", "100.702384949", False)
    assert keyer.get("matte_list") == "<100.702384949>"


def test_manifest_parse_and_collisions():
    manifest = cryptomatte.Manifest.parse('{"a": "42c9679f", "b": "42c9679f", "c": "ce406a47"}')
    assert manifest.collisions() == [("42c9679f", ["a", "b"])]
    assert manifest.names_for("42c9679f") == ["a", "b"]
    assert list(manifest) == ["a", "b", "c"]
    with pytest.raises(cryptomatte.Error, match="^m.json: L: "):
        cryptomatte.Manifest.parse("[1]", "m.json", "L")


def test_matte_sums(cornell):
    for name, expected in CORNELL_SUMS.items():
        matte = cornell.matte("uCryptoWildcard", cryptomatte.MatteList([("name", name)]))
        assert matte.dtype == np.float32
        assert matte.shape == (540, 960)
        assert matte.flags.c_contiguous
        assert matte.sum(dtype=np.float64) == pytest.approx(expected, abs=1e-3)
    # Outside the data window (x 167..792) nothing is covered.
    everything = cornell.matte("", "*")
    assert everything[:, :167].max() == 0.0 and everything[:, 793:].max() == 0.0
    assert everything.sum(dtype=np.float64) == pytest.approx(sum(CORNELL_SUMS.values()), abs=1e-2)


def test_matte_list_text_and_clamp(cornell):
    matte = cornell.matte("", r'"has_\*_asterisk", sphere_*')
    assert matte.sum(dtype=np.float64) == pytest.approx(
        CORNELL_SUMS["has_*_asterisk"] + CORNELL_SUMS["sphere_?_2"], abs=1e-3)
    clamped = cornell.matte("", "*", clamp=True)
    assert clamped.min() >= 0.0 and clamped.max() <= 1.0
    # A region gives just those pixels, in display coordinates.
    tile = cornell.matte("", "has_n_asterisk", region=(300, 200, 399, 249))
    assert tile.shape == (50, 100)
    full = cornell.matte("", "has_n_asterisk", threads=1)
    np.testing.assert_array_equal(tile, full[200:250, 300:400])


def test_mattes_in_one_pass(cornell):
    names = list(CORNELL_SUMS)
    mattes = cornell.mattes("uCryptoWildcard", [cryptomatte.MatteList([("name", n)]) for n in names])
    assert mattes.shape == (7, 540, 960)
    assert mattes.dtype == np.float32
    for matte, name in zip(mattes, names):
        assert matte.sum(dtype=np.float64) == pytest.approx(CORNELL_SUMS[name], abs=1e-3)
    np.testing.assert_array_equal(mattes[1], cornell.matte("", cryptomatte.MatteList([("name", names[1])])))


def test_pick(cornell):
    nuke = cornell.pick("uCryptoWildcard", 600, 150, nuke=True)
    display = cornell.pick("uCryptoWildcard", 600, 389)
    assert nuke == display
    top = nuke[0]
    assert top["rank"] == 0
    assert top["names"] == ["has_*_asterisk"]
    assert top["coverage"] == 1.0
    assert top["hex"] == cryptomatte.name_to_hex("has_*_asterisk")
    assert top["id"] == cryptomatte.hash_name("has_*_asterisk")
    assert len(nuke) == 6
    assert cornell.pick("", 10, 10) == []  # outside the data window


def test_ranks(cornell):
    ranks = cornell.ranks("uCryptoWildcard")
    assert ranks.rank_count == 6
    assert ranks.window[0] == 167 and ranks.window[2] == 792
    assert ranks.display_window == (0, 0, 959, 539)
    width = ranks.window[2] - ranks.window[0] + 1
    height = ranks.window[3] - ranks.window[1] + 1
    assert ranks.ids(0).shape == (height, width)
    assert ranks.planes.shape == (12, height, width)
    assert ranks.id_at(600, 389, 0) == cryptomatte.hash_name("has_*_asterisk")
    assert ranks.coverage_at(600, 389, 0) == 1.0
    assert ranks.ids(0)[389 - ranks.window[1], 600 - ranks.window[0]] == np.float32(ranks.id_at(600, 389, 0))
    manifest = cornell.type().manifest
    ids = cryptomatte.MatteList("has_n_asterisk").resolve(manifest)
    matte = ranks.matte(ids)
    assert matte.shape == (540, 960)
    np.testing.assert_array_equal(matte, cornell.matte("", "has_n_asterisk"))
    both = ranks.mattes([ids, [manifest.find("sphere_?_2")]])
    assert both[1].sum(dtype=np.float64) == pytest.approx(CORNELL_SUMS["sphere_?_2"], abs=1e-3)
    preview = ranks.preview("edges", highlight=ids)
    assert preview.shape == (3, 540, 960)
    with pytest.raises(IndexError):
        ranks.ids(6)
    with pytest.raises(ValueError, match="preview mode 'sepia'"):
        ranks.preview("sepia")


def test_objects_keep_their_owners_alive():
    import gc
    t = cryptomatte.open(CORNELL).types[0]
    manifest = cryptomatte.open(CORNELL).type().manifest
    ids = cryptomatte.open(CORNELL).ranks().ids(0)
    gc.collect()
    assert t.name == "uCryptoWildcard" and len(t.manifest) == 7
    assert len(manifest.names()) == 7
    assert ids[389, 600 - 167] == np.float32(cryptomatte.hash_name("has_*_asterisk"))


# Issue 14: as in the CLI, the type may be left out, wrong arguments say what was expected,
# a Type computes its own matte, and decoding half ranks anyway warns.
def test_matte_needs_no_type_on_a_one_type_file(cornell):
    np.testing.assert_array_equal(cornell.matte("sphere*"), cornell.matte("", "sphere*"))
    assert cornell.matte("sphere*").sum(dtype=np.float64) == pytest.approx(CORNELL_SUMS["sphere_?_2"], abs=1e-3)
    with pytest.raises(cryptomatte.Error, match=r": the file holds 3 Cryptomatte types; choose one of: "):
        cryptomatte.open(MULTICHANNEL).matte("*")


def test_matte_says_what_it_expected(cornell):
    with pytest.raises(TypeError, match=r"^matte_list: expected matte-list text, a MatteList or entries "
                                        r"\(kind, text\[, exclude\]\), got int$"):
        cornell.matte("uCryptoWildcard", 5)
    with pytest.raises(TypeError, match=r"^type: expected the type's name \(str\), got int$"):
        cornell.matte(5, "sphere*")


def test_a_type_has_matte(cornell):
    for t in (cornell.type("uCryptoWildcard"), cornell.types[0]):
        np.testing.assert_array_equal(t.matte("has_n_asterisk"), cornell.matte("uCryptoWildcard", "has_n_asterisk"))
    assert cornell.type().matte("has_n_asterisk", clamp=True).max() == pytest.approx(1.0)


def test_allow_half_warns_as_the_cli_does(tmp_path):
    matte = np.zeros((4, 6), dtype=np.float32)
    matte[:, 3:] = 1.0
    frame = cryptomatte.Encryptomatte(name="hero").evaluate(
        [cryptomatte.Frame(), cryptomatte.Frame.from_arrays({"A": matte})])
    path = tmp_path / "half.exr"
    cryptomatte.write_frame(path, frame, half_ranks=True)
    with pytest.raises(cryptomatte.Error, match=r": CryptoObject: rank channels are half float, so IDs cannot be matched"):
        cryptomatte.open(path).type()
    with pytest.warns(cryptomatte.CryptomatteWarning) as caught:
        f = cryptomatte.open(path, allow_half=True)
    assert [str(w.message) for w in caught] == [
        f"{path}: CryptoObject: rank channels are half float; IDs may not match (decoding anyway, as asked)"]
    assert f.type().usable
