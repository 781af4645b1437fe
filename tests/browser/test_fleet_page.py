"""The fleet page (/fleet) in a real Chromium: walls painted by a drag, agents placed by
clicks, Solve shows what a direct POST /api/mapf answers for the same instance, and the
timeline draws every agent on its path's cell at that tick, never two on one cell."""

from __future__ import annotations

from pathlib import Path

import httpx
import numpy as np
import pytest
from neurofield.core.mapf import read_instance, validate
from neurofield.core.maps import format_rows

pytestmark = pytest.mark.browser
VIEW = {"width": 1400, "height": 900}
SOLVE_MS = 180_000  # the first solve may compile the kernels on a loaded machine

# A 16 x 16 grid cut by a wall along row 8 with one gap at column 7; six agents cross it.
SIZE, WALL_ROW, GAP = 16, 8, 7
AGENTS = [
    ((6, 5), (10, 9)),
    ((6, 7), (10, 7)),
    ((6, 9), (10, 5)),
    ((10, 6), (6, 8)),
    ((10, 8), (6, 6)),
    ((9, 7), (7, 7)),
]


def open_fleet_page(browser, server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(server.url + "/fleet")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    return page


def state(page) -> dict:
    return page.evaluate("window.neurofieldFleet.state()")


def xy(page, cell):
    return page.evaluate("([r, c]) => window.neurofieldFleet.clientXY(r, c)", list(cell))


def click_cell(page, cell):
    page.mouse.click(*xy(page, cell))


def solve(page):
    before = state(page)["solves"]
    page.click("#btn-solve")
    page.wait_for_function(
        f"Number(document.body.dataset.solves || 0) > {before}", timeout=SOLVE_MS
    )
    return state(page)


def post_mapf(server, body) -> dict:
    r = httpx.post(f"{server.url}/api/mapf", json=body, timeout=SOLVE_MS / 1000)
    assert r.status_code == 200, r.text
    return r.json()


def shown(page) -> dict:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('#figures dd')]
             .map((d) => [d.id, {text: d.textContent, value: d.dataset.value}]))"""
    )


def at(paths, t):
    """Agent positions at tick t (an agent stays on its goal after its path ends)."""
    return [list(p[min(t, len(p) - 1)]) for p in paths]


def expected_free():
    free = np.ones((SIZE, SIZE), dtype=bool)
    free[WALL_ROW, :] = False
    free[WALL_ROW, GAP] = True
    return free


def test_clicked_agents_solve_as_the_api_does_and_the_timeline_draws_the_paths(
    browser, live_server, artifacts_dir
):
    page = open_fleet_page(browser, live_server)
    page.select_option("#map-select", f"blank:{SIZE}x{SIZE}")
    page.wait_for_function(f"window.neurofieldFleet.state().height === {SIZE}")
    # paint the wall with one drag, then click its gap open again (a click on a wall erases)
    page.click("#tool-walls")
    page.mouse.move(*xy(page, (WALL_ROW, 0)))
    page.mouse.down()
    page.mouse.move(*xy(page, (WALL_ROW, SIZE - 1)), steps=40)
    page.mouse.up()
    click_cell(page, (WALL_ROW, GAP))
    free = expected_free()
    rows = ["".join("." if v else "#" for v in row) for row in free]
    assert state(page)["rows"] == rows
    # agents: a start click, then its goal click
    page.click("#tool-agents")
    for start, goal in AGENTS:
        click_cell(page, start)
        page.wait_for_function(
            f"window.neurofieldFleet.state().pending?.join() === '{start[0]},{start[1]}'"
        )
        click_cell(page, goal)
    s = state(page)
    assert s["pending"] is None
    assert s["agents"] == [{"start": list(a), "goal": list(b)} for a, b in AGENTS]
    assert page.text_content("#agent-count") == f"{len(AGENTS)} agents"

    s = solve(page)
    assert page.errors == []
    body = s["body"]
    agents = [{"start": list(a), "goal": list(b)} for a, b in AGENTS]
    assert body == {"grid": {"rows": rows}, "agents": agents, "solver": "lacam", "time_limit": 5}
    direct = post_mapf(live_server, body)
    plan = s["plan"]
    assert direct["solved"] and plan["solved"]
    for key in ("paths", "sum_of_costs", "makespan", "lower_bound", "gap", "costs", "nodes"):
        assert plan[key] == direct[key], key
    check = validate(free, [a for a, _ in AGENTS], [b for _, b in AGENTS], plan["paths"])
    assert (check.sum_of_costs, check.makespan) == (direct["sum_of_costs"], direct["makespan"])

    figures = shown(page)
    assert figures["fig-solved"]["text"].startswith("yes")
    assert figures["fig-soc"]["text"] == str(direct["sum_of_costs"])
    assert figures["fig-makespan"]["text"] == str(direct["makespan"])
    assert figures["fig-lb"]["text"] == str(direct["lower_bound"])
    assert figures["fig-nodes"]["text"] == str(direct["nodes"])
    assert figures["fig-solver"]["text"] == "lacam"
    assert float(figures["fig-gap"]["value"]) == direct["gap"]
    assert figures["fig-gap"]["text"].endswith(" %")
    assert abs(float(figures["fig-gap"]["text"][:-2]) - 100 * direct["gap"]) <= 0.005
    assert figures["fig-time"]["text"].endswith(" ms") and float(figures["fig-time"]["value"]) > 0
    # the lower bound is the sum of the agents' own shortest distances: more than the swap
    assert direct["sum_of_costs"] >= direct["lower_bound"] > 0

    # drag the timeline's thumb right; the agents drawn are the paths at the tick it shows
    makespan = direct["makespan"]
    assert page.get_attribute("#timeline", "max") == str(makespan)
    box = page.locator("#timeline").bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 4, y)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.6, y, steps=12)
    page.mouse.up()
    tick = int(page.input_value("#timeline"))
    assert 0 < tick < makespan
    page.wait_for_function(f"document.body.dataset.tick === '{tick}'")
    assert state(page)["drawn"] == at(plan["paths"], tick)
    page.screenshot(path=str(artifacts_dir / "fleet-mid.png"))

    # every tick by the keyboard: the drawn cells are the paths', pairwise distinct
    page.focus("#timeline")
    page.keyboard.press("Home")
    page.wait_for_function("document.body.dataset.tick === '0'")
    for t in range(makespan + 1):
        if t:
            page.keyboard.press("ArrowRight")
            page.wait_for_function(f"document.body.dataset.tick === '{t}'")
        drawn = state(page)["drawn"]
        assert drawn == at(plan["paths"], t), t
        assert len({tuple(c) for c in drawn}) == len(drawn), f"two agents on one cell at {t}"
    assert state(page)["drawn"] == [list(b) for _, b in AGENTS]
    assert page.errors == []


def test_each_agent_is_drawn_in_its_goal_markers_colour_and_play_walks_them_home(
    browser, live_server
):
    page = open_fleet_page(browser, live_server)
    page.select_option("#map-select", f"blank:{SIZE}x{SIZE}")
    page.wait_for_function(f"window.neurofieldFleet.state().height === {SIZE}")
    for start, goal in AGENTS:
        click_cell(page, start)
        click_cell(page, goal)
    page.wait_for_function(f"window.neurofieldFleet.state().agents.length === {len(AGENTS)}")
    # before a plan: each agent on its start; its disc and its goal's centre share a colour
    background = page.evaluate("window.neurofieldFleet.pixel(0, 0)")
    colours = set()
    for start, goal in AGENTS:
        disc = page.evaluate("([r, c]) => window.neurofieldFleet.pixel(r, c)", list(start))
        marker = page.evaluate("([r, c]) => window.neurofieldFleet.pixel(r, c)", list(goal))
        assert disc == marker and disc != background
        colours.add(tuple(disc))
    assert len(colours) == len(AGENTS)  # one colour per agent

    s = solve(page)
    assert s["plan"]["solved"]
    page.focus("#speed")
    page.keyboard.press("End")  # the fastest playback
    page.click("#btn-play")
    makespan = s["plan"]["makespan"]
    page.wait_for_function(
        f"document.body.dataset.playing === 'false' && document.body.dataset.tick === '{makespan}'",
        timeout=60_000,
    )
    assert state(page)["drawn"] == [list(b) for _, b in AGENTS]
    assert page.errors == []


def test_random_agents_on_a_library_map_solve_as_the_api_does(browser, live_server):
    page = open_fleet_page(browser, live_server)
    page.select_option("#map-select", "map:paper-demo")
    page.wait_for_function("window.neurofieldFleet.state().mapName === 'paper-demo'")
    page.fill("#n-agents", "60")
    page.fill("#seed", "7")
    page.click("#btn-random-agents")
    page.wait_for_function("window.neurofieldFleet.state().agents.length === 60")
    first = state(page)["agents"]
    page.click("#btn-clear")
    page.wait_for_function("window.neurofieldFleet.state().agents.length === 0")
    page.click("#btn-random-agents")
    page.wait_for_function("window.neurofieldFleet.state().agents.length === 60")
    assert state(page)["agents"] == first  # seeded: the same agents again

    stored = httpx.get(f"{live_server.url}/api/maps/paper-demo", timeout=30).json()
    free = np.array([[ch == "." for ch in row] for row in stored["grid"]["rows"]])
    starts = [tuple(a["start"]) for a in first]
    goals = [tuple(a["goal"]) for a in first]
    assert len(set(starts)) == len(set(goals)) == 60
    assert all(free[c] for c in starts + goals)

    s = solve(page)
    assert s["body"]["map"] == "paper-demo" and "grid" not in s["body"]
    direct = post_mapf(live_server, s["body"])
    assert s["plan"]["solved"] and direct["solved"]
    for key in ("paths", "sum_of_costs", "makespan", "lower_bound", "gap", "nodes"):
        assert s["plan"][key] == direct[key], key
    validate(free, starts, goals, direct["paths"])
    assert page.text_content("#fig-soc") == str(direct["sum_of_costs"])
    assert page.text_content("#fig-makespan") == str(direct["makespan"])
    assert page.errors == []


def test_an_unreachable_goal_is_the_servers_422_in_words(browser, live_server):
    page = open_fleet_page(browser, live_server)
    page.select_option("#map-select", f"blank:{SIZE}x{SIZE}")
    page.wait_for_function(f"window.neurofieldFleet.state().height === {SIZE}")
    page.click("#tool-walls")
    for cell in ((0, 1), (1, 0), (1, 1)):  # wall in the corner cell (0, 0)
        click_cell(page, cell)
    page.wait_for_function("window.neurofieldFleet.state().rows[1].startsWith('##')")
    page.click("#tool-agents")
    click_cell(page, (5, 5))
    click_cell(page, (0, 0))
    page.wait_for_function("window.neurofieldFleet.state().agents.length === 1")
    s = solve(page)
    assert s["plan"] is None
    message = page.text_content("#message")
    assert "agents[0].goal" in message and "cannot be reached" in message
    assert page.get_attribute("#message", "data-kind") == "error"
    assert page.is_disabled("#btn-play") and page.is_disabled("#timeline")
    assert page.errors == []


def test_a_scenario_file_gives_its_first_n_agents_on_its_movingai_map(browser, live_server):
    data = Path(__file__).resolve().parents[1] / "data" / "mapf"
    scen = data / "random-32-32-20-random-1.scen"
    free, inst = read_instance(data / "random-32-32-20.map", scen, agents=50)
    r = httpx.put(
        f"{live_server.url}/api/maps/random-32-32-20",
        json={"grid": {"rows": format_rows(free)}},
        timeout=30,
    )
    assert r.status_code in (200, 201), r.text
    page = open_fleet_page(browser, live_server)
    page.fill("#n-agents", "50")
    # on the blank 24 x 24 grid the scenario does not fit: said, and no agent placed
    page.set_input_files("#scen-file", str(scen))
    page.wait_for_function("document.body.dataset.scenLoads === '1'")
    assert "for a 32 × 32 map, this one is 24 × 24" in page.text_content("#message")
    assert state(page)["agents"] == []

    page.select_option("#map-select", "map:random-32-32-20")
    page.wait_for_function("window.neurofieldFleet.state().mapName === 'random-32-32-20'")
    page.set_input_files("#scen-file", str(scen))
    page.wait_for_function("document.body.dataset.scenLoads === '2'")
    agents = [
        {"start": list(s), "goal": list(g)} for s, g in zip(inst.starts, inst.goals, strict=True)
    ]
    assert state(page)["agents"] == agents

    s = solve(page)
    assert s["body"] == {"map": "random-32-32-20", "agents": agents, "solver": "lacam",
                         "time_limit": 5}  # fmt: skip
    direct = post_mapf(live_server, s["body"])
    assert s["plan"]["solved"] and direct["solved"]
    for key in ("paths", "sum_of_costs", "makespan", "lower_bound", "gap", "nodes"):
        assert s["plan"][key] == direct[key], key
    validate(free, inst.starts, inst.goals, direct["paths"])
    assert page.text_content("#fig-soc") == str(direct["sum_of_costs"])
    assert page.errors == []


def test_run_live_walks_the_fleet_on_a_session_and_a_painted_wall_replans_it(browser, live_server):
    page = open_fleet_page(browser, live_server)
    page.select_option("#map-select", f"blank:{SIZE}x{SIZE}")
    page.wait_for_function(f"window.neurofieldFleet.state().height === {SIZE}")
    page.click("#tool-walls")
    page.mouse.move(*xy(page, (WALL_ROW, 0)))
    page.mouse.down()
    page.mouse.move(*xy(page, (WALL_ROW, SIZE - 1)), steps=40)
    page.mouse.up()
    click_cell(page, (WALL_ROW, GAP))
    page.click("#tool-agents")
    for start, goal in AGENTS:
        click_cell(page, start)
        page.wait_for_function(
            f"window.neurofieldFleet.state().pending?.join() === '{start[0]},{start[1]}'"
        )
        click_cell(page, goal)
    page.eval_on_selector("#speed", "(el) => { el.value = '3'; }")  # 3 ticks a second
    page.click("#btn-live")
    page.wait_for_function("document.body.dataset.live === 'walking'", timeout=SOLVE_MS)
    live = state(page)["live"]
    sid = live["id"]
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    free = expected_free()
    assert session["grid"]["rows"] == ["".join("." if v else "#" for v in row) for row in free]
    assert session["fleet"]["agents"][0]["start"] == list(AGENTS[0][0])
    validate(free, [a for a, _ in AGENTS], [b for _, b in AGENTS], live["paths"])
    # a wall on an agent's goal is the server's 422 in words, and the cell stays free
    page.click("#tool-walls")
    goal = AGENTS[0][1]
    click_cell(page, goal)
    page.wait_for_function(
        "document.getElementById('message').textContent.includes(\"fleet agent 0's goal\")"
    )
    assert page.text_content("#message") == (
        f"cells: [{goal[0]}, {goal[1]}] is fleet agent 0's goal; drop the fleet before "
        "painting an obstacle there"
    )
    page.wait_for_function(f"window.neurofieldFleet.state().rows[{goal[0]}][{goal[1]}] === '.'")
    # a wall off every agent's way: the session replans the fleet from where it stands
    used = {tuple(c) for p in live["paths"] for c in p}
    wall = next(
        (r, c) for r in range(SIZE) for c in range(SIZE) if free[r, c] and (r, c) not in used
    )
    click_cell(page, wall)
    page.wait_for_function("document.body.dataset.liveReplans === '1'", timeout=60_000)
    page.wait_for_function("document.body.dataset.live === 'reached'", timeout=120_000)
    s = state(page)
    goals = [list(b) for _, b in AGENTS]
    assert s["live"]["replans"] == 1 and s["live"]["cells"] == goals
    assert s["drawn"] == goals
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    assert session["grid"]["rows"][wall[0]][wall[1]] == "#"
    fleet = session["fleet"]
    assert fleet["state"] == "reached" and fleet["replans"] == 1 and fleet["cells"] == goals
    free[wall] = False
    validate(
        free,
        [tuple(c) for c in (p[0] for p in fleet["paths"])],
        [b for _, b in AGENTS],
        fleet["paths"],
    )
    assert page.text_content("#live-status").startswith("live: reached")
    # Stop live deletes the session
    page.click("#btn-live")
    page.wait_for_function("document.body.dataset.live === 'off'")
    status = 200
    for _ in range(100):
        status = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).status_code
        if status == 404:
            break
        page.wait_for_timeout(100)
    assert status == 404
    assert page.errors == []
