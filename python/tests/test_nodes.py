"""Running every node from Python: Keyer, Decryptomatte, Encryptomatte, Preview."""
import json

import numpy as np
import pytest

import cryptomatte
from conftest import CORNELL_SUMS


def literal(name):
    return cryptomatte.format_matte_list([("name", name)])


def test_registry():
    assert cryptomatte.node_types() == ["Keyer", "Decryptomatte", "Encryptomatte", "Preview"]
    classes = [cryptomatte.Keyer, cryptomatte.Decryptomatte, cryptomatte.Encryptomatte, cryptomatte.Preview]
    for type_name, cls in zip(cryptomatte.node_types(), classes):
        node = cryptomatte.create_node(type_name)
        assert isinstance(node, cls) and isinstance(node, cryptomatte.Node)
        assert node.type_name == type_name
    assert cryptomatte.Encryptomatte().input_names == ["image", "matte"]
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.create_node("Blur")
    assert str(error.value) == "unknown node type 'Blur' (known: Keyer, Decryptomatte, Encryptomatte, Preview)"


def test_parameters_dict_like_with_validation():
    keyer = cryptomatte.create_node("Keyer", matte_list="bunny*")
    p = keyer.parameters
    assert p["matte_list"] == "bunny*"
    assert p["output_channel"] == "A" and p["preview"] == "colors" and p["clamp"] is False
    assert "clamp" in p and "colour" not in p
    assert list(p) == ["layer", "matte_list", "output_channel", "preview", "matte_only", "single_selection",
                       "remove_channels", "unpremultiply", "clamp"]
    p["clamp"] = True
    keyer.set("preview", "edges")
    assert keyer.get("clamp") is True and keyer.get("preview") == "edges"
    assert p.to_dict()["preview"] == "edges"
    with pytest.raises(cryptomatte.Error) as error:
        p["preview"] = "sepia"
    assert str(error.value) == "parameter 'preview': 'sepia' is not one of: colors, edges, none"
    with pytest.raises(cryptomatte.Error, match=r"^parameter 'clamp': expected bool, got int$"):
        keyer.set("clamp", 3)
    with pytest.raises(cryptomatte.Error, match=r"^parameter 'colour': unknown parameter \(known: layer, "):
        p["colour"] = True
    with pytest.raises(cryptomatte.Error, match=r"^parameter 'ranks': 0 is outside \[1, 64\]$"):
        cryptomatte.Encryptomatte(ranks=0)
    with pytest.raises(TypeError):
        p["matte_list"] = ["a"]
    spec = p.spec("preview")
    assert spec["kind"] == "choice" and spec["choices"] == ["colors", "edges", "none"]
    assert spec["default"] == "colors"
    assert cryptomatte.Encryptomatte().parameters.spec("ranks")["max"] == 64


def test_parameters_json():
    keyer = cryptomatte.Keyer()
    keyer.load_params_json('{"matte_list": "bunny*", "clamp": true, "preview": "edges"}', "k.json")
    assert keyer.get("matte_list") == "bunny*" and keyer.get("clamp") is True
    copy = cryptomatte.Keyer()
    copy.load_params_json(keyer.params_json())
    assert copy.params_json() == keyer.params_json()
    assert json.loads(keyer.params_json())["preview"] == "edges"
    with pytest.raises(cryptomatte.Error, match=r"^k.json: parameter 'clmap': unknown parameter"):
        keyer.load_params_json('{"clmap": true}', "k.json")
    with pytest.raises(cryptomatte.Error, match="^k.json: parameters must be a JSON object$"):
        keyer.parameters.from_json("[1]", "k.json")
    keyer.parameters.reset()
    assert keyer.get("matte_list") == "" and keyer.get("clamp") is False
    encrypt = cryptomatte.Encryptomatte()
    encrypt.parameters.set_from_text("ranks", "8")
    assert encrypt.get("ranks") == 8
    with pytest.raises(cryptomatte.Error, match=r"^parameter 'ranks': '8x' is not an integer$"):
        encrypt.parameters.set_from_text("ranks", "8x")


