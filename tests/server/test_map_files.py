"""Map import (multipart) and export endpoints: formats, ROS pairs, limits, error details."""

from __future__ import annotations

import io
import struct
import zipfile
import zlib

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.core.maps import encode_map, format_rows, parse_rows
from neurofield.server.app import create_app
from PIL import Image
from serversupport import app_settings

ROWS = ["......", ".####.", ".#....", "......"]
FREE = parse_rows(ROWS)


@pytest.fixture
def client(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data",
        scene=False,
        demo=False,
        max_cells=64 * 64,
        max_body_bytes=256 * 1024,
    )
    with TestClient(create_app(settings)) as c:
        yield c


def _upload(client, name, files, **form):
    parts = [("files", (fname, data, "application/octet-stream")) for fname, data in files]
    return client.post(
        f"/api/maps/{name}/import",
        files=parts,
        data={k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in form.items()},
    )


def _stored_rows(client, name):
    r = client.get(f"/api/maps/{name}")
    assert r.status_code == 200, r.text
    return r.json()["grid"]["rows"]


@pytest.mark.parametrize(
    ("fmt", "filename", "expected_format"),
    [
        ("png", "m.png", "image"),
        ("pgm", "m.pgm", "image"),
        ("bmp", "m.bmp", "image"),
        ("movingai", "m.map", "movingai"),
        ("txt", "m.txt", "txt"),
    ],
)
def test_import_single_file_formats(client, fmt, filename, expected_format):
    ((_, data),) = encode_map(FREE, fmt).items()
    r = _upload(client, "imported", [(filename, data)])
    assert r.status_code == 201, r.text
    body = r.json()
    assert (body["name"], body["height"], body["width"]) == ("imported", 4, 6)
    assert body["meta"]["format"] == expected_format
    assert body["meta"]["source"] == [filename]
    assert _stored_rows(client, "imported") == format_rows(FREE)
    assert "imported" in [m["name"] for m in client.get("/api/maps").json()]


def _map_saver_pair(rows_top_first, resolution=0.05, origin=(-2.0, -1.0, 0.0)):
    grid = np.asarray(rows_top_first)  # -1 unknown, 0 free, 100 occupied; row 0 = top
    h, w = grid.shape
    pixels = np.where(grid == 0, 254, np.where(grid == 100, 0, 205)).astype(np.uint8)
    pgm = f"P5\n# CREATOR: map_saver.cpp {resolution:.3f} m/pix\n{w} {h}\n255\n".encode()
    yaml = (
        f"image: floor.pgm\nresolution: {resolution:.6f}\n"
        f"origin: [{origin[0]:.6f}, {origin[1]:.6f}, {origin[2]:.6f}]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
    ).encode()
    return yaml, pgm + pixels.tobytes()


GRID = [[0, 0, 100, 0], [0, -1, 100, 0], [0, 0, 0, 0]]


def test_import_ros_yaml_with_its_image(client):
    yaml, pgm = _map_saver_pair(GRID)
    r = _upload(client, "floor", [("floor.yaml", yaml), ("floor.pgm", pgm)])
    assert r.status_code == 201, r.text
    meta = r.json()["meta"]
    assert meta == {
        "format": "ros",
        "image": "floor.pgm",
        "negate": False,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
        "unknown_free": False,
        "resolution": 0.05,
        "origin": [-2.0, -1.0, 0.0],
        "unknown_cells": 1,
        "source": ["floor.yaml", "floor.pgm"],
    }
    assert _stored_rows(client, "floor") == ["..#.", ".##.", "...."]
    # unknown_free as a form field; the image may come first
    r = _upload(
        client,
        "floor",
        [("floor.pgm", pgm), ("floor.yaml", yaml)],
        unknown_free=True,
        overwrite=True,
    )
    assert r.status_code == 201, r.text
    assert _stored_rows(client, "floor") == ["..#.", "..#.", "...."]


def test_import_image_options_threshold_and_negate(client):
    grey = np.array([[0, 100, 200, 255]], dtype=np.uint8)
    buf = io.BytesIO()
    Image.fromarray(grey, mode="L").save(buf, format="PNG")
    png = buf.getvalue()
    for form, rows in [
        ({}, ["##.."]),
        ({"threshold": 0.1}, ["###."]),
        ({"negate": True}, ["..##"]),
    ]:
        r = _upload(client, "g", [("g.png", png)], overwrite=True, **form)
        assert r.status_code == 201, r.text
        assert _stored_rows(client, "g") == rows, form


