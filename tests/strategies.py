"""Hypothesis building blocks shared by the planner tests."""

from hypothesis import strategies as st


def draw_endpoints(draw, h: int, w: int):
    """Start and goal cells of an h x w grid: half the time far apart (start in the
    top-left third, goal in the bottom-right third), otherwise anywhere."""
    if draw(st.booleans()):
        start = (draw(st.integers(0, (h - 1) // 3)), draw(st.integers(0, (w - 1) // 3)))
        goal = (
            h - 1 - draw(st.integers(0, (h - 1) // 3)),
            w - 1 - draw(st.integers(0, (w - 1) // 3)),
        )
    else:
        start = (draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1)))
        goal = (draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1)))
    return start, goal