def test_keyer_matches_file_matte(cornell, cornell_frame):
    ranks_only = cryptomatte.load_frame(cornell, image_channels=False)
    for name, expected in CORNELL_SUMS.items():
        keyer = cryptomatte.Keyer(matte_list=literal(name), preview="none")
        matte = keyer.evaluate(ranks_only).channel("A")
        assert matte.shape == (540, 960) and matte.dtype == np.float32
        assert matte.sum(dtype=np.float64) == pytest.approx(expected, abs=1e-3)
        np.testing.assert_allclose(matte, cornell.matte("", literal(name)), atol=1e-6)
    # With the defaults: the image passes through, the preview goes to R, G, B.
    out = cryptomatte.Keyer(matte_list="sphere_*").evaluate(cornell_frame)
    assert set(cornell_frame.channels) <= set(out.channels)
    assert out.channel("A").sum(dtype=np.float64) == pytest.approx(CORNELL_SUMS["sphere_?_2"], abs=1e-3)
    assert not np.array_equal(out.channel("R"), cornell_frame.channel("R"))
    assert out.cryptomattes == ["uCryptoWildcard"]


def test_keyer_options(cornell_frame):
    keyer = cryptomatte.Keyer(matte_list="*Rect*", output_channel="matte", preview="none", remove_channels=True)
    out = keyer.evaluate([cornell_frame], threads=2)
    assert "matte" in out.channels
    assert out.cryptomattes == []
    expected = CORNELL_SUMS["Rect_[]_right"] + CORNELL_SUMS["Rect_]_left"]
    assert out.channel("matte").sum(dtype=np.float64) == pytest.approx(expected, abs=1e-3)
    keyer.set("matte_only", True)
    out = keyer.evaluate(cornell_frame)
    np.testing.assert_array_equal(out.channel("R"), out.channel("matte"))
    tile = keyer.evaluate(cornell_frame, region=(300, 200, 399, 249))
    assert tile.window == (300, 200, 399, 249)
    full = out.channel("matte")
    np.testing.assert_array_equal(tile.channel("matte")[200:250, 300:400], full[200:250, 300:400])


def test_keyer_pick_walks_the_ranks(cornell_frame):
    keyer = cryptomatte.Keyer()
    entry = keyer.pick(cornell_frame, 600, 150, nuke=True)
    assert entry == ("name", "has_*_asterisk", False)
    assert keyer.get("matte_list") == r'"has_\*_asterisk"'
    assert keyer.selection(cornell_frame) == {cryptomatte.name_to_hex("has_*_asterisk")}
    assert keyer.pick(cornell_frame, 600, 389) is None  # one rank covered, already selected
    out = keyer.evaluate(cornell_frame)
    assert out.channel("A").sum(dtype=np.float64) == pytest.approx(CORNELL_SUMS["has_*_asterisk"], abs=1e-3)
    assert cryptomatte.keyer_pick(keyer, cornell_frame, 600, 389, remove=True) == ("name", "has_*_asterisk", False)
    assert keyer.get("matte_list") == ""
    assert keyer.pick(cornell_frame, 5, 5) is None  # outside the data window
    with pytest.raises(TypeError, match="keyer_pick needs a Keyer, got Preview"):
        cryptomatte.keyer_pick(cryptomatte.Preview(), cornell_frame, 600, 389)


def test_decryptomatte_every_name(cornell_frame):
    out = cryptomatte.Decryptomatte(all=True).evaluate(cornell_frame)
    assert len(out.channels) == 7
    assert out.channel("has_n_asterisk").sum(dtype=np.float64) == pytest.approx(105228.7475, abs=1e-3)
    assert out.channel("Rect____right").sum(dtype=np.float64) == pytest.approx(51411.4461, abs=1e-3)
    assert out.metadata["decryptomatte/channel/Rect____right"] == "Rect_[]_right"
    assert out.metadata["decryptomatte/layer"] == "uCryptoWildcard"
    by_name = {out.metadata["decryptomatte/channel/" + c]: c for c in out.channels}
    for name, expected in CORNELL_SUMS.items():
        assert out.channel(by_name[name]).sum(dtype=np.float64) == pytest.approx(expected, abs=1e-3)


def test_decryptomatte_plan(cornell):
    node = cryptomatte.Decryptomatte(matte_list="has_*, -has_n*, <123.45>")
    plan = node.plan(cornell.type().manifest)
    assert plan[0] == ("has___asterisk", "has_*_asterisk", [cryptomatte.name_to_hex("has_*_asterisk")])
    assert plan[1][0] == "id_42f6e666"
    with pytest.raises(cryptomatte.Error, match="^Decryptomatte: nothing selected; give a matte list or all$"):
        cryptomatte.Decryptomatte().plan(cornell.type().manifest)


