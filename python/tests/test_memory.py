"""Results that fit in memory: the dense budget, per-name cropped mattes, and label maps."""
import numpy as np
import pytest

import cryptomatte
from conftest import CORNELL_SUMS, MULTICHANNEL

TYPE = "uCryptoWildcard"


@pytest.fixture
def small_budget():
    before = cryptomatte.dense_budget_mb()
    cryptomatte.set_dense_budget_mb(1)
    yield
    cryptomatte.set_dense_budget_mb(before)


def test_a_dense_result_over_the_budget_is_refused_with_the_way_out(cornell, small_budget):
    names = cornell.type(TYPE).manifest.names()
    with pytest.raises(cryptomatte.Error) as error:
        cornell.mattes(TYPE, names)
    assert str(error.value) == (
        f"{cornell.path}: {TYPE}: 7 mattes of 960x540 need 13.8 MB as float32 arrays, over the dense "
        "budget of 1.0 MB (cryptomatte.set_dense_budget_mb); use File.cropped_mattes (each name over its "
        "own box), File.labels (one label map) or a smaller region")
    assert error.value.reason.startswith("7 mattes of 960x540")
    # The ranks are dense too: 12 planes over the data window, 626x540.
    with pytest.raises(cryptomatte.Error, match="12 rank planes of 626x540 need 15.5 MB"):
        cornell.ranks(TYPE)
    # A region within the budget is fine.
    assert cornell.mattes(TYPE, names, region=(0, 0, 99, 99)).shape == (7, 100, 100)


def test_the_budget_is_a_setting(small_budget):
    assert cryptomatte.dense_budget_mb() == pytest.approx(1.0)
    with pytest.raises(ValueError, match="expected megabytes >= 0"):
        cryptomatte.set_dense_budget_mb(-1)


def test_cropped_mattes_per_manifest_name_hold_the_dense_pixels(cornell):
    t = cornell.type(TYPE)
    cropped = cornell.cropped_mattes(TYPE)
    assert len(cropped) == len(t.manifest)
    dense = cornell.mattes(TYPE, [cryptomatte.escape_wildcards(n) for n in t.manifest.names()])
    for name, (box, array), full in zip(t.manifest.names(), cropped, dense):
        assert array.shape == (box[3] - box[1] + 1, box[2] - box[0] + 1)
        assert float(array.sum(dtype=np.float64)) == pytest.approx(CORNELL_SUMS[name], abs=0.05)
        np.testing.assert_array_equal(array, full[box[1]:box[3] + 1, box[0]:box[2] + 1])
        outside = full.copy()
        outside[box[1]:box[3] + 1, box[0]:box[2] + 1] = 0
        assert not outside.any(), name
    assert cropped[0][0] == (208, 0, 750, 84)  # rect_[_top, the first manifest name


def test_cropped_mattes_of_given_lists_and_of_nothing(cornell, small_budget):
    with pytest.warns(cryptomatte.CryptomatteWarning, match="nothing_here is not in the manifest"):
        (box, array), (none_box, empty) = cornell.cropped_mattes(TYPE, ["sphere*", "nothing_here"])
    assert box == (307, 305, 435, 434)
    assert float(array.sum(dtype=np.float64)) == pytest.approx(CORNELL_SUMS["sphere_?_2"], abs=0.05)
    assert none_box is None and empty.shape == (0, 0)
    with pytest.raises(TypeError, match="not a str"):
        cornell.cropped_mattes(TYPE, "sphere*")


def test_cropped_boxes_over_the_budget_are_refused_before_the_pixels(cornell):
    before = cryptomatte.dense_budget_mb()
    cryptomatte.set_dense_budget_mb(0.1)
    try:
        with pytest.raises(cryptomatte.Error, match=r"the boxes of 7 mattes need 1\.6 MB .*split the matte lists"):
            cornell.cropped_mattes(TYPE)
    finally:
        cryptomatte.set_dense_budget_mb(before)


def reference_labels(ids, coverages):
    """The dominant ID of every pixel, by numpy: coverage summed per ID, background as ID 0."""
    bits = ids.view(np.uint32)
    ranks = bits.shape[0]
    summed = np.zeros_like(coverages)
    for r in range(ranks):
        for s in range(ranks):
            summed[r] += np.where(bits[s] == bits[r], coverages[s], np.float32(0))
    live = (bits != 0) & (coverages != 0)
    total = np.zeros(coverages.shape[1:], np.float32)
    for r in range(ranks):
        total += np.where(live[r], coverages[r], np.float32(0))
    best_cov = np.float32(1) - total
    best_id = np.zeros(total.shape, np.uint32)
    for r in range(ranks):
        better = live[r] & ((summed[r] > best_cov) | ((summed[r] == best_cov) & (bits[r] < best_id)))
        best_cov = np.where(better, summed[r], best_cov)
        best_id = np.where(better, bits[r], best_id)
    return best_id


