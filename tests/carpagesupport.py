"""What the car page's browser tests share (tests/browser/test_car_page.py,
test_car_live_page.py): opening /car, its state, its canvas points and the pose drags."""

from __future__ import annotations

VIEW = {"width": 1500, "height": 950}
PLAN_MS = 240_000  # the first plan may build primitives and compile on a loaded machine
RES = 0.05
H, W = 40, 60  # the page's default blank grid: 2 x 3 m


def open_car_page(browser, server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(server.url + "/car")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=60_000)
    return page


def state(page) -> dict:
    return page.evaluate("window.neurofieldCar.state()")


def xy(page, x, y):
    return page.evaluate("([x, y]) => window.neurofieldCar.clientXY(x, y)", [x, y])


def centre(r, c):
    return (c + 0.5) * RES, (H - r - 0.5) * RES


def drag_pose(page, tool, at, towards):
    before = int(page.evaluate("document.body.dataset.poses || 0"))
    page.click(f"#tool-{tool}")
    page.mouse.move(*xy(page, *at))
    page.mouse.down()
    page.mouse.move(*xy(page, *towards), steps=10)
    page.mouse.up()
    page.wait_for_function(f"Number(document.body.dataset.poses || 0) > {before}")
    return state(page)[tool]


def plan(page):
    before = state(page)["plans"]
    page.click("#btn-plan")
    page.wait_for_function(f"Number(document.body.dataset.plans || 0) > {before}", timeout=PLAN_MS)
    return state(page)
