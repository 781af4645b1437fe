"""The in-process Session API: listeners, events in order, locking, ticker thread."""

from __future__ import annotations

import gc
import threading
import time
import weakref

import numpy as np
import pytest
from neurofield.server import wire
from neurofield.server.errors import Interrupted, LimitReached, NotFound, TooLarge
from neurofield.server.sessions import SessionManager

from neurofield import core


def grid(h=6, w=6) -> np.ndarray:
    return np.ones((h, w), dtype=bool)


def closed_form_active(n: int, rho: np.ndarray) -> np.ndarray:
    return (rho >= 0) & (rho < n) & ((n - 1 - rho) % 2 == 0)


def chebyshev_rho(h, w, goal) -> np.ndarray:
    rr, cc = np.mgrid[0:h, 0:w]
    return np.maximum(abs(rr - goal[0]), abs(cc - goal[1]))


def test_listener_receives_frames_reached_and_status_in_order():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(5, 5))
    events = []
    remove = s.add_listener(events.append)
    s.step(6)
    assert ["bytes" if isinstance(e, bytes) else e["type"] for e in events] == [
        "reached",
        "bytes",
        "status",
    ]
    assert events[0] == {"type": "reached", "tick": 6}
    tick, active = wire.decode_frame(events[1])
    assert tick == 6
    np.testing.assert_array_equal(active, closed_form_active(6, chebyshev_rho(6, 6, (5, 5))))
    remove()
    s.step()
    assert len(events) == 3


def test_paint_sends_edit_with_cells_and_the_field_goes_on():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(5, 5))
    s.step(3)
    events = []
    s.add_listener(events.append)
    s.paint([[2, 2], [2, 3]], obstacle=True)
    edit, frame = events
    assert edit["type"] == "edit" and edit["reason"] == "paint"
    assert edit["cells"] == [[2, 2], [2, 3]] and edit["obstacle"] is True
    assert edit["session"]["tick"] == 3 and "grid" not in edit["session"]
    assert wire.decode_frame(frame)[0] == 3
    assert not s.free[2, 2] and s.tick == 3
    s.step(20)  # once settled it is the new map's field at that tick
    assert s.settled
    fresh = core.NeuralField(s.free, (5, 5))
    fresh.run(23)
    np.testing.assert_array_equal(s.lta, fresh.lta)


def test_a_cost_paint_is_followed_and_settles_on_the_new_layer():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(5, 5))
    s.step(4)
    events = []
    s.add_listener(events.append)
    s.paint([[3, 3], [3, 4], [4, 3]], cost=3)
    edit = events[0]
    assert edit["type"] == "edit" and edit["reason"] == "paint" and edit["cost"] == 3.0
    assert s.tick == 4 and s.cost[3, 3] == 3.0
    s.paint([[2, 2]], obstacle=True)  # a wall on the delayed field too
    assert events[-2]["type"] == "edit" and s.tick == 4
    s.step(30)
    assert s.settled
    fresh = core.NeuralField(s.free, (5, 5), cost=s.cost)
    fresh.run(34)
    np.testing.assert_array_equal(s.lta, fresh.lta)
    np.testing.assert_array_equal(s.active, fresh.active)


def test_a_new_cost_layer_is_followed_and_clearing_it_too():
    manager = SessionManager()
    s = manager.create(grid(8, 8), start=(0, 0), goal=(7, 7))
    s.step(5)
    events = []
    s.add_listener(events.append)
    layer = np.ones((8, 8))
    layer[3:5, :] = 4.0
    s.update(cost=layer)
    assert events[0]["type"] == "edit" and events[0]["reason"] == "cost" and s.tick == 5
    s.inflate(inflation_radius=2.0)  # the page's Inflate: a new layer, followed
    assert events[-2]["type"] == "edit" and events[-2]["reason"] == "cost" and s.tick == 5
    s.step(60)
    fresh = core.NeuralField(s.free, (7, 7), cost=s.cost)
    fresh.run(65)
    assert s.settled
    np.testing.assert_array_equal(s.lta, fresh.lta)
    s.update(cost=None)  # flat ground again
    assert events[-2]["reason"] == "cost" and s.cost is None and s.tick == 65
    s.step(30)
    fresh = core.NeuralField(s.free, (7, 7))
    fresh.run(95)
    np.testing.assert_array_equal(s.lta, fresh.lta)
    with pytest.raises(ValueError, match="cost"):
        s.update(cost=np.full((8, 8), 1.5))  # no whole number of ticks: nothing changes
    assert s.cost is None and s.tick == 95