@pytest.mark.parametrize("fmt", ["png", "pgm", "bmp", "movingai", "txt", "ros"])
def test_export_then_import_gives_the_same_grid(client, fmt):
    assert client.put("/api/maps/src", json={"grid": {"rows": ROWS}}).status_code == 200
    r = client.get("/api/maps/src/export", params={"format": fmt})
    assert r.status_code == 200, r.text
    ext = {"movingai": "map", "ros": "zip"}.get(fmt, fmt)
    assert r.headers["content-disposition"] == f'attachment; filename="src.{ext}"'
    if fmt == "ros":
        assert r.headers["content-type"] == "application/zip"
        with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
            assert sorted(zf.namelist()) == ["src.pgm", "src.yaml"]
            files = [(n, zf.read(n)) for n in ("src.yaml", "src.pgm")]
        assert files[1][1].startswith(b"P5")
        assert files[0][1].decode().startswith("image: src.pgm\nresolution: 0.050000\n")
    else:
        files = [(f"src.{ext}", r.content)]
    r = _upload(client, "back", files)
    assert r.status_code == 201, r.text
    assert _stored_rows(client, "back") == format_rows(FREE)


def test_export_of_an_imported_ros_map_keeps_its_frame(client):
    yaml, pgm = _map_saver_pair(GRID, resolution=0.1, origin=(3.0, 4.5, 0.0))
    assert _upload(client, "f", [("f.yaml", yaml), ("floor.pgm", pgm)]).status_code == 201
    r = client.get("/api/maps/f/export?format=ros")
    with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
        text = zf.read("f.yaml").decode()
    assert "resolution: 0.100000\norigin: [3.000000, 4.500000, 0.000000]\n" in text


def test_export_formats_bodies(client):
    client.put("/api/maps/m", json={"grid": {"rows": [".#", ".."]}})
    r = client.get("/api/maps/m/export?format=txt")
    assert r.text == ".#\n..\n" and r.headers["content-type"].startswith("text/plain")
    r = client.get("/api/maps/m/export?format=movingai")
    assert r.text == "type octile\nheight 2\nwidth 2\nmap\n.@\n..\n"
    r = client.get("/api/maps/m/export")  # png by default
    assert r.headers["content-type"] == "image/png"
    assert np.asarray(Image.open(io.BytesIO(r.content))).tolist() == [[255, 0], [255, 255]]


def test_export_errors(client):
    r = client.get("/api/maps/nothing/export?format=png")
    assert r.status_code == 404 and r.json()["detail"] == "map: no map named 'nothing'"
    client.put("/api/maps/m", json={"grid": {"rows": [".."]}})
    r = client.get("/api/maps/m/export?format=jpeg")
    assert r.status_code == 422 and r.json()["detail"].startswith("format: ")


@pytest.mark.parametrize(
    ("files", "form", "detail"),
    [
        (
            [
                (
                    "m.yaml",
                    b"image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 1.7\n",
                ),
                ("m.pgm", b"P5\n1 1\n255\n\xfe"),
            ],
            {},
            "m.yaml: occupied_thresh must be in (0, 1], got 1.7",
        ),
        (
            [("m.yaml", b"image: ../../etc/passwd\nresolution: 0.05\norigin: [0, 0, 0]\n")],
            {},
            "m.yaml: image '../../etc/passwd' is outside the map's directory",
        ),
        (
            [("m.yaml", b"image: /etc/hostname\nresolution: 0.05\norigin: [0, 0, 0]\n")],
            {},
            "m.yaml: image '/etc/hostname' is outside the map's directory",
        ),
        (
            [("m.yaml", b"image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")],
            {},
            "m.yaml: image file 'm.pgm' not found",
        ),
        ([("m.png", b"garbage")], {}, "m.png: not a PNG image"),
        (
            [("m.map", b"type octile\nheight 1\nwidth 3\nmap\n.?.\n")],
            {},
            "m.map: map row 0, column 1: unknown terrain '?'",
        ),
        ([("m.txt", b"..\n...\n")], {}, "m.txt: row 1 has 3 cells, row 0 has 2"),
        ([("a.png", b"x"), ("b.png", b"y")], {}, "files: several files but no ROS .yaml"),
        ([("a.yaml", b"x"), ("b.yml", b"y")], {}, "files: more than one ROS .yaml uploaded"),
        ([("m.png", b"")], {}, "files[0]: m.png is empty"),
        ([("m.png", b"x"), ("M.PNG", b"x")], {}, "files[1]: 'M.PNG' was uploaded twice"),
        ([("m.txt", b"..\n")], {"threshold": 2}, "threshold: "),
        ([("m.txt", b"..\n")], {"format": "jpeg"}, "format: "),
        ([("notes", b"hello")], {}, "notes: cannot tell the map format"),
        ([("m.map.scen", b"version 1\n")], {}, "m.map.scen: is a MovingAI scenario list"),
    ],
)
def test_bad_uploads_are_422_naming_the_problem(client, files, form, detail):
    r = _upload(client, "bad", files, **form)
    assert r.status_code == 422, r.text
    assert detail in r.json()["detail"]
    assert client.get("/api/maps/bad").status_code == 404  # nothing was saved


