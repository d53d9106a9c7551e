"""Experiments: run specs and their CSV rows, sweeps and studies, statistics, and the
reports of Tables I and II."""
