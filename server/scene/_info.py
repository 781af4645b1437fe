"""The panel's info text: the session's size, tick and state, how the scene shows it, its
warnings, the view's last message and which engine planned the path shown."""

from __future__ import annotations


def info_text(session, layout, voxels, message: str, engine: str) -> str:
    """The info markdown for ``session`` (None: no session) shown with the field's
    ``layout`` (``_surface.Layout`` or None) or the volume ``voxels``."""
    if session is None:
        text = "no session: create one on the page, with the API, or with the button"
    else:
        s = session.summary(rows=False)
        reached = s.get("reached_tick")
        size = "x".join(str(n) for n in s.get("shape") or (s["height"], s["width"]))
        text = (
            f"**{size}** tick {s['tick']}, {s['active_count']} active"
            + (f", wave reached the start at tick {reached}" if reached is not None else "")
            + (" (playing)" if s["playing"] else "")
        )
        if not s.get("settled", True):  # an edit followed in place: the old LTA in part
            text += (
                "  \nfollowing an edit: the surface is the old field where the edit left it; "
                "play, run or plan to let the wave refill it"
            )
        if layout is not None and layout.factor > 1:
            text += f"  \nshown in blocks of {layout.factor}x{layout.factor}"
        volume = voxels.layout
        if volume is not None:
            text += f"  \nshowing z ≤ {voxels.top} of 0..{volume.depth - 1}"
            if volume.factor > 1:
                text += f", in blocks of {volume.factor}³"
        for warning in s.get("warnings") or ():
            text += f"  \n**warning**: {warning}"
    if message:
        text += f"  \n{message}"
    if engine:
        text += f"  \n{engine}"
    return text


def engine_line(event: dict) -> str:
    """The panel's line on which engine planned and why (the plan's ``engine_reason``)."""
    engine, reason = event.get("engine"), event.get("engine_reason")
    if not engine:
        return ""
    if reason and reason.startswith(f"{engine}, "):  # "field, tick 82: ..." names it itself
        return f"engine {reason}"
    return f"engine {engine}" + (f": {reason}" if reason else "")
