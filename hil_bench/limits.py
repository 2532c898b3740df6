"""Bounds of what a scenario, or a command's option, may ask (they hold wherever it is
asked)."""

MAX_DURATION_S = 7 * 86400.0
"""The longest run (s): a week, a soak test's length."""
MAX_PREROLL_S = 7200.0
"""The longest settling pre-roll (s)."""
