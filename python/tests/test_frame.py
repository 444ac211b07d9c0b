"""Frames: channels as arrays, metadata, building inputs from numpy, writing."""
import re
import shutil

import numpy as np
import pytest

import cryptomatte
from conftest import CORNELL


def test_load_frame(cornell, cornell_frame):
    frame = cornell_frame
    assert frame.cryptomattes == ["uCryptoWildcard"]
    assert len(frame.channels) == 34  # not the ranks, not the preview
    assert frame.display_window == (0, 0, 959, 539)
    assert frame.metadata["vrayInfo/camera"] == "RENDER_CAM"
    assert "cryptomatte/2ae4678/name" not in frame.metadata
    red = frame.channel("R")
    assert red.shape == (540, 960) and red.dtype == np.float32
    with pytest.raises(KeyError, match="no channel 'nope'"):
        frame.channel("nope")
    loaded = frame.cryptomatte()
    assert loaded.name == "uCryptoWildcard" and len(loaded.manifest) == 7
    np.testing.assert_array_equal(loaded.ranks.planes, cornell.ranks().planes)
    assert isinstance(loaded, cryptomatte.LoadedType) and cryptomatte.Layer is cryptomatte.LoadedType
    # A copy's ranks are its own: writing to its rank arrays leaves the original as it was.
    copied = frame.copy()
    copied.cryptomatte().ranks.ids(0)[:] = 0.0
    np.testing.assert_array_equal(loaded.ranks.planes, cornell.ranks().planes)
    ranks_only = cryptomatte.load_frame(cornell, image_channels=False, types=["uCryptoWildcard"])
    assert ranks_only.channels == [] and ranks_only.display_window == (0, 0, 959, 539)
    with pytest.raises(cryptomatte.Error, match=r": nope: no such Cryptomatte type"):
        cryptomatte.load_frame(cornell, types=["nope"])
    assert frame.unloaded == {} and frame.warnings == []


def test_types_that_cannot_be_decoded_stay_as_channels(cornell, tmp_path):
    # The same bytes with a hash no one defines: the type is listed, not lost.
    data = open(CORNELL, "rb").read()
    assert data.count(b"MurmurHash3_32") == 1
    path = tmp_path / "unknown_hash.exr"
    path.write_bytes(data.replace(b"MurmurHash3_32", b"MurmurHash9_32"))
    frame = cryptomatte.load_frame(cryptomatte.open(path))
    reason = "unsupported hash 'MurmurHash9_32' (only 'MurmurHash3_32' is defined)"
    assert frame.cryptomattes == []
    assert frame.unloaded == {"uCryptoWildcard": reason}
    assert frame.warnings == [f"{path}: uCryptoWildcard: not loaded: {reason}"]
    assert len(frame.channels) == 34 + 3 * 4 + 4  # the rank layers and the preview channels too
    # The same values as the ranks (over the data window; channel() covers the display window).
    planes = cornell.ranks().planes.astype(np.float64)  # ID of rank r in plane 2r, coverage in 2r + 1
    assert frame.channel("uCryptoWildcard00.G").sum(dtype=np.float64) == pytest.approx(planes[1].sum(), rel=1e-12)
    ids = frame.channel("uCryptoWildcard00.R")  # rank 0's IDs
    assert np.count_nonzero(ids) == np.count_nonzero(planes[0]) > 0
    with pytest.raises(cryptomatte.Error, match="^" + re.escape(f"{path}: uCryptoWildcard: unsupported hash 'MurmurHash9_32'")):
        frame.cryptomatte()


def test_set_channel_and_metadata(cornell_frame):
    frame = cornell_frame.copy()
    red = frame.channel("R")
    frame.set_channel("R", red * 2)
    np.testing.assert_array_equal(frame.channel("R"), red * 2)
    np.testing.assert_array_equal(cornell_frame.channel("R"), red)  # the copy is deep
    frame.set_channel("mask", np.ones((540, 960), dtype=np.uint8))
    assert "mask" in frame and frame.channel("mask").sum() == 540 * 960
    with pytest.raises(ValueError, match="the array is \\(2, 2\\)"):
        frame.set_channel("bad", np.zeros((2, 2)))
    frame.metadata["note"] = "hello"
    assert frame.metadata["note"] == "hello"
    assert "note" not in cornell_frame.metadata


def test_from_arrays_and_write(tmp_path):
    matte = np.linspace(0, 1, 24, dtype=np.float32).reshape(4, 6)
    frame = cryptomatte.Frame.from_arrays({"A": matte, "B": matte.T.copy().reshape(4, 6)},
                                          metadata={"source": "test"})
    assert frame.channels == ["A", "B"]
    assert frame.display_window == (0, 0, 5, 3)
    assert frame.metadata["source"] == "test"
    np.testing.assert_array_equal(frame.channel("A"), matte)
    fortran = np.asfortranarray(matte.astype(np.float64))
    np.testing.assert_array_equal(cryptomatte.Frame.from_arrays({"A": fortran}).channel("A"), matte)
    with pytest.raises(ValueError, match="expected a 2-D array"):
        cryptomatte.Frame.from_arrays({"A": np.zeros(3)})

    path = tmp_path / "plain.exr"
    cryptomatte.write_frame(path, frame)
    back = cryptomatte.read_image(path)
    np.testing.assert_array_equal(back.channel("A"), matte)
    with pytest.raises(cryptomatte.Error, match=r"no Cryptomatte metadata"):
        cryptomatte.open(path)


def test_write_refuses_inputs(tmp_path, cornell_frame):
    source = tmp_path / "source.exr"
    shutil.copyfile(CORNELL, source)
    before = source.read_bytes()
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.write_frame(source, cornell_frame, inputs=[source])
    assert str(error.value).startswith(f"{source}: ")
    assert source.read_bytes() == before


def test_write_never_overwrites_the_frames_own_source(tmp_path):
    # Read from a file, written back to it without inputs=: refused, the file untouched.
    source = tmp_path / "source.exr"
    shutil.copyfile(CORNELL, source)
    before = source.read_bytes()
    frame = cryptomatte.load_frame(cryptomatte.open(source))
    with pytest.raises(cryptomatte.Error, match="would overwrite an input"):
        cryptomatte.write_frame(source, frame)
    assert source.read_bytes() == before
    plain = cryptomatte.read_image(source)
    with pytest.raises(cryptomatte.Error, match="would overwrite an input"):
        cryptomatte.write_frame(source, plain)
    assert source.read_bytes() == before


def test_metadata_is_a_mutable_mapping(cornell):
    import collections.abc
    import gc
    metadata = cryptomatte.load_frame(cornell).metadata  # the view keeps its frame alive
    gc.collect()
    assert isinstance(metadata, collections.abc.MutableMapping)
    assert metadata.get("vrayInfo/w") == "960" and metadata.get("nope") is None
    assert dict(metadata) == metadata.to_dict() and metadata == metadata.to_dict()
    metadata["x"] = "1"
    del metadata["x"]
    assert "x" not in metadata
    with pytest.raises(KeyError):
        del metadata["x"]
    frame = cryptomatte.Frame()
    frame.metadata = {"a": "b"}
    assert list(frame.metadata.items()) == [("a", "b")]
