"""Ghia, Ghia & Shin (1982) centreline tables, read from apps/ghia1982.hpp (the one copy the
solver, the tests and the benchmarks share)."""
import os
import re

import numpy as np

_HEADER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "apps", "ghia1982.hpp")


def _load():
    text = open(_HEADER).read()
    arrays = {m.group(1): np.array([float(x) for x in m.group(2).replace("\n", " ").split(",")])
              for m in re.finditer(r"std::array<double, 17> (\w+) = \{([^}]*)\}", text)}
    return {100: {"y": arrays["y"], "u": arrays["u_re100"], "x": arrays["x"], "v": arrays["v_re100"]},
            1000: {"y": arrays["y"], "u": arrays["u_re1000"], "x": arrays["x"], "v": arrays["v_re1000"]}}


GHIA = _load()
