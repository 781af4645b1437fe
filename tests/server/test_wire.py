"""Websocket wire format: frames round-trip, commands are validated."""

import struct

import numpy as np
import pytest
from neurofield.server import wire


def test_frame_header_and_bits_follow_the_contract():
    active = np.array([[1, 0, 0], [0, 0, 1], [1, 1, 1]], dtype=bool)
    data = wire.encode_frame(7, active)
    assert data[:12] == struct.pack("<4sIHH", b"STA1", 7, 3, 3)
    assert data[12:] == np.packbits(active.ravel(), bitorder="little").tobytes()
    tick, back = wire.decode_frame(data)
    assert tick == 7
    np.testing.assert_array_equal(back, active)


def test_a_3d_frame_has_the_sta3_header_and_c_order_bits():
    active = np.zeros((2, 3, 5), dtype=bool)
    active[1, 2, 4] = active[0, 1, 0] = True
    data = wire.encode_frame(70000, active)
    assert data[:14] == struct.pack("<4sIHHH", b"STA3", 70000, 2, 3, 5)
    bits = np.unpackbits(np.frombuffer(data[14:], np.uint8), count=30, bitorder="little")
    assert np.flatnonzero(bits).tolist() == [(0 * 3 + 1) * 5 + 0, (1 * 3 + 2) * 5 + 4]
    tick, back = wire.decode_frame(data)
    assert tick == 70000
    np.testing.assert_array_equal(back, active)
    assert wire.frame_shape(data) == (70000, (2, 3, 5), 14)


def test_frames_of_other_shapes_or_magic_are_refused():
    with pytest.raises(ValueError, match=r"^active: frames are 2-D or 3-D, got shape \(4,\)$"):
        wire.encode_frame(0, np.zeros(4, dtype=bool))
    with pytest.raises(ValueError, match="magic b'STA9'"):
        wire.decode_frame(b"STA9" + bytes(12))
    with pytest.raises(ValueError, match="shorter than the 14-byte header"):
        wire.decode_frame(b"STA3" + bytes(6))
    with pytest.raises(ValueError, match="payload bytes do not hold 2x2x2 bits"):
        wire.decode_frame(struct.pack("<4sIHHH", b"STA3", 1, 2, 2, 2) + bytes(2))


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


def _frame(tick, active):
    return wire.encode_frame(tick, np.asarray(active, dtype=bool))


def test_a_delta_frame_has_its_header_and_rebuilds_the_frame_bit_for_bit():
    base = np.zeros((40, 64), dtype=bool)
    base[1, 1] = True
    new = base.copy()
    new[0, 0] = new[39, 63] = new[2, 5] = True  # cells 0, 2559 and 133
    delta = wire.delta_frame(_frame(7, new), _frame(5, base), 2)
    magic, tick, back, count = struct.unpack_from("<4sIBxxxI", delta)
    assert (magic, tick, back, count) == (b"STD1", 7, 2, 3)
    index = np.frombuffer(delta, "<u4", count, 16)
    masks = np.frombuffer(delta, "<u4", count, 16 + 4 * count)
    assert index.tolist() == [0, 4, 79] and masks.tolist() == [1, 1 << 5, 1 << 31]
    assert len(delta) == 16 + 8 * 3
    assert wire.apply_delta(_frame(5, base), delta) == _frame(7, new)
    tick, active = wire.decode_frame(wire.apply_delta(_frame(5, base), delta))
    assert tick == 7 and (active == new).all()


def test_no_delta_when_it_would_not_be_smaller_or_the_shapes_differ():
    rng = np.random.default_rng(0)
    a, b = rng.random((16, 16)) < 0.5, rng.random((16, 16)) < 0.5
    assert wire.delta_frame(_frame(2, a), _frame(0, b), 2) is None  # most words change
    assert wire.delta_frame(_frame(2, a), _frame(0, a[:8]), 2) is None
    assert len(wire.delta_frame(_frame(2, a), _frame(0, a), 2)) == 16  # nothing changed
    with pytest.raises(ValueError, match="delta: not a b'STD1' frame"):
        wire.apply_delta(_frame(0, a), _frame(1, a))


