"""NNMPC's training data from SUMO and the training command."""
