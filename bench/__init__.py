"""Benchmarks (``make bench``): not tests; they print measured figures."""
