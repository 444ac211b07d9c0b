"""The matte-list grammar: parse, format, entries, resolve, wildcards."""
import warnings

import pytest

import cryptomatte
from conftest import CORNELL_SUMS

INTEROP_LIST = (r'''str, "str with space", "single 'quotes'", "with_a,_comma", '''
                r'''"with comma, and \"quotes\"", <123.45>, " space_in_front", "space_at_end ", '''
                r'''"has_escape\\chars", "cyrillic равнина"''')

INTEROP_ENTRIES = [
    ("name", "str", False),
    ("name", "str with space", False),
    ("name", "single 'quotes'", False),
    ("name", "with_a,_comma", False),
    ("name", 'with comma, and "quotes"', False),
    ("id", "123.45", False),
    ("name", " space_in_front", False),
    ("name", "space_at_end ", False),
    ("name", "has_escape\\chars", False),
    ("name", "cyrillic равнина", False),
]


def test_interop_list_round_trip():
    matte_list = cryptomatte.MatteList.parse(INTEROP_LIST)
    assert len(matte_list) == 10
    assert matte_list.entries == INTEROP_ENTRIES
    assert matte_list.format() == INTEROP_LIST
    assert str(matte_list) == INTEROP_LIST
    assert cryptomatte.parse_matte_list(INTEROP_LIST) == INTEROP_ENTRIES
    assert cryptomatte.format_matte_list(INTEROP_ENTRIES) == INTEROP_LIST
    assert cryptomatte.format_matte_list(cryptomatte.parse_matte_list(INTEROP_LIST)) == INTEROP_LIST
    assert cryptomatte.MatteList(INTEROP_ENTRIES) == matte_list
    assert cryptomatte.MatteList(INTEROP_LIST) == matte_list


def test_entries_are_named_tuples():
    entry = cryptomatte.parse_matte_list(r'-sphere_*, "a b", <1.5>')[0]
    assert isinstance(entry, cryptomatte.MatteEntry)
    assert (entry.kind, entry.text, entry.exclude) == ("pattern", "sphere_*", True)
    assert cryptomatte.parse_matte_list(r'-sphere_*, "a b", <1.5>')[1:] == [
        ("name", "a b", False), ("id", "1.5", False)]


def test_resolve_without_manifest_hashes_names():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cryptomatte.CryptomatteWarning)
        ids = cryptomatte.MatteList.parse(INTEROP_LIST).resolve()
    assert len(ids) == 10
    assert cryptomatte.name_to_hex("cyrillic равнина") in ids
    assert "42f6e666" in ids  # <123.45>


def test_resolve_against_the_cornell_manifest(cornell):
    manifest = cornell.type().manifest
    hexes = cryptomatte.MatteList.parse("*Rect*").resolve(manifest)
    assert hexes == {manifest.find("Rect_[]_right"), manifest.find("Rect_]_left")}
    floats = cryptomatte.MatteList.parse("*rect*").resolve(manifest, floats=True)
    assert floats == sorted(cryptomatte.hex_to_float(manifest.find(n)) for n in ["rect_[_top", "rect_][_bot"])
    # Only exclusions: every name but those.
    assert len(cryptomatte.MatteList.parse("-has_*").resolve(manifest)) == len(CORNELL_SUMS) - 2


def test_resolve_warnings():
    with pytest.warns(cryptomatte.CryptomatteWarning, match="nothing_here\\* matches no name"):
        cryptomatte.MatteList.parse("nothing_here*").resolve(cryptomatte.Manifest())


def test_expanded_like_the_gizmo(cornell):
    manifest = cornell.type().manifest
    assert cryptomatte.MatteList(r'"has_\*_asterisk", sphere_*').expanded(manifest).format() == \
        r'"has_\*_asterisk", "sphere_\?_2"'
    assert cryptomatte.MatteList("*Rect*").expanded(manifest).format() == r'"Rect_\[\]_right", "Rect_\]_left"'


def test_add_and_remove():
    matte_list = cryptomatte.MatteList()
    assert len(matte_list) == 0 and matte_list.format() == ""
    matte_list.add("bunny")
    matte_list.add(("id", "123.45"))
    matte_list.add(("pattern", "sphere_*", True))
    assert matte_list.format() == "bunny, <123.45>, -sphere_*"
    assert matte_list.remove("<123.449996948>")  # IDs compare by bits
    assert not matte_list.remove("cat")
    assert matte_list.format() == "bunny, -sphere_*"
    with pytest.raises(ValueError, match="kind 'glob' is not one of"):
        matte_list.add(("glob", "x"))


def test_wildcards():
    assert cryptomatte.wildcard_match(r"has_\*_asterisk", "has_*_asterisk")
    assert not cryptomatte.wildcard_match(r"has_\*_asterisk", "has_n_asterisk")
    assert cryptomatte.wildcard_match("has_*_asterisk", "has_n_asterisk")
    assert cryptomatte.wildcard_match("sphere_?_2", "sphere_?_2")
    assert cryptomatte.wildcard_match("[!a]bc", "xbc")
    assert not cryptomatte.wildcard_match("flower?", "flower25")
    assert cryptomatte.escape_wildcards("Rect_[]_right") == r"Rect_\[\]_right"


def test_parse_errors():
    with pytest.raises(cryptomatte.Error) as error:
        cryptomatte.MatteList.parse("a,,b")
    assert str(error.value) == "matte list: empty entry at column 3"
    with pytest.raises(cryptomatte.Error, match="^matte list: unterminated quote at column 1$"):
        cryptomatte.parse_matte_list('"abc')
