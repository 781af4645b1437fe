"""Occupancy images (PNG/PGM/BMP), text rows, format detection and read_map/write_map."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
from neurofield.core.maps import (
    MapData,
    decode_image,
    detect_format,
    encode_map,
    read_image_map,
    read_map,
    read_text_map,
    write_image_map,
    write_map,
    write_text_map,
)
from PIL import Image


def _random_free(shape=(9, 13), seed=0):
    return np.random.default_rng(seed).random(shape) > 0.35


@pytest.mark.parametrize("ext", ["png", "pgm", "bmp"])
def test_image_round_trip_is_exact(tmp_path, ext):
    free = _random_free()
    path = tmp_path / f"m.{ext}"
    write_image_map(path, free)
    back = read_image_map(path)
    assert back.dtype == bool and back.shape == free.shape
    assert np.array_equal(back, free)


def test_pgm_writer_produces_binary_p5(tmp_path):
    write_image_map(tmp_path / "m.pgm", np.array([[True, False, True]]))
    data = (tmp_path / "m.pgm").read_bytes()
    assert data.startswith(b"P5")
    assert data.endswith(bytes([255, 0, 255]))


def test_threshold_default_half_and_negate(tmp_path):
    grey = np.array([[0, 126, 127, 128, 129, 255]], dtype=np.uint8)
    Image.fromarray(grey, mode="L").save(tmp_path / "g.png")
    # p = (255 - v) / 255; blocked when p > 0.5, i.e. v <= 127.
    assert read_image_map(tmp_path / "g.png").tolist() == [[False, False, False, True, True, True]]
    # negate: p = v / 255, blocked when v >= 128.
    assert read_image_map(tmp_path / "g.png", negate=True).tolist() == [
        [True, True, True, False, False, False]
    ]
    # threshold 0.1: blocked when (255 - v) / 255 > 0.1, i.e. v < 229.5.
    assert read_image_map(tmp_path / "g.png", threshold=0.1).tolist() == [
        [False, False, False, False, False, True]
    ]


def test_colour_is_averaged_to_grey(tmp_path):
    rgb = np.array([[[255, 0, 0], [255, 255, 0], [0, 0, 0], [255, 255, 255]]], dtype=np.uint8)
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "c.png")
    # means: 85 (p = 0.667), 170 (p = 0.333), 0, 255
    assert read_image_map(tmp_path / "c.png").tolist() == [[False, True, False, True]]
    assert read_image_map(tmp_path / "c.png", threshold=0.7).tolist() == [[True, True, False, True]]
    rgba = np.concatenate([rgb, np.full((1, 4, 1), 7, dtype=np.uint8)], axis=2)
    Image.fromarray(rgba, mode="RGBA").save(tmp_path / "a.png")
    assert read_image_map(tmp_path / "a.png").tolist() == [[False, True, False, True]]


def test_palette_bilevel_and_16_bit_images(tmp_path):
    free = _random_free((5, 6), seed=2)
    img = Image.fromarray(np.where(free, 255, 0).astype(np.uint8), mode="L")
    img.convert("P").save(tmp_path / "p.png")
    img.convert("1").save(tmp_path / "b.bmp")
    Image.fromarray(np.where(free, 65535, 0).astype(np.uint16)).save(tmp_path / "w.png")
    for name in ("p.png", "b.bmp", "w.png"):
        assert np.array_equal(read_image_map(tmp_path / name), free), name


def _png_header_only(width: int, height: int) -> bytes:
    """A PNG whose header claims width x height but whose pixel data is cut off."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body))
            + kind
            + body
            + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 8))


def test_oversized_image_is_refused_from_its_header_before_decoding(tmp_path):
    # 5000 x 5000 = 25e6 cells > the 4096 x 4096 default; the data is truncated, so a decode
    # attempt would fail with a different message.
    (tmp_path / "big.png").write_bytes(_png_header_only(5000, 5000))
    with pytest.raises(ValueError, match=r"big\.png: map is 5000 x 5000 = 25000000 cells, more"):
        read_image_map(tmp_path / "big.png")


def test_decompression_bomb_is_a_clear_error(tmp_path):
    (tmp_path / "bomb.png").write_bytes(_png_header_only(100_000, 100_000))
    with pytest.raises(ValueError, match=r"bomb\.png: image is too large to decode safely"):
        read_image_map(tmp_path / "bomb.png")


