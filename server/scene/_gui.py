"""The scene's control panel for one client, and the mapping GUI <-> session params.

Every list, default and slider range comes from the app's configuration
(``server.config.public_config``, what ``GET /api/config`` serves): nothing is retyped here.
The Edit folder comes second so its mode is on screen without scrolling.
"""

from __future__ import annotations

from dataclasses import dataclass

import viser
from neurofield.server.planning import inhibition_range

from neurofield import core

MODES = ("view", "paint", "erase", "set start", "set goal")
NO_SESSION = "(no session)"
NOISE_KEYS = ("selection_bits", "lta_bits", "sta_bits")


@dataclass
class Controls:
    """Handles of every control of one client's panel."""

    config: dict
    session: viser.GuiDropdownHandle
    info: viser.GuiMarkdownHandle
    demo: viser.GuiButtonHandle
    run: viser.GuiButtonHandle
    step: viser.GuiButtonHandle
    reset: viser.GuiButtonHandle
    wave_fps: viser.GuiSliderHandle
    plan: viser.GuiButtonHandle
    speed: viser.GuiSliderHandle
    replan: viser.GuiCheckboxHandle
    inhibition: viser.GuiSliderHandle
    bound: viser.GuiMarkdownHandle
    metric: viser.GuiDropdownHandle
    selection_on: viser.GuiCheckboxHandle
    selection_bits: viser.GuiSliderHandle
    lta_on: viser.GuiCheckboxHandle
    lta_bits: viser.GuiSliderHandle
    lta_model: viser.GuiDropdownHandle
    sta_on: viser.GuiCheckboxHandle
    sta_bits: viser.GuiSliderHandle
    mode: viser.GuiDropdownHandle
    volume: viser.GuiFolderHandle | None = None  # shown for 3-D sessions only
    slice: viser.GuiSliderHandle | None = None  # 3-D: show z <= slice
    building: viser.GuiButtonHandle | None = None  # a new session on the 3-D building
    robot_walk: viser.GuiButtonHandle | None = None  # the session's own robot: walk / stop

    def param_inputs(self) -> tuple:
        """The inputs whose change is a change of the session's params."""
        return (
            self.replan,
            self.inhibition,
            self.metric,
            self.selection_on,
            self.selection_bits,
            self.lta_on,
            self.lta_bits,
            self.lta_model,
            self.sta_on,
            self.sta_bits,
        )


def _slider(gui: viser.GuiApi, label: str, rng: dict, initial: float, **kwargs):
    return gui.add_slider(label, rng["min"], rng["max"], rng.get("step", 1), initial, **kwargs)


def bound_text(config: dict, inhibition: float, disturbance: float, ndim: int = 2) -> str:
    """The period-2 bound on A of an ``ndim`` grid for ``disturbance``, and a warning when
    ``inhibition`` is below it (markdown)."""
    ib = config["inhibition_bound"]
    bound = float(core.inhibition_bound(ndim, disturbance))
    text = f"period-2 bound: A ≥ {bound:g} ({ib['formula']}, N = {ndim}, y = {disturbance:g})"
    if inhibition < bound:
        text += "  \n**A is below it**: the waves break up and the LTA may not hold distances"
    return text


def build_controls(gui: viser.GuiApi, config: dict) -> Controls:
    """Add the panel to ``gui`` (a client's ``GuiApi``), from the app's ``config``."""
    ranges, defaults = config["ranges"], config["defaults"]
    noise = defaults["noise"]
    with gui.add_folder("Session"):
        session = gui.add_dropdown("session", (NO_SESSION,), hint="the session this view shows")
        info = gui.add_markdown("no session")
        demo = gui.add_button("new paper demo session", hint="the paper's 100x100 map")
        building = gui.add_button(
            "new 3-D building session",
            hint="the built-in building-3d: 12 x 32 x 40 voxels, two storeys (axis 0 up)",
        )
    with gui.add_folder("Edit"):
        mode = gui.add_dropdown(
            "mode",
            MODES,
            initial_value="view",
            hint="click or drag on the ground to paint / erase obstacles, click to move start "
            "or goal; 'view' leaves the mouse to the camera",
        )
    with gui.add_folder("Wave"):
        run = gui.add_button("run", hint="tick until the wave reaches the start")
        step = gui.add_button("step", hint="one tick")
        reset = gui.add_button("reset", hint="back to tick 0")
        # starts at the session's own rate once one is shown (show_session_rate)
        wave_fps = _slider(gui, "wave ticks/s", ranges["fps"], ranges["fps"]["min"])
    with gui.add_folder("Path"):
        plan = gui.add_button("plan & walk", hint="plan on this session and walk the robot")
        speed = gui.add_slider("walk speed [cells/s]", 1.0, 60.0, 0.5, 10.0)
        replan = gui.add_checkbox("replan after early stops", defaults["replan"])
        robot_walk = gui.add_button(
            "session robot walk / stop",
            hint="walk the session's own robot on the running field at the walk speed (every "
            "viewer sees it; paint walls in its way and it re-routes), or stop it",
        )
    with gui.add_folder("Field"):
        inhibition = _slider(gui, "inhibition A", ranges["inhibition"], defaults["inhibition"])
        bound = gui.add_markdown(
            bound_text(config, defaults["inhibition"], defaults["disturbance"])
        )
        metric = gui.add_dropdown(
            "metric", tuple(config["metrics"]), initial_value=defaults["metric"]
        )
    bits = {key: ranges[key]["initial"] for key in NOISE_KEYS}
    with gui.add_folder("Noise [bits, amplitude 2^-bits]"):
        selection_on = gui.add_checkbox("selection noise", noise["selection_bits"] is not None)
        selection_bits = _slider(
            gui, "selection bits", ranges["selection_bits"], bits["selection_bits"]
        )
        lta_on = gui.add_checkbox("LTA noise", noise["lta_bits"] is not None)
        lta_bits = _slider(gui, "LTA bits", ranges["lta_bits"], bits["lta_bits"])
        lta_model = gui.add_dropdown(
            "LTA noise model", tuple(config["lta_noise_models"]), initial_value=noise["lta_model"]
        )
        sta_on = gui.add_checkbox("STA noise", noise["sta_bits"] is not None)
        sta_bits = _slider(gui, "STA bits", ranges["sta_bits"], bits["sta_bits"])
    volume = gui.add_folder("Volume (3-D sessions)", visible=False)
    with volume:
        slice_ = gui.add_slider(
            "slice z ≤",
            0,
            1,
            1,
            1,
            hint="3-D sessions: show the slices up to this one; its free voxels show the LTA",
        )
    controls = Controls(
        config,
        session,
        info,
        demo,
        run,
        step,
        reset,
        wave_fps,
        plan,
        speed,
        replan,
        inhibition,
        bound,
        metric,
        selection_on,
        selection_bits,
        lta_on,
        lta_bits,
        lta_model,
        sta_on,
        sta_bits,
        mode,
    )
    controls.volume, controls.slice, controls.building = volume, slice_, building
    controls.robot_walk = robot_walk
    return controls