def test_a_paint_on_a_noisy_field_is_followed():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(5, 5), params={"noise": {"lta_bits": 8}})
    s.step(3)
    events = []
    s.add_listener(events.append)
    s.paint([[2, 2]], obstacle=True)
    assert events[0]["type"] == "edit" and s.tick == 3


def test_a_paint_the_field_cannot_follow_restarts_it():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(5, 5), params={"noise": {"sta_bits": 4}})
    s.step(3)
    events = []
    s.add_listener(events.append)
    s.paint([[2, 2]], obstacle=True)
    assert events[0]["type"] == "reset" and events[0]["reason"] == "paint" and s.tick == 0


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [
        ({"params": {"inhibition": 20.0}}, "params"),
        ({"start": (1, 1)}, "start"),
        ({"free": np.ones((4, 4), dtype=bool)}, "grid"),
    ],
)
def test_update_restarts_at_tick_zero_and_names_the_reason(kwargs, reason):
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(3, 3))
    s.step(2)
    events = []
    s.add_listener(events.append)
    s.update(**kwargs)
    assert events[0]["type"] == "reset" and events[0]["reason"] == reason
    assert s.tick == 0


def test_moving_the_goal_is_followed_without_restarting():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(3, 3))
    s.step(2)
    events = []
    s.add_listener(events.append)
    s.update(goal=(0, 5))
    assert events[0]["type"] == "edit" and events[0]["reason"] == "goal" and s.tick == 2
    assert s.goal == (0, 5)


def test_rejected_update_changes_nothing_and_sends_nothing():
    manager = SessionManager()
    s = manager.create(grid(), start=(0, 0), goal=(3, 3))
    s.step(2)
    events = []
    s.add_listener(events.append)
    with pytest.raises(ValueError, match=r"^goal: \[9, 9\] is outside the 6x6 grid$"):
        s.update(goal=(9, 9), params={"inhibition": 30.0})
    with pytest.raises(ValueError, match="inhibition"):
        s.update(params={"inhibition": -1.0})
    assert events == [] and s.tick == 2 and s.goal == (3, 3)
    assert s.params["inhibition"] == 18.0


def test_manager_limits_and_unknown_ids():
    manager = SessionManager(max_sessions=2, max_cells=100)
    created = []
    manager.add_listener(created.append)
    a = manager.create(grid())
    manager.create(grid())
    with pytest.raises(LimitReached, match="limit of 2 sessions"):
        manager.create(grid())
    with pytest.raises(TooLarge, match="over the limit of 100 cells"):
        manager.create(grid(11, 10))
    with pytest.raises(NotFound):
        manager.get("nope")
    manager.delete(a.id)
    assert created[0] == {"type": "created", "id": a.id}
    assert created[-1] == {"type": "deleted", "id": a.id}
    assert a.id not in {s.id for s in manager.list()}


def test_deleting_a_session_tells_its_listeners_and_stops_its_ticker():
    manager = SessionManager()
    s = manager.create(grid(), goal=(2, 2))
    events = []
    s.add_listener(events.append)
    s.play(120)
    time.sleep(0.1)
    manager.delete(s.id)
    assert events[-2] == {"type": "error", "detail": f"session: {s.id!r} was deleted"}
    assert events[-1] == {"type": "closed", "reason": "deleted"}
    tick = s.tick
    time.sleep(0.05)
    assert s.tick == tick and not s.playing
    with pytest.raises(NotFound):
        s.step()


