"""Every benchmark case, family by family, in the order of the table.

A family is a module ``bench_<family>.py`` of Case classes (benchmarks/suite.py);
CASES holds one instance of each class, in the order the module defines them.
Adding a kernel is one class and its baseline function in its family's module.
"""

from __future__ import annotations

import inspect

from benchmarks import (
    bench_algebra,
    bench_convert,
    bench_euler,
    bench_groups,
    bench_interpolate,
    bench_motion,
    bench_pose,
    bench_rotation,
    bench_skin,
)
from benchmarks.suite import Case

FAMILIES = (
    bench_rotation, bench_algebra, bench_convert, bench_interpolate, bench_euler, bench_motion, bench_pose, bench_skin,
    bench_groups,
)


def family_cases(module) -> list[Case]:
    """One instance of each concrete Case class `module` defines, in definition order."""
    return [value() for value in vars(module).values()
            if inspect.isclass(value) and issubclass(value, Case) and not inspect.isabstract(value)
            and value.__module__ == module.__name__]


CASES: list[Case] = [case for module in FAMILIES for case in family_cases(module)]