def test_damaged_and_non_images_are_clear_errors(tmp_path):
    good = io.BytesIO()
    Image.fromarray(np.zeros((40, 40), dtype=np.uint8)).save(good, format="PNG")
    (tmp_path / "cut.png").write_bytes(_png_header_only(40, 40))
    (tmp_path / "junk.png").write_bytes(b"hello, not a picture")
    with pytest.raises(ValueError, match=r"cut\.png: image data is damaged or truncated"):
        read_image_map(tmp_path / "cut.png")
    with pytest.raises(ValueError, match=r"^junk\.png: not a PNG image$"):
        read_image_map(tmp_path / "junk.png")
    with pytest.raises(ValueError, match=r"cut\.png: threshold must be in \[0, 1\], got 1\.5"):
        read_image_map(tmp_path / "cut.png", threshold=1.5)


def test_text_map_round_trip_and_errors(tmp_path):
    free = _random_free((4, 7), seed=3)
    write_text_map(tmp_path / "m.txt", free)
    assert np.array_equal(read_text_map(tmp_path / "m.txt"), free)
    (tmp_path / "bad.txt").write_text("...\n.x.\n")
    with pytest.raises(ValueError, match=r"bad\.txt: row 1, column 1: unknown character 'x'"):
        read_text_map(tmp_path / "bad.txt")
    (tmp_path / "ragged.txt").write_text("...\n..\n")
    with pytest.raises(ValueError, match=r"ragged\.txt: row 1 has 2 cells, row 0 has 3"):
        read_text_map(tmp_path / "ragged.txt")
    (tmp_path / "empty.txt").write_text("\n\n")
    with pytest.raises(ValueError, match=r"empty\.txt: no map rows"):
        read_text_map(tmp_path / "empty.txt")


def test_detect_format_by_extension_then_content(tmp_path):
    free = _random_free((3, 4))
    contents = {
        "a": encode_map(free, "png")["map.png"],
        "b": encode_map(free, "pgm")["map.pgm"],
        "c": encode_map(free, "bmp")["map.bmp"],
        "d": encode_map(free, "movingai")["map.map"],
        "e": encode_map(free, "txt")["map.txt"],
        "f": b"image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n",
    }
    expected = {"a": "image", "b": "image", "c": "image", "d": "movingai", "e": "txt", "f": "ros"}
    for stem, data in contents.items():
        (tmp_path / stem).write_bytes(data)
        assert detect_format(tmp_path / stem) == expected[stem], stem
    assert detect_format(tmp_path / "x.yml") == "ros"
    assert detect_format(tmp_path / "x.PGM") == "image"
    (tmp_path / "z").write_bytes(b"hello world")
    with pytest.raises(ValueError, match=r"z: cannot tell the map format"):
        detect_format(tmp_path / "z")
    with pytest.raises(ValueError, match=r"a\.map\.scen: is a MovingAI scenario list"):
        detect_format(tmp_path / "a.map.scen")


@pytest.mark.parametrize("fmt", ["txt", "png", "pgm", "bmp", "movingai", "ros"])
def test_write_map_then_read_map_round_trip_every_format(tmp_path, fmt):
    free = _random_free((6, 10), seed=5)
    ext = {"movingai": "map", "ros": "yaml"}.get(fmt, fmt)
    written = write_map(tmp_path / f"m.{ext}", free)
    assert written[0] == tmp_path / f"m.{ext}"
    data = read_map(written[0])
    assert isinstance(data, MapData)
    assert np.array_equal(data.free, free)
    if fmt == "ros":
        assert written[1] == tmp_path / "m.pgm"
        assert data.resolution == 0.05 and data.origin == (0.0, 0.0, 0.0)
        assert not data.unknown.any()
    else:
        assert not data.has_world


def test_read_map_missing_file_and_unknown_format(tmp_path):
    with pytest.raises(ValueError, match=r"nope\.png: no such file"):
        read_map(tmp_path / "nope.png")
    (tmp_path / "m.txt").write_text("..\n")
    with pytest.raises(ValueError, match="format must be one of txt, image, ros, movingai"):
        read_map(tmp_path / "m.txt", format="jpeg")
    with pytest.raises(ValueError, match=r"has no world frame"):
        read_map(tmp_path / "m.txt").cell_to_world((0, 0))


def _png_with_rows(width: int, height: int, rows: int, *, interlace: bool = False) -> bytes:
    """A grey PNG whose zlib stream holds only ``rows`` white rows (a valid stream)."""
    raw = (b"\x00" + b"\xff" * width) * rows
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 1 if interlace else 0)

    def chunk(kind: bytes, body: bytes) -> bytes:
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def test_a_png_whose_data_ends_early_is_refused_not_filled_with_obstacles(tmp_path):
    (tmp_path / "short.png").write_bytes(_png_with_rows(100, 100, 1))
    with pytest.raises(ValueError, match=r"^short\.png: image data is truncated \(101 of 10100"):
        read_image_map(tmp_path / "short.png")
    (tmp_path / "whole.png").write_bytes(_png_with_rows(100, 100, 100))
    assert read_image_map(tmp_path / "whole.png").all()
    for shape in ((1, 1), (3, 5), (9, 17), (40, 33)):  # interlaced ones are complete too
        buf = io.BytesIO()
        grey = np.random.default_rng(0).integers(0, 256, size=shape).astype(np.uint8)
        Image.fromarray(grey).save(buf, format="PNG", interlace=1)
        (tmp_path / "i.png").write_bytes(buf.getvalue())
        np.testing.assert_array_equal(read_image_map(tmp_path / "i.png"), grey >= 127.5)