def test_ticker_plays_at_the_requested_rate_and_pauses():
    manager = SessionManager()
    s = manager.create(grid(40, 40), goal=(20, 20))
    t0 = time.monotonic()
    s.play(50)
    time.sleep(1.0)
    s.pause()
    elapsed = time.monotonic() - t0
    ticks = s.tick
    # never faster than asked (the schedule cannot run ahead of the clock); the lower
    # bound only checks that it ticks at all on a busy machine (rates: benchmarks/)
    assert 10 <= ticks <= 1 + 50 * elapsed, (ticks, elapsed)
    time.sleep(0.1)
    assert s.tick == ticks
    with pytest.raises(ValueError, match=r"^fps: must be a number from 1 to 120, got 500\.0$"):
        s.play(500)


def test_concurrent_paint_step_and_play_never_corrupt_the_state():
    manager = SessionManager()
    s = manager.create(grid(30, 30), start=(0, 0), goal=(29, 29))
    frames = []

    def check(event):
        if isinstance(event, bytes):
            tick, active = wire.decode_frame(event)
            free = s.free  # under the lock: the state that produced this frame
            frames.append((tick, bool((active & ~free).any())))

    s.add_listener(check)
    s.play(120)
    errors, interrupted = [], []

    def painter(seed):
        rng = np.random.default_rng(seed)
        try:
            for _ in range(30):
                r, c = rng.integers(1, 29, size=2)
                s.paint([[r, c]], obstacle=bool(rng.integers(2)))
                try:
                    s.step(int(rng.integers(1, 4)))
                except Interrupted:
                    # the contract: a step whose chunk ran past CHUNK_SECONDS (a loaded
                    # machine) while another thread painted stops, saying so
                    interrupted.append(seed)
        except Exception as exc:  # pragma: no cover - the assertion below reports it
            errors.append(exc)

    threads = [threading.Thread(target=painter, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    s.pause()
    assert errors == []
    assert frames and not any(bad for _, bad in frames)  # obstacles never fire
    # the field still follows the closed form from its last restart
    s.reset()
    s.update(free=np.ones((30, 30), dtype=bool))
    s.step(7)
    np.testing.assert_array_equal(s.active, closed_form_active(7, chebyshev_rho(30, 30, (29, 29))))


@pytest.mark.parametrize("cells", [[1, 2, 3, 4], [[1, 2, 3]], [[1, "a"]], [[[1, 2]]]])
def test_paint_rejects_anything_but_row_col_pairs(cells):
    s = SessionManager().create(grid(), goal=(5, 5))
    with pytest.raises(ValueError, match=r"^cells: expected a list of \[row, col\] pairs$"):
        s.paint(cells)
    assert s.free.all()


def test_every_way_a_session_ends_sends_a_typed_closed_event_last():
    manager = SessionManager(ttl_seconds=1.0)
    ended = {}
    for how in ("deleted", "evicted after being idle", "closed (server stopping)"):
        s = manager.create(grid(), goal=(2, 2))
        events = ended[how] = []
        s.add_listener(events.append)
        if how == "deleted":
            manager.delete(s.id)
        elif how.startswith("evicted"):
            assert manager.evict_idle(now=s.last_active + 2.0) == [s.id]
        else:
            manager.close()
        assert events[-2] == {"type": "error", "detail": f"session: {s.id!r} was {how}"}
        assert events[-1] == {"type": "closed", "reason": how}
    with pytest.raises(ValueError, match=r"^reason: expected one of"):
        wire.closed_event("gone")


def test_a_deleted_session_is_freed_at_once_without_the_cyclic_gc():
    # a 2048² field is tens of MiB: waiting for the cyclic collector piled up gigabytes
    manager = SessionManager()
    gc.collect()
    gc.disable()
    try:
        refs = []
        for play in (False, True):
            s = manager.create(grid(), start=(0, 0), goal=(5, 5))
            s.add_listener(lambda event: None, viewer=True)
            s.step(3)
            s.run()
            if play:
                s.play(120)
                time.sleep(0.05)
            refs.append((weakref.ref(s), weakref.ref(s.field)))
            manager.delete(s.id)
            del s
        time.sleep(0.05)  # the ticker thread ends
        for session, field in refs:
            assert session() is None and field() is None
    finally:
        gc.enable()
