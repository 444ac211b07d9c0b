"""Shared fixtures: the bundled Psyop samples and the built module.

ctest sets PYTHONPATH to the folder of the built module and CRYPTOMATTE_SOURCE_DIR to the
source tree; run by hand with
    PYTHONPATH=build/python python3 -m pytest -q python/tests
"""
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(
    os.environ.get("CRYPTOMATTE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SAMPLES = SOURCE_DIR / "samples" / "psyop"

CORNELL = SAMPLES / "cornellBox_CryptoWildcard.0001.exr"
MULTICHANNEL = SAMPLES / "multichannel.exr"
SIDECAR = SAMPLES / "sidecar_manifest.exr"

# Per-name matte sums over the display window of cornellBox (docs/conformance.md).
CORNELL_SUMS = {
    "has_n_asterisk": 105228.7475,
    "Rect_]_left": 60322.0764,
    "Rect_[]_right": 51411.4461,
    "rect_[_top": 37942.0574,
    "has_*_asterisk": 37868.6224,
    "rect_][_bot": 30633.2831,
    "sphere_?_2": 12589.8812,
}


@pytest.fixture(scope="session")
def cornell():
    import cryptomatte
    return cryptomatte.open(CORNELL)


@pytest.fixture(scope="session")
def cornell_frame(cornell):
    import cryptomatte
    return cryptomatte.load_frame(cornell)


@pytest.fixture(scope="session")
def multichannel():
    import cryptomatte
    return cryptomatte.open(MULTICHANNEL)