def show_volume(c: Controls, depth: int | None, top: int | None = None) -> None:
    """The slice control for a 3-D session of ``depth`` slices (None: hide it)."""
    if c.volume is None:
        return
    if depth is None:
        c.volume.visible = False
        return
    c.slice.max = max(int(depth) - 1, 1)
    c.slice.value = int(depth - 1 if top is None else top)
    c.slice.disabled = depth < 2
    c.volume.visible = True


def _is(x, *handles) -> bool:
    return any(x is h for h in handles)


def param_patch(c: Controls, changed) -> dict:
    """The params patch (REST session ``params`` shape) for a change of input ``changed``.

    Only the changed parameter is sent, so a custom metric kernel set through the API
    survives a change of, say, the inhibition in the scene.
    """
    if changed is c.metric:
        return {"metric": c.metric.value}
    if changed is c.inhibition:
        return {"inhibition": float(c.inhibition.value)}
    if changed is c.replan:
        return {"replan": bool(c.replan.value)}
    if _is(changed, c.selection_on, c.selection_bits):
        bits = float(c.selection_bits.value) if c.selection_on.value else None
        return {"noise": {"selection_bits": bits}}
    if _is(changed, c.lta_on, c.lta_bits):
        return {"noise": {"lta_bits": float(c.lta_bits.value) if c.lta_on.value else None}}
    if changed is c.lta_model:
        return {"noise": {"lta_model": c.lta_model.value}}
    if _is(changed, c.sta_on, c.sta_bits):
        return {"noise": {"sta_bits": float(c.sta_bits.value) if c.sta_on.value else None}}
    raise ValueError(f"changed: {changed!r} is not a parameter input")


def _clamp(value: float, rng: dict) -> float:
    return float(min(max(float(value), rng["min"]), rng["max"]))


def _bits(slider: viser.GuiSliderHandle, box: viser.GuiCheckboxHandle, bits, rng: dict) -> None:
    box.value = bits is not None
    if bits is not None:
        slider.value = _clamp(bits, rng)


def show_session_rate(c: Controls, fps: float) -> None:
    """The wave slider at the session's ticks per second."""
    c.wave_fps.value = _clamp(fps, c.config["ranges"]["fps"])


def show_params(c: Controls, params: dict, ndim: int = 2) -> None:
    """Set the controls from the ``params`` of a session of ``ndim`` axes (server-side, no
    callbacks to sessions): the inhibition slider's range and bound follow ``ndim``."""
    ranges = c.config["ranges"]
    metric = params.get("metric")
    if isinstance(metric, str) and metric in c.config["metrics"]:
        c.metric.value = metric
    inhibition = params.get("inhibition")
    if inhibition is not None:
        span = inhibition_range(ndim)
        c.inhibition.min, c.inhibition.max = span["min"], span["max"]
        c.inhibition.value = _clamp(inhibition, span)
        disturbance = params.get("disturbance", c.config["defaults"]["disturbance"])
        c.bound.content = bound_text(c.config, float(inhibition), float(disturbance), ndim)
    c.replan.value = bool(params.get("replan", False))
    noise = params.get("noise") or {}
    _bits(c.selection_bits, c.selection_on, noise.get("selection_bits"), ranges["selection_bits"])
    _bits(c.lta_bits, c.lta_on, noise.get("lta_bits"), ranges["lta_bits"])
    _bits(c.sta_bits, c.sta_on, noise.get("sta_bits"), ranges["sta_bits"])
    if noise.get("lta_model") in c.config["lta_noise_models"]:
        c.lta_model.value = noise["lta_model"]
