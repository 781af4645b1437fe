"""Map import/export over real HTTP against a real `neurofield serve` process."""

from __future__ import annotations

import io
import zipfile

import httpx
import numpy as np
from neurofield.core.maps import format_rows, read_map, write_ros_map


def test_ros_upload_plan_in_the_library_and_zip_export(live_server, tmp_path):
    free = np.ones((6, 9), dtype=bool)
    free[0:4, 4] = False
    unknown = np.zeros_like(free)
    unknown[5, 0] = True
    write_ros_map(
        tmp_path / "lab.yaml", free, resolution=0.2, origin=(1.0, 2.0, 0.0), unknown=unknown
    )
    with httpx.Client(base_url=live_server.url, timeout=30) as http:
        r = http.post(
            "/api/maps/lab/import",
            files=[
                ("files", ("lab.yaml", (tmp_path / "lab.yaml").read_bytes(), "text/yaml")),
                (
                    "files",
                    ("lab.pgm", (tmp_path / "lab.pgm").read_bytes(), "image/x-portable-graymap"),
                ),
            ],
        )
        assert r.status_code == 201, r.text
        assert r.json()["meta"]["resolution"] == 0.2
        stored = http.get("/api/maps/lab").json()
        expected = free & ~unknown
        assert stored["grid"]["rows"] == format_rows(expected)
        # The stored grid plans like any other.
        r = http.post(
            "/api/plan",
            json={"grid": stored["grid"], "start": [0, 0], "goal": [0, 8], "metric": "octile"},
        )
        assert r.status_code == 200, r.text
        assert r.json()["reached"] is True
        assert [4, 4] in r.json()["path"]  # the only way round the wall's foot
        r = http.get("/api/maps/lab/export", params={"format": "ros"})
        assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
        out = tmp_path / "out"
        out.mkdir()
        zipfile.ZipFile(io.BytesIO(r.content)).extractall(out)
        back = read_map(out / "lab.yaml")
        assert np.array_equal(back.free, expected)
        assert back.resolution == 0.2 and back.origin == (1.0, 2.0, 0.0)
        r = http.post(
            "/api/maps/lab2/import",
            files=[
                (
                    "files",
                    (
                        "lab.yaml",
                        b"image: ../x.pgm\nresolution: 1\norigin: [0, 0, 0]\n",
                        "text/yaml",
                    ),
                )
            ],
        )
        assert r.status_code == 422
        assert r.json()["detail"] == "lab.yaml: image '../x.pgm' is outside the map's directory"
