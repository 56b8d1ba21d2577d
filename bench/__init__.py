"""Benchmarks of pputils (issue 7): ``python -m bench.run`` prints the table and writes book/data/bench.*."""
