# Benchmarks (not tests): built only on request of the bench scripts.
