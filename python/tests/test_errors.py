"""Errors are cryptomatte.Error (a RuntimeError) carrying the CLI's message."""
import os
import subprocess

import pytest

import cryptomatte
from conftest import CORNELL, MULTICHANNEL, SOURCE_DIR


def test_error_is_a_runtime_error():
    assert issubclass(cryptomatte.Error, RuntimeError)
    assert issubclass(cryptomatte.CryptomatteWarning, UserWarning)


def test_missing_file(tmp_path):
    path = tmp_path / "missing.exr"
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.open(path)
    assert str(error.value) == f"{path}: no such file"
    assert error.value.file == str(path)
    assert error.value.type == ""
    assert error.value.reason == "no such file"


def test_not_an_exr():
    readme = SOURCE_DIR / "README.md"
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.open(str(readme))
    assert str(error.value) == f"{readme}: not an OpenEXR file"


def test_unknown_type_and_bad_matte_list(multichannel):
    with pytest.raises(cryptomatte.Error) as error:
        multichannel.matte("nope", "a")
    assert str(error.value) == (f"{MULTICHANNEL}: nope: no such Cryptomatte type; available: "
                                "crypto_asset, crypto_material, crypto_object")
    with pytest.raises(cryptomatte.Error) as error:
        multichannel.matte("crypto_asset", '"abc')
    assert str(error.value) == f"{MULTICHANNEL}: crypto_asset: matte list: unterminated quote at column 1"
    assert error.value.type == "crypto_asset"
    assert error.value.layer == "crypto_asset"  # the older name, kept as an alias


def test_resolve_warnings_name_file_and_type(multichannel):
    with pytest.warns(cryptomatte.CryptomatteWarning) as record:
        matte = multichannel.matte("crypto_asset", "nothing*, unknown_name")
    assert matte.sum() == 0.0
    texts = [str(w.message) for w in record]
    assert f"{MULTICHANNEL}: crypto_asset: nothing* matches no name in the manifest" in texts
    assert any(t.startswith(f"{MULTICHANNEL}: crypto_asset: unknown_name is not in the manifest") for t in texts)


CLI = os.environ.get("CRYPTOMATTE_CLI", "")


@pytest.mark.skipif(not (CLI and os.path.exists(CLI)), reason="the cryptomatte CLI is not built")
@pytest.mark.parametrize("layer,select", [("nope", "a"), ("crypto_asset", '"abc')])
def test_same_message_as_the_cli(tmp_path, layer, select):
    result = subprocess.run([CLI, "extract", str(MULTICHANNEL), "--layer", layer, "--select", select,
                             "-o", str(tmp_path / "out.exr")], capture_output=True, text=True)
    assert result.returncode == 1
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.open(MULTICHANNEL).matte(layer, select)
    # The same text; for a type that is not there the CLI adds how to choose one (its -l flag).
    hint = " (with -l)" if layer == "nope" else ""
    assert result.stderr == f"cryptomatte: error: {error.value}{hint}\n"


@pytest.mark.skipif(not (CLI and os.path.exists(CLI)), reason="the cryptomatte CLI is not built")
def test_missing_file_same_message_as_the_cli(tmp_path):
    path = tmp_path / "missing.exr"
    result = subprocess.run([CLI, "info", str(path)], capture_output=True, text=True)
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.open(path)
    assert f"cryptomatte: error: {error.value}\n" in result.stderr
