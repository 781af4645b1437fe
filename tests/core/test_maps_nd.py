"""Maps of any ndim on disk: ``.npy``, MovingAI ``.3dmap`` voxels and 3-D text slices."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from neurofield.core.maps import (
    FORMAT_NDIM,
    MapTooLarge,
    decode_npy_map,
    detect_format,
    encode_map,
    format_text_map,
    format_voxel_map,
    parse_text_map,
    parse_voxel_map,
    read_map,
    write_map,
)

from neurofield import core


def nd_maps(min_dims=1, max_dims=4, max_side=6):
    shapes = st.lists(st.integers(1, max_side), min_size=min_dims, max_size=max_dims)
    return shapes.flatmap(lambda s: arrays(bool, tuple(s)))


def voxel_text_by_hand(free):
    """The .3dmap text written the slow way: a loop over every voxel in C order."""
    x_size, y_size, z_size = free.shape
    lines = [f"voxel {x_size} {y_size} {z_size}"]
    for x in range(x_size):
        for y in range(y_size):
            for z in range(z_size):
                if not free[x, y, z]:
                    lines.append(f"{x} {y} {z}")
    return "\n".join(lines) + "\n"


def voxel_free_by_hand(text):
    """A .3dmap read the slow way, line by line."""
    lines = text.splitlines()
    _, *dims = lines[0].split()
    free = np.ones([int(d) for d in dims], dtype=bool)
    for line in lines[1:]:
        if line.strip():
            x, y, z = (int(v) for v in line.split())
            free[x, y, z] = False
    return free


# --- .npy -----------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(nd_maps())
def test_npy_round_trips_every_ndim_and_is_found_by_content(tmp_path_factory, free):
    d = tmp_path_factory.mktemp("npy")
    (path,) = write_map(d / "m.npy", free)
    back = read_map(path)
    assert back.format == "npy" and back.free.dtype == bool
    np.testing.assert_array_equal(back.free, free)
    # np.save's own file reads the same, and a file without the suffix is still found
    np.save(d / "plain.npy", free)
    (d / "noext").write_bytes((d / "plain.npy").read_bytes())
    assert detect_format(d / "noext") == "npy"
    np.testing.assert_array_equal(read_map(d / "noext").free, free)


def test_npy_integers_0_1_and_fortran_order_read_as_free_cells(tmp_path):
    ints = np.array([[[1, 0], [0, 1]], [[1, 1], [0, 0]]], dtype=np.uint8)
    np.save(tmp_path / "u8.npy", ints)
    np.save(tmp_path / "f.npy", np.asfortranarray(ints.astype(np.int64)))
    for name in ("u8.npy", "f.npy"):
        free = read_map(tmp_path / name).free
        assert free.flags.c_contiguous
        assert free.tolist() == (ints == 1).tolist()


def _npy(arr, **kw):
    buf = io.BytesIO()
    np.save(buf, arr, **kw)
    return buf.getvalue()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (_npy(np.array([[0, 2]])), r"m\.npy: value 2 at \[0, 1\]; integer maps hold 0"),
        (_npy(np.zeros(3)), r"m\.npy: dtype float64 is not a map"),
        (_npy(np.array(True)), r"m\.npy: holds a single value"),
        (_npy(np.zeros((2, 0), bool)), r"m\.npy: map must have at least one cell on every axis"),
        (_npy(np.array([None, 1]), allow_pickle=True), r"m\.npy: dtype object is not a map"),
        (b"\x93NUMPY\x01\x00garbage", r"m\.npy: not a valid \.npy file"),
        (_npy(np.ones((4, 4), bool))[:-3], r"m\.npy: not a valid \.npy file"),
        (b"PK\x03\x04", r"m\.npy: not a \.npy file"),
    ],
)
def test_bad_npy_files_are_refused_naming_the_file(data, message):
    with pytest.raises(ValueError, match=message):
        decode_npy_map(data, name="m.npy")


def test_an_npy_over_the_cell_limit_is_refused_from_its_header_alone(tmp_path):
    # a header promising 10^12 cells and no data: refused before anything is allocated
    buf = io.BytesIO()
    header = {"descr": "|b1", "fortran_order": False, "shape": (10_000, 10_000, 10_000)}
    np.lib.format.write_array_header_1_0(buf, header)
    (tmp_path / "huge.npy").write_bytes(buf.getvalue())
    with pytest.raises(MapTooLarge, match=r"huge\.npy: map is 10000 x 10000 x 10000 = "):
        read_map(tmp_path / "huge.npy")
    with pytest.raises(MapTooLarge, match="more than the limit of 100"):
        read_map(tmp_path / "huge.npy", max_cells=100)


# --- .3dmap ---------------------------------------------------------------------------


def test_a_3dmap_reads_exactly_as_written_by_hand():
    text = "voxel 3 2 4\n0 0 0\n2 1 3\n1 0 2\n"
    free = parse_voxel_map(text)
    assert free.shape == (3, 2, 4)
    assert sorted(map(tuple, np.argwhere(~free).tolist())) == [(0, 0, 0), (1, 0, 2), (2, 1, 3)]
    # written back in C order, byte for byte what the slow writer gives
    assert format_voxel_map(free) == "voxel 3 2 4\n0 0 0\n1 0 2\n2 1 3\n"


@settings(max_examples=80, deadline=None)
@given(nd_maps(min_dims=3, max_dims=3, max_side=7))
def test_3dmap_text_equals_the_slow_writer_and_reads_back_exactly(free):
    text = format_voxel_map(free)
    assert text == voxel_text_by_hand(free)
    np.testing.assert_array_equal(parse_voxel_map(text), free)
    np.testing.assert_array_equal(voxel_free_by_hand(text), free)
    assert format_voxel_map(parse_voxel_map(text)) == text  # read -> write: same bytes


def test_3dmap_files_round_trip_and_are_found_by_suffix_and_content(tmp_path):
    free = core.random_building((6, 10, 12), seed=3)
    (path,) = write_map(tmp_path / "b.3dmap", free)
    assert path.read_text().startswith("voxel 6 10 12\n")
    back = read_map(path)
    assert back.format == "3dmap"
    np.testing.assert_array_equal(back.free, free)
    (tmp_path / "b.dat").write_bytes(path.read_bytes())
    assert detect_format(tmp_path / "b.dat") == "3dmap"
    # what a planner needs: the same plan on the map read back
    s, g = core.far_apart_pair(free)
    assert core.plan(back.free, s, g, engine="exact").cost == core.plan(free, s, g).cost


def test_a_rev_voxel_map_lists_the_free_voxels_and_writes_back_as_voxel(tmp_path):
    text = "rev_voxel 2 1 3\n0 0 1\n1 0 2\n"
    free = parse_voxel_map(text)
    assert free.tolist() == [[[False, True, False]], [[False, False, True]]]
    assert format_voxel_map(free) == "voxel 2 1 3\n0 0 0\n0 0 2\n1 0 0\n1 0 1\n"
    (tmp_path / "r.dat").write_text(text)
    assert detect_format(tmp_path / "r.dat") == "3dmap"
    np.testing.assert_array_equal(read_map(tmp_path / "r.dat").free, free)


def test_3dmap_tolerates_blank_lines_crlf_spacing_and_repeats():
    text = "voxel 2 2 2\r\n\r\n 1  0 1 \r\n1 0 1\r\n\t0 1 0\r\n"
    free = parse_voxel_map(text)
    assert sorted(map(tuple, np.argwhere(~free).tolist())) == [(0, 1, 0), (1, 0, 1)]
    assert parse_voxel_map("voxel 1 1 1").tolist() == [[[True]]]  # no voxel blocked


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("voxels 2 2 2\n", r"v\.3dmap: line 1: expected 'voxel X Y Z'"),
        ("voxel 2 2\n", r"v\.3dmap: line 1: expected 'voxel X Y Z'"),
        ("voxel 2 0 2\n", r"v\.3dmap: map must have at least one cell on every axis"),
        ("voxel 2 2 2\n0 0 0\n0 1\n", r"v\.3dmap: line 3: expected 'x y z'"),
        ("voxel 2 2 2\n0 0 0\n\n-1 0 0\n", r"v\.3dmap: line 4: expected 'x y z'"),
        ("voxel 2 2 2\n0 0 x\n", r"v\.3dmap: line 2: expected 'x y z'"),
        ("voxel 2 2 2\n0 0 0\n1 2 0\n", r"v\.3dmap: line 3: y = 2 is outside the map \(0\.\.1\)"),
        ("voxel 2 2 3\n0 0 3\n", r"v\.3dmap: line 2: z = 3 is outside the map \(0\.\.2\)"),
    ],
)
def test_bad_3dmaps_are_refused_naming_the_line(text, message):
    with pytest.raises(ValueError, match=message):
        parse_voxel_map(text, name="v.3dmap")


def test_a_3dmap_over_the_cell_limit_is_refused_from_its_header():
    with pytest.raises(MapTooLarge, match=r"v\.3dmap: map is 512 x 512 x 512 = 134217728 cells"):
        parse_voxel_map("voxel 512 512 512\n0 0 0\n", name="v.3dmap")


# --- 3-D text slices and which format holds which ndim ---------------------------------


@settings(max_examples=60, deadline=None)
@given(nd_maps(min_dims=2, max_dims=3, max_side=6))
def test_text_slices_round_trip_2d_and_3d(free):
    back = parse_text_map(format_text_map(free))
    expect = free[0] if free.ndim == 3 and free.shape[0] == 1 else free  # one slice is 2-D
    np.testing.assert_array_equal(back, expect)


def test_text_slices_layout_is_blocks_of_rows_with_a_blank_line_between():
    free = np.array([[[True, False, True]], [[False, False, True]]])
    assert format_text_map(free) == ".#.\n\n##.\n"
    assert parse_text_map("\n.#.\n\n\n##.\n\n").tolist() == free.tolist()  # extra blanks ok
    with pytest.raises(ValueError, match=r"t\.txt: slice 1 has 2 rows, slice 0 has 1"):
        parse_text_map("..\n\n..\n..\n", name="t.txt")
    with pytest.raises(ValueError, match=r"t\.txt: slice 1 has 3 columns, slice 0 has 2"):
        parse_text_map("..\n\n...\n", name="t.txt")
    with pytest.raises(ValueError, match=r"t\.txt: slice 1, row 0, column 1: unknown character"):
        parse_text_map("..\n\n.x\n", name="t.txt")


def test_every_format_writes_the_ndim_it_holds_and_refuses_the_others_by_name():
    assert FORMAT_NDIM == {
        "txt": (2, 3),
        "png": (2,),
        "pgm": (2,),
        "bmp": (2,),
        "ros": (2,),
        "movingai": (2,),
        "npy": None,
        "3dmap": (3,),
    }
    cube = np.ones((2, 3, 4), bool)
    assert set(encode_map(cube, "npy", name="c")) == {"c.npy"}
    assert set(encode_map(cube, "3dmap", name="c")) == {"c.3dmap"}
    assert encode_map(cube, "txt", name="c")["c.txt"] == b"....\n....\n....\n\n" * 1 + (
        b"....\n....\n....\n"
    )
    with pytest.raises(ValueError, match=r"format: png holds 2-D maps, this one is 3-D"):
        encode_map(cube, "png")
    with pytest.raises(ValueError, match=r"format: 3dmap holds 3-D maps, this one is 2-D"):
        encode_map(cube[0], "3dmap")
    with pytest.raises(ValueError, match=r"format: txt holds 2-D or 3-D maps, this one is 4-D"):
        encode_map(cube[None], "txt")


@pytest.mark.parametrize(
    "header",
    [
        "{'descr': '|b1', 'fortran_order': False, 'shape': (" + "9" * 9000 + ",), }",
        "{'descr': '|b1', 'fortran_order': False, 'shape': (3,), 'x': '" + "y" * 9000 + "'}",
        "{'descr': '|b1', 'fortran_order': False, 'shape': (3,), " + "(" * 9000 + "}",
    ],
)
def test_a_malformed_npy_header_is_named_in_about_100_characters_not_quoted_whole(header):
    import struct

    raw = header.encode()
    data = b"\x93NUMPY\x01\x00" + struct.pack("<H", len(raw) + 1) + raw + b"\n"
    with pytest.raises(ValueError) as info:
        decode_npy_map(data, name="m.npy")
    message = str(info.value)
    assert message.startswith("m.npy: not a valid .npy file ("), message[:200]
    assert len(message) <= 140, len(message)