def test_bad_upload_does_not_replace_a_saved_map(client):
    client.put("/api/maps/keep", json={"grid": {"rows": ROWS}})
    r = _upload(client, "keep", [("m.txt", b".x\n")], overwrite=True)
    assert r.status_code == 422
    assert _stored_rows(client, "keep") == ROWS


def test_import_onto_an_existing_map_needs_overwrite(client):
    client.put("/api/maps/keep", json={"grid": {"rows": ROWS}})
    r = _upload(client, "keep", [("m.txt", b"..\n..\n")])
    assert r.status_code == 409
    assert r.json()["detail"] == (
        "name: a map named 'keep' already exists; send overwrite=true to replace it"
    )
    assert _stored_rows(client, "keep") == ROWS
    r = _upload(client, "keep", [("m.txt", b"..\n..\n")], overwrite=False)
    assert r.status_code == 409 and _stored_rows(client, "keep") == ROWS
    r = _upload(client, "keep", [("m.txt", b"..\n..\n")], overwrite=True)
    assert r.status_code == 201 and _stored_rows(client, "keep") == ["..", ".."]


def test_import_put_and_delete_never_touch_a_builtin_map(client):
    demo = client.get("/api/maps/paper-demo").json()
    detail = (
        "name: 'paper-demo' is a built-in map and cannot be replaced; "
        "save your map under another name"
    )
    for overwrite in (False, True):
        r = _upload(client, "paper-demo", [("m.txt", b"..\n")], overwrite=overwrite)
        assert r.status_code == 409 and r.json()["detail"] == detail
    r = client.put("/api/maps/paper-demo", json={"grid": {"rows": ROWS}})
    assert r.status_code == 409 and r.json()["detail"] == detail
    r = client.delete("/api/maps/paper-demo")
    assert r.status_code == 409
    assert r.json()["detail"] == (
        "name: 'paper-demo' is a built-in map and cannot be deleted; "
        "save your map under another name"
    )
    assert client.get("/api/maps/paper-demo").json() == demo


def test_oversized_uploads_are_413(client):
    # 100 x 100 = 10000 cells > max_cells 4096, refused from the image header
    buf = io.BytesIO()
    Image.new("L", (100, 100), 255).save(buf, format="PNG")
    r = _upload(client, "big", [("big.png", buf.getvalue())])
    assert r.status_code == 413
    assert r.json()["detail"] == (
        "big.png: map is 100 x 100 = 10000 cells, more than the limit of 4096"
    )
    r = _upload(client, "big", [("big.map", b"type octile\nheight 70\nwidth 70\nmap\n")])
    assert r.status_code == 413 and "big.map: map is 70 x 70 = 4900 cells" in r.json()["detail"]
    # body over max_body_bytes (256 KiB)
    r = _upload(client, "big", [("big.txt", b"." * (300 * 1024))])
    assert r.status_code == 413 and r.json()["detail"].startswith("body: ")
    assert client.get("/api/maps/big").status_code == 404


def test_invalid_map_name_is_422(client):
    r = _upload(client, "-bad", [("m.txt", b"..\n")])
    assert r.status_code == 422 and r.json()["detail"].startswith("name: ")


def test_missing_files_field_is_422(client):
    r = client.post("/api/maps/x/import", data={"threshold": "0.5"})
    assert r.status_code == 422 and r.json()["detail"].startswith("files: ")


def test_hostile_map_files_get_short_422s_and_store_nothing(client):
    bomb = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    bomb += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    bomb += ["image: *a8", "resolution: 1", "origin: [0, 0, 0]"]
    png = io.BytesIO()
    Image.new("L", (4, 4), 255).save(png, format="PNG")
    gif = io.BytesIO()
    Image.new("L", (4, 4), 255).save(gif, format="GIF")
    # a 10 x 10 PNG whose zlib stream stops after one row
    raw = zlib.compress(b"\x00" + b"\xff" * 10)
    ihdr = struct.pack(">IIBBBBB", 10, 10, 8, 0, 0, 0, 0)

    def chunk(kind, body):
        return (
            struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
        )

    short = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", raw) + chunk(b"IEND", b"")
    for files, detail in [
        (
            [("m.yaml", "\n".join(bomb).encode()), ("g.png", png.getvalue())],
            "m.yaml: YAML anchors and aliases (& and *) are not allowed",
        ),
        ([("m.png", gif.getvalue())], "m.png: not a PNG image"),
        ([("m.png", short)], "m.png: image data is truncated (11 of 110 bytes of pixel rows)"),
        (  # a name the file system cannot hold was a 500 (OSError: File name too long)
            [("m.yaml", b"image: " + b"g" * 3000 + b".png\nresolution: 1\norigin: [0, 0]\n")],
            "m.yaml: image file name is longer than 255 characters",
        ),
    ]:
        r = _upload(client, "hostile", files)
        assert (r.status_code, r.json()) == (422, {"detail": detail})
        assert len(r.content) < 200
    assert client.get("/api/maps/hostile").status_code == 404
