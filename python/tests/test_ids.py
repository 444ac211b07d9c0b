"""IDs: MurmurHash3_x86_32, the exponent fix, hex and <float> forms."""
import math

import numpy as np
import pytest

import cryptomatte


def g12(value):
    return "%.12g" % value


def test_murmur3_spec_vectors():
    assert cryptomatte.murmur3_32("torus") == 0xF19C73FD == 4053562365
    assert cryptomatte.murmur3_32("равнина") == 0x9623511E
    assert cryptomatte.murmur3_32("torus".encode()) == 0xF19C73FD
    assert cryptomatte.murmur3_32("равнина".encode("utf-8")) == 0x9623511E
    assert cryptomatte.murmur3_32("") == 0
    assert cryptomatte.murmur3_32("hello") == 0x248BFA47


def test_hash_name_float_vectors():
    assert g12(cryptomatte.hash_name("torus")) == "-1.54943624832e+30"
    assert g12(cryptomatte.hash_name("равнина")) == "-1.31926312124e-25"
    assert g12(cryptomatte.hash_name("cube")) == "-4.08461912519e+15"
    assert g12(cryptomatte.hash_name("mädchen")) == "6.23612982116e+25"
    # The result is exactly a float32, as the pixels store it.
    assert np.float32(cryptomatte.hash_name("torus")) == cryptomatte.hash_name("torus")


def test_exponent_fix():
    assert cryptomatte.murmur3_32("obj520") == 0x7FBB01ED
    assert cryptomatte.apply_exponent_fix(0x7FBB01ED) == 0x7F3B01ED
    assert math.isfinite(cryptomatte.hash_name("obj520"))
    assert cryptomatte.name_to_hex("obj520") == "7f3b01ed"
    assert cryptomatte.apply_exponent_fix(0xF19C73FD) == 0xF19C73FD


def test_hex_and_float_forms():
    assert cryptomatte.name_to_hex("torus") == "f19c73fd"
    assert g12(cryptomatte.hex_to_float("f19c73fd")) == "-1.54943624832e+30"
    assert cryptomatte.hex_to_float("F19C73FD") == cryptomatte.hash_name("torus")
    assert cryptomatte.float_to_hex(cryptomatte.hash_name("torus")) == "f19c73fd"
    assert cryptomatte.float_to_hex(123.45) == "42f6e666"
    assert cryptomatte.float_to_id(123.45) == 0x42F6E666
    assert cryptomatte.id_to_float(0x42F6E666) == np.float32(123.45)
    assert cryptomatte.format_float_id(123.45) == "<123.449996948>"
    assert cryptomatte.format_float_id("42f6e666") == "<123.449996948>"
    assert cryptomatte.parse_float_id("<123.45>") == np.float32(123.45)
    assert cryptomatte.parse_float_id("nope") is None
    with pytest.raises(ValueError, match="not 8 hex digits"):
        cryptomatte.hex_to_float("0x42c967")
