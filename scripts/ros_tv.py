"""Precompute the rate study of the chapter-4 laws in the turtlesim loop into book/data/ros_tv.json.

    .venv/bin/python scripts/ros_tv.py

tests/test_turtlesim_tv.py recomputes part of it and compares.
"""
import json
import os

from pputils.ros import turtlesim_tv

OUT = os.path.join(os.path.dirname(__file__), "..", "book", "data", "ros_tv.json")

if __name__ == "__main__":
    data = turtlesim_tv.study()
    with open(OUT, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.write("\n")
    for c in data["cases"]:
        print(c["law"], c["reference"], "break", c["rk4"]["break_rate"], "holds above", c["rk4"]["holds_above"],
              "| euler", c["euler"]["break_rate"], c["euler"]["holds_above"], f"| max de3 {c['max_abs_de3']:.3g}")
