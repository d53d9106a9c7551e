"""One SUMO episode: scenario, session, mapping to the grid, control, human drivers,
safety layer, metrics, the episode loop and the planner registry."""
