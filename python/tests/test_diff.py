"""cryptomatte.diff: the semantic diff as a dict, the report `cryptomatte diff --json` prints."""
import cryptomatte
import pytest

from conftest import CORNELL, CORNELL_SUMS, MULTICHANNEL, SAMPLES


def test_a_file_equals_itself(cornell):
    report = cryptomatte.diff(cornell, cornell)
    assert report["verdict"] == "pass"
    (t,) = report["types"]
    assert t["type"] == "uCryptoWildcard"
    assert [n["name"] for n in t["names"]] == sorted(CORNELL_SUMS)
    for n in t["names"]:
        assert n["max_abs"] == 0.0
        assert n["sum_a"] == pytest.approx(CORNELL_SUMS[n["name"]], abs=1e-3)
    assert t["only_in_a"] == [] and t["manifest_differences"] == []


def test_the_next_frame_differs_and_the_paths_form():
    second = SAMPLES / "second_frame" / "cornellBox_CryptoWildcard.0002.exr"
    report = cryptomatte.diff(CORNELL, second, type="uCryptoWildcard")
    assert report["a"] == str(CORNELL) and report["b"] == str(second)
    assert report["verdict"] == "fail"
    (t,) = report["types"]
    assert t["totals"]["verdict"] == "fail"
    # Frame 2 has a sphere frame 1 has not: its name is only in B, its matte only in B's pixels.
    assert "sphere_*_1" in t["only_in_b"]
    for n in t["names"]:
        if n["name"] in t["only_in_b"]:
            assert n["sum_a"] == 0.0 and n["sum_b"] > 0.0 and n["verdict"] == "fail"
        else:
            assert n["sum_a"] == pytest.approx(CORNELL_SUMS[n["name"]], abs=1e-3)
        assert n["max_abs"] <= 1.0 + 1e-6
    # Thresholds as idiff's: with every pixel allowed to differ by up to 1.01, only the name
    # that B alone holds is left, a warning.
    allowed = cryptomatte.diff(CORNELL, second, fail=1.01, warn=1.01)
    assert allowed["verdict"] == "warn"
    assert [n["verdict"] for n in allowed["types"][0]["names"]] == ["pass"] * 8
    # A selection compares only the names it selects.
    selected = cryptomatte.diff(CORNELL, second, select="sphere_?_*")["types"][0]["names"]
    assert [n["name"] for n in selected] == ["sphere_*_1", "sphere_?_2"]  # '?' is a wildcard too
    selected = cryptomatte.diff(CORNELL, second, select=r"sphere_\?_2")["types"][0]["names"]
    assert [n["name"] for n in selected] == ["sphere_?_2"]


def test_no_common_type_raises():
    with pytest.raises(cryptomatte.Error, match="no Cryptomatte type is in both files"):
        cryptomatte.diff(CORNELL, MULTICHANNEL)


def test_a_region_compares_only_its_pixels():
    second = SAMPLES / "second_frame" / "cornellBox_CryptoWildcard.0002.exr"
    (t,) = cryptomatte.diff(CORNELL, second, select="has_*", region=(600, 380, 609, 389))["types"]
    assert t["region"] == [600, 380, 609, 389]
    assert t["pixels"] == 100
    # The union of the display windows, when no region is given.
    (whole,) = cryptomatte.diff(CORNELL, second, select="has_*")["types"]
    xmin, ymin, xmax, ymax = whole["region"]
    assert whole["pixels"] == (xmax - xmin + 1) * (ymax - ymin + 1) > 100
    sums = {n["name"]: n["sum_a"] for n in t["names"]}
    # has_*_asterisk covers every pixel of that 10 x 10 square in frame 1.
    assert sums["has_*_asterisk"] == pytest.approx(100.0, abs=1e-4)