@pytest.mark.parametrize(
    ("name", "pil_format", "detail"),
    [
        ("m.png", "GIF", "m.png: not a PNG image"),
        ("m.png", "TIFF", "m.png: not a PNG image"),
        ("m.bmp", "ICO", "m.bmp: not a BMP image"),
        ("m.pgm", "PNG", "m.pgm: not a PGM/PPM image"),
    ],
)
def test_only_the_format_the_name_says_is_decoded(tmp_path, name, pil_format, detail):
    buf = io.BytesIO()
    Image.new("L", (16, 16), 255).save(buf, format=pil_format)
    (tmp_path / name).write_bytes(buf.getvalue())
    with pytest.raises(ValueError) as info:
        read_image_map(tmp_path / name)
    assert str(info.value) == detail


def test_postscript_never_reaches_pillows_eps_plugin(tmp_path):
    (tmp_path / "m.png").write_bytes(b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 10 10\n")
    with pytest.raises(ValueError, match=r"^m\.png: not a PNG image$"):
        read_image_map(tmp_path / "m.png")
    image = decode_image(_png_with_rows(4, 2, 2), name="upload")  # no suffix: PNG/PGM/BMP
    assert image[0].shape == (2, 4)


def test_no_pillow_plugin_outside_the_allow_list_is_even_asked(monkeypatch):
    # Every plugin Pillow would try (its accept test, then its parser) is replaced by a spy:
    # a file of any other format, named or not, must be refused without one being consulted.
    from neurofield.core.maps._image import IMAGE_FORMATS  # the private allow-list itself

    Image.init()
    asked: list[str] = []

    def spy(fmt, fn):
        def wrapped(*args, **kwargs):
            asked.append(fmt)
            return fn(*args, **kwargs) if fn is not None else False

        return wrapped

    for fmt, (factory, accept) in list(Image.OPEN.items()):
        if fmt not in IMAGE_FORMATS:
            monkeypatch.setitem(Image.OPEN, fmt, (spy(fmt, factory), spy(fmt, accept)))
    files = [(b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 10 10\n", n) for n in ("m.png", "x")]
    for fmt, name in (("GIF", "m.png"), ("GIF", "x"), ("ICO", "m.bmp"), ("TIFF", "x")):
        buf = io.BytesIO()
        Image.new("L", (16, 16), 255).save(buf, format=fmt)
        files.append((buf.getvalue(), name))
    for data, name in files:
        with pytest.raises(
            ValueError, match=r"^(m\.png|m\.bmp|x): not a (PNG|BMP|PNG or PGM/PPM or BMP) image$"
        ):
            decode_image(data, name=name)
    assert asked == []


def test_a_bmp_with_a_negative_width_is_invalid_not_too_large(tmp_path):
    header = struct.pack("<2sIHHI", b"BM", 54 + 400, 0, 0, 54)
    info = struct.pack("<IiiHHIIiiII", 40, -10, 10, 1, 32, 0, 400, 0, 0, 0, 0)
    (tmp_path / "n.bmp").write_bytes(header + info + b"\x00" * 400)
    with pytest.raises(ValueError) as err:
        read_image_map(tmp_path / "n.bmp")
    assert type(err.value) is ValueError  # not MapTooLarge (413)
    assert str(err.value) == "n.bmp: not a valid BMP (width -10)"


def test_a_png_without_its_iend_chunk_is_refused_as_cut_short(tmp_path):
    """Decided (issue 25): a PNG must end with IEND, even when its pixel rows are all
    there; a file without it was cut short or made by hand, and a truncated image is
    refused (the same rule as missing rows)."""
    whole = _png_with_rows(20, 10, 10)
    (tmp_path / "whole.png").write_bytes(whole)
    assert read_image_map(tmp_path / "whole.png").shape == (10, 20)
    (tmp_path / "cut.png").write_bytes(whole[:-12])  # every row, no IEND
    with pytest.raises(ValueError, match=r"^cut\.png: the PNG ends before its IEND chunk"):
        read_image_map(tmp_path / "cut.png")
    (tmp_path / "half.png").write_bytes(whole[:-6])  # half an IEND chunk
    with pytest.raises(ValueError, match=r"^half\.png: the PNG ends before its IEND chunk"):
        read_image_map(tmp_path / "half.png")
