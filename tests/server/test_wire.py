"""Websocket wire format: frames round-trip, commands are validated."""

import struct

import numpy as np
import pytest

from server import wire


def test_frame_header_and_bits_follow_the_contract():
    active = np.array([[1, 0, 0], [0, 0, 1], [1, 1, 1]], dtype=bool)
    data = wire.encode_frame(7, active)
    assert data[:12] == struct.pack("<4sIHH", b"STA1", 7, 3, 3)
    assert data[12:] == np.packbits(active.ravel(), bitorder="little").tobytes()
    tick, back = wire.decode_frame(data)
    assert tick == 7
    np.testing.assert_array_equal(back, active)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"type": "play", "fps": 60}', {"type": "play", "fps": 60.0}),
        ('{"type": "pause"}', {"type": "pause"}),
        ('{"type": "step"}', {"type": "step", "ticks": 1}),
        ('{"type": "step", "ticks": 4}', {"type": "step", "ticks": 4}),
        ('{"type": "reset"}', {"type": "reset"}),
    ],
)
def test_commands_parse(text, expected):
    assert wire.parse_command(text) == expected


@pytest.mark.parametrize(
    ("text", "detail"),
    [
        ("garbage", "command: not valid JSON"),
        ("[1, 2]", "command: expected a JSON object, got list"),
        ('{"type": "fly"}', "type: unknown command 'fly'"),
        ('{"type": "play", "fps": 0}', "fps: must be a number from 1 to 120, got 0"),
        ('{"type": "play", "fps": 121}', "fps: must be a number from 1 to 120, got 121"),
        ('{"type": "play", "fps": "fast"}', "fps: must be a number from 1 to 120, got 'fast'"),
        ('{"type": "step", "ticks": -2}', "ticks: must be a positive integer, got -2"),
        (b"\x00\x01", "command: binary messages are not commands"),
    ],
)
def test_bad_commands_name_the_problem(text, detail):
    with pytest.raises(ValueError) as info:
        wire.parse_command(text)
    assert str(info.value).startswith(detail)