def test_the_delta_encoder_sends_a_full_first_frame_then_deltas_from_the_same_parity():
    rng = np.random.default_rng(1)
    shape = (40, 50)
    frames = []
    active = np.zeros(shape, dtype=bool)
    for tick in range(30):
        active = active.copy()
        active[tuple(rng.integers(0, 40, 3)), tuple(rng.integers(0, 50, 3))] ^= True
        frames.append(_frame(tick, active))
    viewers = [wire.DeltaEncoder(), wire.DeltaEncoder()]
    received: list[list[bytes]] = [[], []]
    for k, frame in enumerate(frames):
        for v, encoder in enumerate(viewers):
            if v == 1 and k % 3 == 1:
                continue  # the second viewer misses frames (newest wins), parity shifts
            out = encoder.encode(frame)
            if bytes(out[:4]) == b"STD1":
                back = out[8]
                if len(received[v]) >= 2 and v == 0:  # the same parity, when there is one
                    assert wire.frame_shape(received[v][-back])[0] % 2 == k % 2
                out = wire.apply_delta(received[v][-back], out)
            assert out == frame
            received[v].append(out)
    assert viewers[0].full_frames == 1 and viewers[0].delta_frames == 29
    assert viewers[1].delta_frames > 0


@pytest.mark.parametrize(
    ("text", "detail"),
    [
        (
            '{"type": "play", "fps": "' + "x" * 900_000 + '"}',
            "fps: must be a number from 1 to 120, got 'xxx",
        ),
        ('{"type": "' + "y" * 900_000 + '"}', "type: unknown command 'yyy"),
        (
            '{"type": "step", "ticks": [' + "1, " * 300_000 + "1]}",
            "ticks: must be a positive integer, got [1, 1",
        ),
    ],
)
def test_bad_commands_quote_at_most_about_100_characters(text, detail):
    # the error event went back with the whole value: 900 KB for a 900 KB command
    with pytest.raises(ValueError) as info:
        wire.parse_command(text)
    assert str(info.value).startswith(detail) and len(str(info.value)) < 200


@pytest.mark.parametrize(
    ("text", "detail"),
    [
        ("[" * 100_000 + "]" * 100_000, "command: not valid JSON (nested too deeply)"),
        (
            '{"type": "step", "ticks": ' + "9" * 5000 + "}",
            "command: not valid JSON (a number with more than 4300 digits)",
        ),
    ],
)
def test_deep_and_huge_commands_are_named_as_over_rest(text, detail):
    # the huge integer's ValueError went out bare (Python's own words), deep nesting as a
    # RecursionError text; REST names both (server.errors.json_error_reason)
    with pytest.raises(ValueError) as info:
        wire.parse_command(text)
    assert str(info.value) == detail


@pytest.mark.parametrize("shape", [(7,), (300, 300), (3, 200, 150), (1, 70000)])
def test_a_json_lta_in_pieces_is_the_nested_lists_with_null_for_non_finite(shape):
    import orjson

    rng = np.random.default_rng(5)
    lta = rng.normal(size=shape) * 1e3
    lta.flat[rng.integers(0, lta.size, size=50)] = -np.inf
    lta.flat[0] = np.nan
    pieces = wire.lta_json_pieces(lta)
    if lta.ndim > 1 and lta[0].size < wire.LTA_JSON_PIECE_CELLS < lta.size:
        assert len(pieces) >= 3  # blocks of rows (a row longer than a piece is one piece)
    assert max(map(len, pieces)) < 40 * wire.LTA_JSON_PIECE_CELLS  # no piece is the whole
    reference = lta.astype(object)
    reference[~np.isfinite(lta)] = None  # as PlanResult.to_dict gives it
    assert b"".join(pieces) == orjson.dumps(reference.tolist())
    head = orjson.dumps({"reached": True})
    assert orjson.loads(b"".join(wire.with_lta(head, lta))) == {
        "reached": True,
        "lta": orjson.loads(orjson.dumps(reference.tolist())),
    }
    assert b"".join(wire.with_lta(head, None)) == b'{"reached":true,"lta":null}'
