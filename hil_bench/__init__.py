"""DP-HIL bench: scenarios, links, clocks, runner, grading and reports around the vessel model."""