def test_labels_are_the_dominant_id_by_summed_coverage(cornell):
    labels, table = cornell.labels(TYPE)
    assert labels.dtype == np.uint32 and labels.shape == (540, 960)
    ranks = cornell.ranks(TYPE)
    x0, y0, x1, y1 = ranks.window
    ids = np.stack([ranks.ids(r) for r in range(ranks.rank_count)])
    coverages = np.stack([ranks.coverages(r) for r in range(ranks.rank_count)])
    expected = reference_labels(ids, coverages)
    by_label = np.array([0] + [int(e["hex"], 16) for e in table], np.uint32)
    np.testing.assert_array_equal(by_label[labels[y0:y1 + 1, x0:x1 + 1]], expected)
    assert not labels[:, :x0].any() and not labels[:, x1 + 1:].any()
    # The table: ascending IDs, names from the manifest, what each label wins.
    assert [e["hex"] for e in table] == sorted(e["hex"] for e in table)
    assert [e["label"] for e in table] == list(range(1, len(table) + 1))
    counts = np.bincount(labels.ravel(), minlength=len(table) + 1)
    for e in table:
        assert e["pixels"] == counts[e["label"]]
        assert e["names"] == cornell.type(TYPE).manifest.names_for(e["hex"])
    sphere = next(e for e in table if e["names"] == ["sphere_?_2"])
    assert (sphere["hex"], sphere["pixels"]) == ("86de553a", 12589)
    assert sphere["coverage"] == pytest.approx(12507.758, abs=0.01)


def test_labels_of_a_selection_leave_the_others_unlabelled(cornell):
    everything, table = cornell.labels(TYPE)
    sphere_label = next(e["label"] for e in table if e["names"] == ["sphere_?_2"])
    labels, only = cornell.labels(TYPE, "sphere*")
    assert [e["names"] for e in only] == [["sphere_?_2"]]
    np.testing.assert_array_equal(labels == 1, everything == sphere_label)
    # Labels are numbered per call; the IDs under them are the same.
    region, region_table = cornell.labels(TYPE, region=(300, 300, 309, 309))
    hex_of = lambda labels, table: np.array([""] + [e["hex"] for e in table])[labels]
    np.testing.assert_array_equal(hex_of(region, region_table), hex_of(everything, table)[300:310, 300:310])


def test_a_name_a_typo_away_suggests_the_manifest_name(cornell):
    with pytest.warns(cryptomatte.CryptomatteWarning) as record:
        cornell.matte(TYPE, "has_n_asteriks")
    assert str(record[0].message) == (
        f"{cornell.path}: {TYPE}: has_n_asteriks is not in the manifest; selecting its hash "
        "<7.14803590072e-24>; did you mean has_n_asterisk?")


def test_type_stats_are_the_figures_of_what_the_frame_holds(cornell):
    (t,) = cornell.types
    s = t.stats()
    assert set(s) == {"id", "name", "pixels", "area", "top_pixels", "bbox"}
    assert sorted(s["name"]) == sorted(CORNELL_SUMS)
    assert s["id"].dtype == np.uint32 and list(s["id"]) == sorted(s["id"])
    assert s["bbox"].shape == (7, 4) and s["bbox"].dtype == np.int32
    for k, name in enumerate(s["name"]):
        # Each name's area is the sum of its matte (docs/conformance.md's figures).
        assert s["area"][k] == pytest.approx(CORNELL_SUMS[name], abs=1e-3)
        assert int(s["id"][k]) == int(np.float32(cryptomatte.hash_name(name)).view(np.uint32))
        assert s["top_pixels"][k] <= s["pixels"][k]
    k = s["name"].index("has_*_asterisk")
    assert (s["pixels"][k], s["top_pixels"][k]) == (38872, 37872)
    assert list(s["bbox"][k]) == [547, 273, 710, 520]
    # The pixels holding it, counted from the matte itself: where it is above zero.
    matte = cornell.matte("", r'"has_\*_asterisk"')
    assert int((matte > 0).sum()) == s["pixels"][k]
    # A region: only its pixels.
    part = t.stats(region=(547, 273, 556, 282))
    kk = part["name"].index("has_*_asterisk")
    assert part["pixels"][kk] <= 100 and tuple(part["bbox"][kk]) == (547, 273, 556, 282)


def test_type_tree_nests_the_names_by_namespace():
    f = cryptomatte.open(MULTICHANNEL)
    material = next(t for t in f.types if t.name == "crypto_material")
    root = material.tree()
    assert root["path"] == "" and root["names"] == 4 and not root["is_name"]
    (shop,) = root["children"]
    assert (shop["label"], shop["names"]) == ("/shop", 4)
    assert [c["label"] for c in shop["children"]] == ["/mat1", "/mat2", "/mat3"]
    mat3 = shop["children"][2]
    leaves = [(c["path"], c["is_name"], c["hex"]) for c in mat3["children"]]
    assert leaves == [("/shop/mat3/standard_surface1", True, "0247c000"),
                      ("/shop/mat3/standard_surface1_3", True, "f5809b3a")]
    # Other separators: none here splits the names.
    flat = material.tree(separators=".")
    assert [c["is_name"] for c in flat["children"]] == [True] * 4
    with pytest.raises(cryptomatte.Error, match="must be ASCII"):
        material.tree(separators="é")