def soft_matte(height=4, width=10):
    return np.tile(np.arange(width, dtype=np.float64) / (width - 1), (height, 1))  # float64 on purpose


def test_encryptomatte_round_trips_through_the_keyer(tmp_path):
    matte = soft_matte()
    encrypt = cryptomatte.Encryptomatte(name="hero")
    out = encrypt.evaluate([cryptomatte.Frame(), cryptomatte.Frame.from_arrays({"A": matte})])
    assert out.cryptomattes == ["CryptoObject"]
    loaded = out.cryptomatte("CryptoObject")
    assert loaded.rank_count == 6
    assert loaded.manifest.find("hero") == cryptomatte.name_to_hex("hero")
    assert loaded.ranks.id_at(9, 0, 0) == cryptomatte.hash_name("hero")
    keyed = cryptomatte.Keyer(matte_list="hero").evaluate(out).channel("A")
    np.testing.assert_allclose(keyed, matte.astype(np.float32), atol=1e-6)

    # The output is a valid Cryptomatte EXR that core reads back.
    path = tmp_path / "encrypted.exr"
    cryptomatte.write_frame(path, out)
    reread = cryptomatte.open(path)
    assert [t.name for t in reread.types] == ["CryptoObject"]
    assert reread.type().manifest.names() == ["hero"]
    np.testing.assert_allclose(reread.matte("CryptoObject", "hero"), matte, atol=1e-6)


def test_encryptomatte_over_an_existing_type(cornell, cornell_frame):
    matte = np.zeros((540, 960), dtype=np.float32)
    matte[100:200, 400:500] = 0.4
    encrypt = cryptomatte.Encryptomatte(layer="uCryptoWildcard", name="box", ranks=7, matte_channel="M")
    out = encrypt.evaluate([cornell_frame, cryptomatte.Frame.from_arrays({"M": matte})])
    loaded = out.cryptomatte("uCryptoWildcard")
    assert len(loaded.manifest) == 8
    keyed = cryptomatte.Keyer(matte_list="box").evaluate(out).channel("A")
    np.testing.assert_allclose(keyed, matte, atol=1e-6)
    # Over: the others are scaled by (1 - m).
    before = cornell.matte("", "has_n_asterisk")
    after = cryptomatte.Keyer(matte_list="has_n_asterisk").evaluate(out).channel("A")
    np.testing.assert_allclose(after, before * (1 - matte), atol=1e-6)
    with pytest.raises(cryptomatte.Error, match="^uCryptoWildcard: Encryptomatte: the matte input has no channel 'A'$"):
        cryptomatte.Encryptomatte(layer="uCryptoWildcard", name="x").evaluate(
            [cornell_frame, cryptomatte.Frame.from_arrays({"M": matte})])


def test_evaluate_input_errors(cornell_frame):
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.Encryptomatte(name="x").evaluate(cornell_frame)
    assert str(error.value) == "Encryptomatte: expects 2 inputs (image, matte), got 1"
    with pytest.raises(cryptomatte.Error, match="^the image holds no Cryptomatte types$"):
        cryptomatte.Keyer().evaluate(cryptomatte.Frame())
    with pytest.raises(TypeError, match="inputs must be Frame objects"):
        cryptomatte.Keyer().evaluate([cornell_frame.channel("R")])


def test_preview_node(cornell, cornell_frame):
    out = cryptomatte.Preview().evaluate(cornell_frame)
    assert out.channels == ["R", "G", "B"]
    assert out.channel("R").shape == (540, 960)
    expected = cornell.ranks().preview("colors")
    for c, name in enumerate("RGB"):
        np.testing.assert_array_equal(out.channel(name), expected[c])
    highlighted = cryptomatte.Preview(mode="edges", matte_list="sphere_*").evaluate(cornell_frame)
    ids = cryptomatte.MatteList("sphere_*").resolve(cornell.type().manifest)
    np.testing.assert_array_equal(highlighted.channel("G"), cornell.ranks().preview("edges", highlight=ids)[1])
    assert not np.array_equal(highlighted.channel("G"), out.channel("G"))
