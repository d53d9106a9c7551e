"""Pictures: an episode's figure and the level-disagreement map (matplotlib)."""
